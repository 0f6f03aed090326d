"""What a problem file asks of the motion, to draw beside it: the targets
of its [[cartesian]] entries (a point of a link at a time).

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
    slide along, the axes the entry leaves free), the interval [t0, t1]
    [s] it applies to (t0 = t1: an instant), a label."""

    kind: str
    points: Array
    free: Array
    t0: float
    t1: float
    label: str


def _time(at: Any, duration: float) -> float:
    """An entry's `at`: "start", "end" (and, as issue 2/6 plans, a time)."""
    if at == "end":
        return duration
    if isinstance(at, (int, float)) and not isinstance(at, bool):
        return float(at)
    return 0.0


def target(entry: Mapping[str, Any], index: int, duration: float) -> List[Mark]:
    """[[cartesian]] with a `position`: where the link's point must be."""
    p = np.asarray(entry["position"], dtype=np.float64).reshape(1, 3)
    axes = str(entry.get("axes", "xyz"))
    free = np.eye(3)[[k for k, a in enumerate("xyz") if a not in axes]]
    t = _time(entry.get("at", "start"), duration)
    return [Mark("target", p, free, t, t, f"[[cartesian]] {index + 1}: {entry.get('link', '?')} "
                                          f"at {t:.2f} s")]


#: The key that makes a [[cartesian]] entry a kind, and the kind's function.
KINDS: Dict[str, Callable[[Mapping[str, Any], int, float], List[Mark]]] = {
    "position": target,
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
    return [m for m in out if np.all(np.isfinite(m.points)) and math.isfinite(m.t0)]
