"""What the C optimizer reports of a solve (poe_opt_result, poe_opt_level)
and of its constraint rows at an iterate (poe_nlp_row_info), as plain
Python records."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Tuple

__all__ = ["Level", "Outcome", "Row"]


@dataclass
class Row:
    """One constraint row of the NLP at an iterate: its kind ("velocity",
    "torque", "passive", "position", "rotation", "tilt", or the C term's
    name), its joint (the axis 0..2 of a Cartesian row; -1: none), its entry
    (the [[cartesian]] entry's index; -1: none), its time as a fraction
    s = t / T (-1: none), its value and bounds."""
    kind: str
    joint: int
    entry: int
    s: float
    value: float
    low: float
    high: float

    @property
    def excess(self) -> float:
        """How far the value is outside its bounds (0 inside)."""
        return max(self.low - self.value, self.value - self.high, 0.0)


@dataclass
class Level:
    """One level of a refined solve (poe_opt_level)."""
    control_points: int
    status_code: int
    initial_cost: float
    cost: float
    effort: float
    violation: float
    iterations: int
    solve_time: float


@dataclass
class Outcome:
    """What poe_opt_solve reports (poe_opt_result); a refined solve's
    levels, and whether the last change of the cost was within tol."""
    status: str
    status_code: int
    cost: float
    initial_cost: float
    effort: float
    initial_effort: float
    iterations: int
    solve_time: float
    violation: float
    hessian: str
    rows: int = 0
    refine_passes: int = 0
    refined: bool = True
    added: List[Tuple[str, int, float]] = field(default_factory=list)  # the refinement's
    # rows: (kind, joint, s = t / T)
    control_points: int = 0
    levels: List[Level] = field(default_factory=list)
    converged: bool = False

    def level(self) -> Level:
        """This solve as one level."""
        return Level(self.control_points, self.status_code, self.initial_cost, self.cost,
                     self.effort, self.violation, self.iterations, self.solve_time)
