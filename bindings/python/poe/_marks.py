"""What a problem file asks of the motion, to draw beside it: the targets
of its [[cartesian]] waypoints (a point of a link at a time) and the planes
of its path bounds (a coordinate of a link's point bounded over an
interval).

One function per kind of entry, named in KINDS by the key that makes an
entry that kind; each turns an entry into Marks: geometry in the base
frame and the time (or the interval) it applies to.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["KINDS", "Mark", "marks"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Mark:
    """A thing drawn for a problem: kind "target" (a point the link's point
    must reach: `points` (1, 3), `free` the unit directions (k, 3) it may
    slide along, the axes the entry leaves free) or "plane" (a bound on
    one coordinate: `points` (1, 3) a point of the plane, `free` its two
    directions), the interval [t0, t1] [s] it applies to (t0 = t1: an
    instant), a label."""

    kind: str
    points: Array
    free: Array
    t0: float
    t1: float
    label: str


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _time(entry: Mapping[str, Any], duration: float) -> float:
    """A waypoint's instant [s]: `at` ("start", "end" or a time) or
    `at_fraction` of the duration."""
    if _number(entry.get("at_fraction")):
        return float(entry["at_fraction"]) * duration
    at = entry.get("at", "start")
    if at == "end":
        return duration
    return float(at) if _number(at) else 0.0


def _interval(entry: Mapping[str, Any], duration: float) -> Sequence[float]:
    """A path constraint's interval [s]: `during` ("all" or [t0, t1]) or
    `during_fraction` of the duration."""
    span = entry.get("during_fraction")
    scale = duration
    if span is None:
        span, scale = entry.get("during", "all"), 1.0
    if span == "all":
        return (0.0, duration)
    if isinstance(span, Sequence) and len(span) == 2 and all(_number(x) for x in span):
        return (float(span[0]) * scale, float(span[1]) * scale)
    return (math.nan, math.nan)


def target(entry: Mapping[str, Any], index: int, duration: float) -> List[Mark]:
    """[[cartesian]] with a `position`: where the link's point must be."""
    p = np.asarray(entry["position"], dtype=np.float64).reshape(1, 3)
    axes = str(entry.get("axes", "xyz"))
    free = np.eye(3)[[k for k, a in enumerate("xyz") if a not in axes]]
    t = _time(entry, duration)
    return [Mark("target", p, free, t, t, f"[[cartesian]] {index + 1}: {entry.get('link', '?')} "
                                          f"at {t:.2f} s")]


def _planes(entry: Mapping[str, Any], index: int, duration: float, side: str) -> List[Mark]:
    """The planes of a path constraint's `side` ("lower" or "upper"): one
    per bounded axis, through the base frame's origin's projection."""
    bounds = entry[side]
    if not isinstance(bounds, Mapping):
        return []
    t0, t1 = _interval(entry, duration)
    out = []
    for a, value in bounds.items():
        if a not in ("x", "y", "z") or not _number(value):
            continue
        k = "xyz".index(a)
        p = np.zeros((1, 3))
        p[0, k] = value
        free = np.eye(3)[[j for j in range(3) if j != k]]
        op = ">=" if side == "lower" else "<="
        out.append(Mark("plane", p, free, t0, t1, f"[[cartesian]] {index + 1}: "
                                                  f"{entry.get('link', '?')} {a} {op} {value}"))
    return out


def lower(entry: Mapping[str, Any], index: int, duration: float) -> List[Mark]:
    """[[cartesian]] with `lower`: the planes the link's point stays above."""
    return _planes(entry, index, duration, "lower")


def upper(entry: Mapping[str, Any], index: int, duration: float) -> List[Mark]:
    """[[cartesian]] with `upper`: the planes the link's point stays below."""
    return _planes(entry, index, duration, "upper")


#: The key that makes a [[cartesian]] entry a kind, and the kind's function.
KINDS: Dict[str, Callable[[Mapping[str, Any], int, float], List[Mark]]] = {
    "position": target, "lower": lower, "upper": upper,
}


def marks(spec: Mapping[str, Any], duration: float) -> List[Mark]:
    """The Marks of a problem dict (its [[cartesian]] entries)."""
    out: List[Mark] = []
    entries: Sequence[Any] = spec.get("cartesian", []) or []
    for k, entry in enumerate(entries):
        if not isinstance(entry, Mapping):
            continue
        for key, make in KINDS.items():
            if key in entry:
                out.extend(make(entry, k, duration))
    return [m for m in out if np.all(np.isfinite(m.points)) and math.isfinite(m.t0)
            and math.isfinite(m.t1)]
