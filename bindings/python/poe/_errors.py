"""Exceptions and the translation of C status codes into them."""
from __future__ import annotations

from typing import NoReturn

from ._poe_cffi import ffi, lib

__all__ = ["ModelError", "ModelWarning", "ProblemError", "ProblemWarning", "SweepError",
           "status_string"]


class ModelError(ValueError):
    """A robot model that poe cannot use: a bad URDF (syntax, topology,
    unsupported joint type, non-physical inertia, ...) or a model the C core
    rejects (poe_model_validate). The message says what and where."""


class ModelWarning(UserWarning):
    """A URDF value poe had to change to use the model (an inertia no rigid
    body has); the message names the file, the line, the link and the change."""


class ProblemError(ValueError):
    """A problem file poe cannot use; the message names the key and why."""


class ProblemWarning(UserWarning):
    """A problem poe solves, but perhaps in vain (a target that may be out
    of reach); the message names the key and why."""


class SweepError(ValueError):
    """A sweep file, a dotted problem key or a sweep data set poe cannot
    use; the message says where and why."""


def status_string(status: int) -> str:
    """The C core's name of a poe_status code (poe_status_string)."""
    return str(ffi.string(lib.poe_status_string(status)).decode())


def raise_status(status: int, what: str, model_error: bool = False) -> NoReturn:
    """Raises ModelError (model_error) or ValueError for a failed C call:
    `what` says which call and where, the C status's words follow."""
    cls = ModelError if model_error else ValueError
    raise cls(f"{what}: {status_string(status)}")
