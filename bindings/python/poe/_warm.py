"""Starting points from other motions: the straight line's blend of the
ends, and a neighbour's control points moved to another problem's ends and
limits (the warm starts of sweeps, the residuals of motion primitives)."""
from __future__ import annotations

from typing import Any, Mapping, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from ._loops import Loop
from ._model import Model
from ._schema import value
from ._spline import BSpline

__all__ = ["straight_line_blend", "end_rows", "shifted_control_points", "within_limits",
           "loop_guess"]

Array = NDArray[np.float64]


def straight_line_blend(m: int, a: int, b: int) -> Array:
    """f (m,) of poe_trajectory_straight_line: row i of the straight line is
    q0 + f_i (q1 - q0); the first a rows are 0, the last b rows 1.

    >>> straight_line_blend(5, 2, 2).tolist()
    [0.0, 0.0, 0.5, 1.0, 1.0]
    """
    k = np.clip(np.arange(m) - a + 1, 0, m - a - b + 1)
    return k / (m - a - b + 1)


def end_rows(spec: Mapping[str, Any], degree: int) -> Tuple[int, int]:
    """Rows tied to the start and to the end of the problem dict `spec`
    (its rest conditions)."""
    r = (degree + 1) // 2
    return (r if value(spec, "trajectory", "rest_start") else 1), \
        (r if value(spec, "trajectory", "rest_end") else 1)


def shifted_control_points(P: Array, q0: Array, q1: Array, spec: Mapping[str, Any],
                           degree: int) -> Array:
    """A neighbour's control points P (m, n) moved to the fixed ends q0, q1
    of another problem: P + the straight-line blend of the end differences
    (a free end keeps the neighbour's). The tied rows stay tied."""
    a, b = end_rows(spec, degree)
    f = straight_line_blend(P.shape[0], a, b)[:, None]
    d0 = 0 * q0 if value(spec, "trajectory", "free_start") else q0 - P[0]
    d1 = 0 * q1 if value(spec, "trajectory", "free_end") else q1 - P[-1]
    return P + (1 - f) * d0[None, :] + f * d1[None, :]


def within_limits(P: Array, spec: Mapping[str, Any], degree: int, lower: Array,
                  upper: Array) -> Array:
    """Control points (m, n) for the [initial] of the problem dict `spec`:
    the rows not tied to an end clipped into the joint limits [lower, upper]
    when the problem bounds them (the optimizer rejects an initial guess
    outside its bounds)."""
    if not value(spec, "limits", "position"):
        return P
    a, b = end_rows(spec, degree)
    out = np.array(P, dtype=np.float64)
    out[a:out.shape[0] - b] = np.clip(out[a:out.shape[0] - b], lower, upper)
    return out


def loop_guess(model: Model, loops: Sequence[Loop], degree: int, m: int, ends: Tuple[int, int],
               q0: Array, q1: Array, locked: Sequence[int] = ()) -> Array:
    """Control points (m, n) of a first guess that closes the loops: the
    straight line from q0 to q1 (the optimizer's own first guess) sampled at
    4 m times, each sample moved onto the loops (Model.close_loops, the
    locked joints kept), and the B-spline fitted to those by least squares,
    its first and last `ends` rows tied to q0 and q1."""
    a, b = ends
    line = q0 + straight_line_blend(m, a, b)[:, None] * (q1 - q0)[None, :]
    s = np.linspace(0.0, 1.0, 4 * m)
    B = BSpline(degree, np.eye(m), 1.0).sample(s)[0]  # (4 m, m): the basis
    closed = np.array([model.close_loops(q, loops, fixed=locked) for q in B @ line])
    P = line.copy()
    inner = slice(a, m - b)
    rest = closed - B[:, :a] @ line[:a] - B[:, m - b:] @ line[m - b:]
    P[inner] = np.linalg.lstsq(B[:, inner], rest, rcond=None)[0]
    return P
