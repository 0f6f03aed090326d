"""Inverse kinematics: joint positions that put a link's frame (or a point
on it) at a target pose, by damped least squares on the Jacobian of the
product of exponentials, within the joint limits.

The error of the frame at q against the target (R_t, p_t), in base axes,
is the twist e = (log(R_t R^T), p_t - p) (angular first, as the
Jacobian's rows; only the position part for a position target). Each step
solves the Levenberg-Marquardt system

    (J^T J + lambda 1) dq = J^T e,   lambda = |e|^2 + lambda_0,

(Sugihara, "Solvability-unconcerned inverse kinematics by the
Levenberg-Marquardt method", IEEE T-RO 2011: the damping vanishes with the
error, so the steps turn into Gauss-Newton's near a solution and stay
short far from it or near a singularity), clips q + dq to the limits, and
keeps the step if the error went down; otherwise the damping grows tenfold
and the step is tried again. Joints held at a limit that the step would
push beyond are left out of the next solve, so that the others take up the
motion. A descent can end in a local minimum (the error's gradient J^T e
vanishes away from a solution, often against the limits): then it starts
again from random joint positions within the limits, `restarts` times at
most, the same ones at every call.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._args import real_array
from ._poe_cffi import ffi, lib

if TYPE_CHECKING:
    from ._model import Model

__all__ = ["IKResult", "inverse_kinematics"]

Array = NDArray[np.float64]
_DOUBLES = ffi.typeof("double[]")
#: The damping lambda = mu |e|^2 + LAMBDA_0: mu starts at MU, halves after
#: an accepted step (down to MU_MIN) and grows tenfold after a rejected one;
#: beyond MU_MAX no step lowers the error.
MU, MU_MIN, MU_MAX, LAMBDA_0 = 1e-2, 1e-6, 1e8, 1e-12


@dataclass(frozen=True)
class IKResult:
    """What inverse_kinematics found: q (n,) [rad or m]; success, when both
    errors are within the tolerances; status "converged", "max_iterations"
    (not there yet after the iterations allowed) or "stalled" (no step
    lowers the error: a target out of reach, or local minima only); the
    errors left, position [m] and rotation [rad] (0 for a position
    target), of the best descent; the iterations taken, restarts included."""

    q: Array
    success: bool
    status: str
    position_error: float
    rotation_error: float
    iterations: int


def _log(R: Array) -> Array:
    """so(3) log of a rotation matrix (poe_so3_log): the axis times the angle."""
    R = np.ascontiguousarray(R, dtype=np.float64)
    w = np.empty(3)
    st = lib.poe_so3_log(ffi.from_buffer(_DOUBLES, R), ffi.from_buffer(_DOUBLES, w))
    if st != lib.POE_OK:
        raise ValueError("inverse_kinematics: the target's rotation is not a rotation matrix "
                         "(orthonormal, det +1)")
    return w


def _target(pose: ArrayLike) -> Tuple[Optional[Array], Array]:
    """(R_t or None for a position target, p_t) of a 4x4 pose or a (3,) position."""
    P = real_array(pose, "pose")
    if P.shape == (3,):
        if not np.isfinite(P).all():
            raise ValueError(f"pose: not finite: {P}")
        return None, P
    if P.shape != (4, 4):
        raise ValueError(f"pose: shape {P.shape}, expected (4, 4) (a homogeneous transform) or "
                         "(3,) (a position)")
    if not np.isfinite(P).all() or not np.allclose(P[3], [0, 0, 0, 1]):
        raise ValueError("pose: a homogeneous transform [R p; 0 0 0 1] of finite values")
    _log(P[:3, :3])  # refuses a matrix that is not a rotation
    return P[:3, :3].copy(), P[:3, 3].copy()


def inverse_kinematics(model: "Model", link_name: str, pose: ArrayLike, q0: ArrayLike,
                       point: Optional[ArrayLike] = None, tol: float = 1e-10,
                       max_iterations: int = 200, restarts: int = 20) -> IKResult:
    """See Model.inverse_kinematics."""
    R_t, p_t = _target(pose)
    q = real_array(q0, "q0")
    if q.shape != (model.nq,) or not np.isfinite(q).all():
        raise ValueError(f"q0: shape {q.shape} of finite values, expected ({model.nq},)")
    if not (tol > 0 and max_iterations >= 0 and restarts >= 0):
        raise ValueError(f"tol {tol}, max_iterations {max_iterations}, restarts {restarts}: "
                         "expected tol > 0, max_iterations >= 0 and restarts >= 0")
    offset = np.zeros(3) if point is None else real_array(point, "point")
    lower, upper = model.lower, model.upper

    def error(q: Array) -> Tuple[Array, Array]:
        H = model.frame_pose(q, link_name)
        e = np.concatenate([_log(R_t @ H[:3, :3].T) if R_t is not None else np.zeros(3),
                            p_t - H[:3, :3] @ offset - H[:3, 3]])
        return e, model.jacobian(q, link_name, point=point)

    # random restarts within the limits (+-pi where there are none), the same every call
    rng = np.random.default_rng(0)
    lo, hi = np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper,
                                                                  np.pi)
    best, total = None, 0
    for attempt in range(restarts + 1):
        start = np.clip(q, lower, upper) if attempt == 0 else rng.uniform(lo, hi)
        r = _descend(error, start, lower, upper, R_t is not None, tol, max_iterations)
        total += r.iterations
        if best is None or r.position_error + r.rotation_error < \
                best.position_error + best.rotation_error:
            best = r
        if best.success:
            break
    assert best is not None
    return IKResult(best.q, best.success, best.status, best.position_error, best.rotation_error,
                    total)


def _descend(error: Callable[[Array], Tuple[Array, Array]], q: Array, lower: Array,
             upper: Array, rotation: bool, tol: float, max_iterations: int) -> IKResult:
    """Damped least squares from q (the module docstring)."""
    rows = slice(0, 6) if rotation else slice(3, 6)
    n = q.size
    e, J = error(q)
    mu = MU
    status, k = "max_iterations", 0
    while k < max_iterations and not _converged(e, rotation, tol):
        k += 1
        Jr, er = J[rows], e[rows]
        free = np.ones(n, bool)
        for _ in range(3):  # leave out the joints the step drives into a limit
            A = Jr[:, free]
            dq = np.zeros(n)
            dq[free] = np.linalg.solve(A.T @ A + (mu * (er @ er) + LAMBDA_0)
                                       * np.eye(int(free.sum())), A.T @ er)
            pushed = ((q <= lower) & (dq < 0)) | ((q >= upper) & (dq > 0))
            if not (pushed & free).any():
                break
            free &= ~pushed
        trial = np.clip(q + dq, lower, upper)
        e_new, J_new = error(trial)
        if e_new[rows] @ e_new[rows] < er @ er:
            q, e, J = trial, e_new, J_new
            mu = max(mu / 2, MU_MIN)
        else:
            mu *= 10
            if mu > MU_MAX:
                status = "stalled"
                break
    if _converged(e, rotation, tol):
        status = "converged"
    return IKResult(q, status == "converged", status, float(np.linalg.norm(e[3:])),
                    float(np.linalg.norm(e[:3])), k)


def _converged(e: Array, rotation: bool, tol: float) -> bool:
    return bool(np.linalg.norm(e[3:]) <= tol and (not rotation or np.linalg.norm(e[:3]) <= tol))
