"""A minimum-effort problem file (docs/problems.md) as the anchors read it.

The anchors solve the problem a file states, not poe's discretization of
it: rest to rest from [start] q to [goal] q in a fixed [trajectory]
duration, J = integral over [0, T] of 1/2 sum_j (w_j tau_j)^2 dt, the
joint limits ([limits] position) everywhere, and the URDF's velocity and
effort limits when [limits] velocity / torque ask for them. Only the keys
below are read; any other is refused, so that an anchor never silently
solves a different problem than poe does.
"""
from __future__ import annotations

import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
import compare_casadi as cc  # noqa: E402

SUPPORTED = {"model": {"urdf", "gravity"},
             "trajectory": {"degree", "control_points", "duration", "locked"},
             "start": {"q"}, "goal": {"q"}, "cost": {"effort", "weights"},
             "limits": {"position", "velocity", "torque", "check_points"},
             "solver": None}  # poe's solver options: not part of the problem


@dataclass
class Task:
    """name: the file's stem; urdf: its model's path; names: the movable
    joints in URDF order; q0, q1 (n,); T [s]; lower, upper: position bounds
    (locked joints fixed at q0; +-inf without [limits] position); vmax, tmax:
    velocity and effort limits (inf where off); w: the effort weights;
    locked: the locked joints' indices; gravity (3,); rest_acceleration:
    the ends also have zero acceleration (quintic paths); robot: the URDF
    as tools/compare_casadi.py reads it (for its RNEA)."""
    name: str
    path: Path
    spec: Dict[str, Any]
    urdf: Path
    names: List[str]
    q0: np.ndarray
    q1: np.ndarray
    T: float
    lower: np.ndarray
    upper: np.ndarray
    vmax: np.ndarray
    tmax: np.ndarray
    w: np.ndarray
    locked: List[int]
    gravity: np.ndarray
    rest_acceleration: bool
    robot: "cc.Robot"

    @property
    def n(self) -> int:
        return len(self.names)

    @property
    def free(self) -> List[int]:
        """The joints that move (not locked)."""
        return [j for j in range(self.n) if j not in self.locked]

    @classmethod
    def from_toml(cls, path: Path) -> "Task":
        path = Path(path)
        spec = tomllib.loads(path.read_text())
        for table, value in spec.items():
            if table not in SUPPORTED:
                raise ValueError(f"{path}: [{table}] is not a minimum-effort key the anchors read")
            extra = set(value) - SUPPORTED[table] if SUPPORTED[table] is not None else set()
            if extra:
                raise ValueError(f"{path}: [{table}] {', '.join(sorted(extra))}: not read by "
                                 "the anchors")
        g = lambda t, k, d: spec.get(t, {}).get(k, d)  # noqa: E731
        if float(g("cost", "effort", 1.0)) != 1.0:
            raise ValueError(f"{path}: the anchors need [cost] effort = 1")
        urdf = (path.parent / spec["model"]["urdf"]).resolve()
        robot = cc.Robot.from_urdf(urdf.read_text())
        robot.gravity = np.array(g("model", "gravity", [0.0, 0.0, -9.81]), float)
        names = robot.names
        q0 = cc._per_joint(names, g("start", "q", 0.0), 0.0)
        q1 = cc._per_joint(names, g("goal", "q", 0.0), 0.0)
        locked = [names.index(k) for k in g("trajectory", "locked", [])]
        lower = np.array([j.lower for j in robot.joints])
        upper = np.array([j.upper for j in robot.joints])
        if not g("limits", "position", True):
            lower, upper = np.full(len(names), -np.inf), np.full(len(names), np.inf)
        lower[locked] = upper[locked] = q0[locked]
        inf = np.full(len(names), np.inf)
        vmax = np.array([j.velocity for j in robot.joints]) if g("limits", "velocity", False) \
            else inf
        tmax = np.array([j.effort for j in robot.joints]) if g("limits", "torque", False) \
            else inf
        return cls(path.stem, path, spec, urdf, names, q0, q1,
                   float(g("trajectory", "duration", 1.0)), lower, upper, vmax, tmax,
                   cc._per_joint(names, g("cost", "weights", 1.0), 1.0), locked,
                   robot.gravity, int(g("trajectory", "degree", 3)) == 5, robot)

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Position bounds, finite: unlimited joints within +-2 pi of the
        straight line (for drawing initial guesses only)."""
        lo = np.where(np.isfinite(self.lower), self.lower, np.minimum(self.q0, self.q1) - 2 * np.pi)
        hi = np.where(np.isfinite(self.upper), self.upper, np.maximum(self.q0, self.q1) + 2 * np.pi)
        return lo, hi
