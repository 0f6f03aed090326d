"""The C model (poe_model) of a URDF: the builder's calls, joint by joint,
the links' inertias, and the frame of every URDF link.

An inertia the C core refuses (poe_inertia_check) is replaced by the
nearest physical one, with a ModelWarning. A rigid body's rotational
inertia about its centre of mass, Ic, is physical when the second moment
of its mass distribution, Sigma = tr(Ic) / 2 * 1 - Ic, is positive
semidefinite: that is Ic positive semidefinite and its principal moments
obeying the triangle inequality, the core's two tests (Wensing, Kim &
Slotine, RA-L 2017). URDFs of real robots carry tensors that fail them,
mostly sensor and mounting links whose values are placeholders or
rounded; Pinocchio uses them as they are. The replacement is the physical
tensor nearest to the given one (Frobenius norm): as the conditions depend
on the principal moments alone, it has the same principal axes, and its
moments are the point of the cone {l_i <= l_j + l_k} nearest to the given
ones; mass and centre of mass are kept. A massless link with a non-zero
tensor (which no body has) loses the tensor. The base link's inertia, and
that of links fixed to it, takes no part in a fixed-base model: it is not
used, nor checked.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from typing import Any, Dict, List, Tuple

import numpy as np

from . import _urdf
from ._errors import ModelError, ModelWarning, raise_status, status_string
from ._geometry import set_transform
from ._poe_cffi import ffi, lib
from ._urdf import Inertial

__all__ = ["CModel", "build", "nearest_physical"]

_JOINT_TYPE = {"revolute": lib.POE_JOINT_REVOLUTE, "continuous": lib.POE_JOINT_REVOLUTE,
               "prismatic": lib.POE_JOINT_PRISMATIC, "fixed": lib.POE_JOINT_FIXED}


@dataclass
class CModel:
    """A URDF's C model: the poe_model, its joints (the URDF's moving ones,
    in DOF order), each link's frame (C link, -1 for the base, and pose on
    it), and the inertias replaced (link -> the tensor used, packed as
    URDF's, about the centre of mass in the <inertial> axes)."""

    model: Any
    dofs: List[_urdf.Joint]
    frames: Dict[str, Tuple[int, Any]]
    regularized: Dict[str, Tuple[float, ...]]


def build(robot: _urdf.Robot) -> CModel:
    """The C model of a validated URDF; ModelError for what the core refuses."""
    src = robot.source
    dofs = [j for j in robot.joints if j.type in _urdf.DOF_TYPES]
    if not dofs:
        raise ModelError(f"{src}: the URDF has no revolute, continuous or prismatic joint")
    if len(dofs) > lib.POE_MAX_JOINTS:
        raise ModelError(f"{src}: {len(dofs)} joints, more than POE_MAX_JOINTS = "
                         f"{lib.POE_MAX_JOINTS} (rebuild the package with POE_MAX_JOINTS=N "
                         "in the environment of pip install)")
    if len(robot.links) > lib.POE_MAX_BODIES:
        raise ModelError(f"{src}: {len(robot.links)} links, more than POE_MAX_BODIES = "
                         f"{lib.POE_MAX_BODIES}")
    m = ffi.new("poe_model *")
    b = ffi.new("poe_builder *")
    st = lib.poe_builder_init(b, m, ffi.NULL)
    if st != lib.POE_OK:  # pragma: no cover
        raise_status(st, f"{src}: poe_builder_init", model_error=True)
    M = ffi.new("poe_transform *")
    G = ffi.new("poe_inertia *")
    axis = ffi.new("double[3]")
    body = ffi.new("int *")
    links = {link.name: link for link in robot.links}
    body_of = {robot.root: 0}
    regularized: Dict[str, Tuple[float, ...]] = {}
    for joint in robot.joints:
        child = links[joint.child]
        where = f"{src}, line {joint.line}: joint '{joint.name}'"
        set_transform(M, joint.xyz, joint.rpy)
        for k in range(3):
            axis[k] = joint.axis[k]
        # a body fixed to the base adds nothing to the dynamics
        on_base = joint.type == "fixed" and b.link[body_of[joint.parent]] < 0
        has_mass = not on_base and _inertia(child, G, src, regularized)
        st = lib.poe_builder_add(b, body_of[joint.parent], _JOINT_TYPE[joint.type], M, axis,
                                 G if has_mass else ffi.NULL, body)
        if st != lib.POE_OK:
            raise_status(st, f"{where}: cannot add it to the model", model_error=True)
        if joint.type != "fixed":
            st = lib.poe_builder_set_limits(b, body[0], joint.lower, joint.upper,
                                            joint.velocity, joint.effort)
            if st != lib.POE_OK:
                raise_status(st, f"{where}: limits [{joint.lower:g}, {joint.upper:g}], "
                                 f"velocity {joint.velocity:g}, effort {joint.effort:g}",
                             model_error=True)
        body_of[joint.child] = body[0]
    st = lib.poe_builder_finish(b)
    if st != lib.POE_OK:
        i = lib.poe_model_first_invalid_joint(m)
        where = f"joint '{dofs[i].name}'" if 0 <= i < len(dofs) else "the model"
        raise_status(st, f"{src}: {where} is invalid", model_error=True)

    frames: Dict[str, Tuple[int, Any]] = {}
    link = ffi.new("int *")
    for name, bi in body_of.items():
        T = ffi.new("poe_transform *")
        st = lib.poe_builder_frame(b, bi, link, T)
        if st != lib.POE_OK:  # pragma: no cover
            raise_status(st, f"{src}: frame of link '{name}'", model_error=True)
        frames[name] = (link[0], T)
    return CModel(m, dofs, frames, regularized)


def _inertia(link: _urdf.Link, G: Any, src: str,
             regularized: Dict[str, Tuple[float, ...]]) -> bool:
    """Fills G from the link's <inertial> (False: massless, no inertial),
    the nearest physical inertia if the C core refuses the URDF's."""
    ine = link.inertial
    if ine is None:
        return False
    com = ffi.new("poe_transform *")
    set_transform(com, ine.xyz, ine.rpy)
    st = lib.poe_inertia_from_com(ine.mass, com, ffi.new("double[6]", ine.inertia), G)
    if st in (lib.POE_ERR_INERTIA, lib.POE_ERR_TRIANGLE):
        why = ("a massless link has a non-zero inertia tensor" if ine.mass == 0 else
               "the inertia tensor is not positive semidefinite" if st == lib.POE_ERR_INERTIA
               else "its principal moments violate the triangle inequality (each must be "
               "at most the sum of the other two)")
        fixed, change = nearest_physical(ine)
        warnings.warn(f"{src}, line {link.line}: link '{link.name}': {why}, which no rigid "
                      f"body has; using the nearest physical inertia: {change}",
                      ModelWarning, stacklevel=_urdf.caller_level())
        regularized[link.name] = fixed.inertia
        st = lib.poe_inertia_from_com(fixed.mass, com, ffi.new("double[6]", fixed.inertia),
                                      G)
    if st != lib.POE_OK:
        ixx, ixy, ixz, iyy, iyz, izz = ine.inertia
        raise ModelError(
            f"{src}, line {link.line}: link '{link.name}': unusable inertia (mass "
            f"{ine.mass:g} kg; ixx {ixx:g}, ixy {ixy:g}, ixz {ixz:g}, iyy {iyy:g}, iyz {iyz:g}, "
            f"izz {izz:g} kg m^2): {status_string(st)}")
    return True


def _matrix(packed: Tuple[float, ...]) -> np.ndarray:
    xx, xy, xz, yy, yz, zz = packed
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def _packed(I: np.ndarray) -> Tuple[float, float, float, float, float, float]:
    return (float(I[0, 0]), float(I[0, 1]), float(I[0, 2]), float(I[1, 1]), float(I[1, 2]),
            float(I[2, 2]))


def _moments(I: np.ndarray) -> str:
    return ", ".join(f"{w:.4g}" for w in np.linalg.eigvalsh(I))


#: The triangle inequalities on principal moments l as rows: _A @ l >= 0
#: (their sums two by two give l >= 0).
_A = np.array([[-1.0, 1.0, 1.0], [1.0, -1.0, 1.0], [1.0, 1.0, -1.0]])


def _triangle(w: np.ndarray) -> np.ndarray:
    """The point of the cone _A l >= 0 nearest to w: the projection onto
    the subspace where some of the rows are 0, the nearest of those that
    lie in the cone (the projection onto a convex cone lies on one of its
    faces, and is the projection onto that face's span)."""
    best, dist = np.zeros(3), float(w @ w)  # the apex, where all three are 0
    for rows in ([], [0], [1], [2], [0, 1], [0, 2], [1, 2]):
        A = _A[rows]
        p = w - A.T @ np.linalg.solve(A @ A.T, A @ w) if rows else w
        if np.all(_A @ p >= -1e-12 * np.abs(w).max()) and float((p - w) @ (p - w)) < dist:
            best, dist = p, float((p - w) @ (p - w))
    return np.maximum(best, 0.0)


def nearest_physical(inertial: Inertial) -> Tuple[Inertial, str]:
    """The physical inertia nearest to `inertial` (module docstring) and
    what was changed, in words.

    >>> bad = Inertial(1.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.1, 0.0, 0.1))
    >>> good, what = nearest_physical(bad)
    >>> np.round(good.inertia, 4) + 0.0
    array([0.7333, 0.    , 0.    , 0.3667, 0.    , 0.3667])
    >>> what
    'principal moments 0.1, 0.1, 1 kg m^2 -> 0.3667, 0.3667, 0.7333 kg m^2'
    """
    if inertial.mass == 0:
        return (replace(inertial, inertia=(0.0,) * 6),
                f"mass 0 kg with principal moments {_moments(_matrix(inertial.inertia))} kg m^2 "
                "-> no inertia (a massless link has none)")
    Ic = _matrix(inertial.inertia)
    w, V = np.linalg.eigh(Ic)
    new = (V * _triangle(w)) @ V.T
    new = (new + new.T) / 2
    return (replace(inertial, inertia=_packed(new)),
            f"principal moments {_moments(Ic)} kg m^2 -> {_moments(new)} kg m^2")
