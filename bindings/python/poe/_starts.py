"""Initial guesses of a multi-start solve ([solver] starts): besides the
problem's own (the straight line, or its [initial]), smooth rest-to-rest
paths through via points drawn within the joint limits (one: a bump from
the straight line; two: a path stopping at each), time-warped straight
lines (each joint its own monotone warp), and with [initial] primitives
the blends of the sweep's motions nearest the problem's blend. Start k's
draw depends on the seed and k only: the first N starts are the same
whatever the number of starts or of workers. Hops: moves of a refined
optimum's control points by a rest-to-rest bump (_multistart).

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

__all__ = ["Start", "draw", "greville", "hops", "own_kind", "smoothstep"]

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


def smoothstep(s: Array) -> Array:
    """The quintic 0 -> 1 on [0, 1] with zero slope and curvature at both
    ends: a rest-to-rest profile."""
    s = np.clip(s, 0.0, 1.0)
    return s ** 3 * (10 - 15 * s + 6 * s ** 2)


def _bump(xi: Array, sv: float) -> Array:
    """0 -> 1 -> 0 on [0, 1], at rest at 0, sv and 1 (smoothstep both ways)."""
    return np.where(xi < sv, smoothstep(xi / sv), smoothstep((1 - xi) / (1 - sv)))


def _draw_one(kind: str, rng: np.random.Generator, s: Any, model: Any, xi: Array) -> Array:
    """Control points (m, n) at the Greville abscissae xi of a path of `kind`."""
    q0, q1, n = s.q_start, s.q_end, s.q_start.size
    line = q0 + np.outer(smoothstep(xi), q1 - q0)
    if kind == "warp":  # u = s + c0 sin(2 pi s) / 2 pi + c1 sin(4 pi s) / 8 pi, per joint
        c = rng.uniform(-0.9, 0.9, (2, n))
        u = xi[:, None] + c[0] * np.sin(2 * np.pi * xi[:, None]) / (2 * np.pi) + \
            c[1] * np.sin(4 * np.pi * xi[:, None]) / (8 * np.pi)
        return q0 + smoothstep(u) * (q1 - q0)
    box = _box(s, model)
    if kind == "via":  # the line plus a bump 0 -> 1 -> 0 that reaches the via point at sv
        via, sv = rng.uniform(box[0], box[1]), rng.uniform(0.25, 0.75)
        return line + np.outer(_bump(xi, sv), via - (q0 + smoothstep(np.array(sv)) * (q1 - q0)))
    times = np.array([0.0, rng.uniform(0.2, 0.45), rng.uniform(0.55, 0.8), 1.0])
    points = np.vstack([q0, rng.uniform(box[0], box[1], (2, n)), q1])  # via2: stop at each
    k = np.clip(np.searchsorted(times, xi, side="right") - 1, 0, 2)
    f = smoothstep((xi - times[k]) / (times[k + 1] - times[k]))[:, None]
    return points[k] + f * (points[k + 1] - points[k])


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


#: A hop moves each joint by up to HOP [rad] (a bump 0 -> 1 -> 0 in time).
HOP = 1.5


def hops(s: Any, model: Any, spec: Mapping[str, Any], P: Array, count: int,
         seed: int) -> List[Array]:
    """`count` control points (m, n) around an optimum's P (m, n): P plus a
    rest-to-rest bump to a displacement drawn within +-HOP per joint at a
    time drawn in [0.2, 0.8], the ends and locked joints kept, within the
    limits; hop k drawn by its own generator (seed, 2^20, k), apart from
    the starts' (seed, k)."""
    m, degree = P.shape[0], s.degree
    xi = greville(degree, m)
    a, b = end_rows(spec, degree)
    out = []
    for k in range(count):
        rng = np.random.default_rng([seed, 1 << 20, k])
        d, sv = rng.uniform(-HOP, HOP, P.shape[1]), rng.uniform(0.2, 0.8)
        Q = P + np.outer(_bump(xi, sv), d)
        Q[:a], Q[m - b:] = P[:a], P[m - b:]
        Q[:, s.locked] = P[:, s.locked]
        out.append(within_limits(Q, spec, degree, model.lower, model.upper))
    return out
