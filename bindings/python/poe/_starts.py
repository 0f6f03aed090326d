"""Initial guesses of a multi-start solve ([solver] starts): besides the
problem's own (the straight line, or its [initial]), paths through via
points drawn within the joint limits (one or two: elbow flips, swings back
and forth), time-warped straight lines (each joint moving over its own
part of the motion), and with [initial] primitives the blends of the
sweep's motions nearest the problem's blend. Start k's draw depends on the
seed and k only: the first N starts are the same whatever the number of
starts or of workers.

>>> knots = greville(3, 6); knots[0], knots[-1], len(knots)
(0.0, 1.0, 6)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional

import numpy as np
from numpy.typing import NDArray

from ._blend import Primitives
from ._warm import end_rows, within_limits

__all__ = ["Start", "draw", "greville", "own_kind"]

Array = NDArray[np.float64]
#: The kinds drawn after the problem's own guess (and the primitives), in turn.
KINDS = ("via", "warp", "via2")


@dataclass
class Start:
    """Start `index` of `kind`: the control points (m, n) and the duration
    [s] it starts from; `control_points` None for the problem's own guess."""
    index: int
    kind: str
    control_points: Optional[Array]
    duration: float


def greville(degree: int, m: int) -> Array:
    """The Greville abscissae (m,) of the clamped uniform basis on [0, 1]:
    the times the control points sit at, so that control points sampled
    from a path there follow it (exactly for a straight line)."""
    U = np.concatenate([np.zeros(degree), np.linspace(0.0, 1.0, m - degree + 1),
                        np.ones(degree)])
    return np.array([U[i + 1:i + degree + 1].mean() for i in range(m)])


def _box(s: Any, model: Any) -> Array:
    """Where via points are drawn, (2, n): the joint limits where they are
    finite and bound the problem, else the ends' range widened by pi."""
    q0, q1 = s.q_start, s.q_end
    lo, hi = np.minimum(q0, q1) - math.pi, np.maximum(q0, q1) + math.pi
    if s.position_limits:
        lo = np.where(np.isfinite(model.lower), model.lower, lo)
        hi = np.where(np.isfinite(model.upper), model.upper, hi)
    return np.array([lo, hi])


def _path(xi: Array, times: Array, points: Array) -> Array:
    """The piecewise linear path through (times_k, points_k) at xi: (m, n)."""
    return np.stack([np.interp(xi, times, points[:, j]) for j in range(points.shape[1])],
                    axis=1)


def _draw_one(kind: str, rng: np.random.Generator, s: Any, model: Any, xi: Array) -> Array:
    q0, q1 = s.q_start, s.q_end
    if kind == "warp":  # joint j moves from a_j to b_j (fractions of T), straight
        a = rng.uniform(0.0, 0.6, q0.size)
        b = a + (1.0 - a) * rng.uniform(0.4, 1.0, q0.size)
        f = np.clip((xi[:, None] - a) / (b - a), 0.0, 1.0)
        return q0 + f * (q1 - q0)
    box = _box(s, model)
    count = 1 if kind == "via" else 2
    times = np.sort(rng.uniform(0.2, 0.8, count)) if count == 1 else \
        np.array([rng.uniform(0.15, 0.45), rng.uniform(0.55, 0.85)])
    via = rng.uniform(box[0], box[1], (count, q0.size))
    return _path(xi, np.concatenate([[0.0], times, [1.0]]), np.vstack([q0, via, q1]))


def _primitive_blends(s: Any, spec: Mapping[str, Any], count: int) -> List[Array]:
    """With [initial] primitives: the blends, for the problem's ends, of
    the sweep's motions whose weights are nearest the problem's blend."""
    init = spec.get("initial", {})
    if count <= 0 or "primitives" not in init or s.initial is None:
        return []
    prim = Primitives.load(init["primitives"])
    R = s.initial.control_points - prim.blend(s.q_start, s.q_end, np.zeros(prim.k))
    w = np.linalg.lstsq(prim.components.reshape(prim.k, -1).T, (R - prim.mean).ravel(),
                        rcond=None)[0]
    order = np.argsort(((prim.weights - w) ** 2).sum(axis=1), kind="stable")
    return [prim.blend(s.q_start, s.q_end, prim.weights[i]) for i in order[:count]]


def own_kind(s: Any, spec: Mapping[str, Any]) -> str:
    """The kind of the problem's own initial guess: "line" (the straight
    line), "initial" ([initial] control_points) or "primitives"."""
    if "primitives" in spec.get("initial", {}):
        return "primitives"
    return "initial" if s.initial is not None else "line"


def draw(s: Any, model: Any, spec: Mapping[str, Any], count: int, seed: int) -> List[Start]:
    """`count` starts of the problem of Settings `s` on `model` (its dict
    `spec`): start 0 is the problem's own guess, then up to a quarter of
    primitives' blends, then via points and warps in turn, each drawn by
    its own generator (seed, k). A free duration is drawn log-uniformly
    within its bounds (start 0 keeps the problem's)."""
    m, degree = s.control_points, s.degree
    xi = greville(degree, m)
    a, b = end_rows(spec, degree)
    starts = [Start(0, own_kind(s, spec), None, s.duration)]
    for P in _primitive_blends(s, spec, (count - 1) // 4):
        starts.append(Start(len(starts), "primitive", P, s.duration))
    free_T = s.duration_min < s.duration_max
    while len(starts) < count:
        k = len(starts)
        rng = np.random.default_rng([seed, k])
        kind = KINDS[(k - 1) % len(KINDS)]
        P = _draw_one(kind, rng, s, model, xi)
        T = float(np.exp(rng.uniform(math.log(s.duration_min), math.log(s.duration_max)))) \
            if free_T else s.duration
        starts.append(Start(k, kind, P, T))
    for st in starts[1:]:
        P = st.control_points
        P[:a], P[m - b:] = s.q_start, s.q_end
        P[:, s.locked] = s.q_start[s.locked]
        st.control_points = within_limits(P, spec, degree, model.lower, model.upper)
    return starts
