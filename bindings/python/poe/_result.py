"""poe.Result: a solved problem's motion, sampled, and what the solver
reported; saved to and loaded from .npz files (docs/problems.md)."""
from __future__ import annotations

import os
from dataclasses import MISSING, dataclass, field, fields
from typing import BinaryIO, Dict, Mapping, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._spline import BSpline

__all__ = ["LEVELS", "Result", "STARTS", "SUCCESS"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
#: Ipopt's statuses of a converged solve: Solve_Succeeded, Solved_To_Acceptable_Level.
SUCCESS = (0, 1)
#: Result.levels: one row per level of the solve (one without refinement).
LEVELS = np.dtype([("control_points", "i8"), ("status_code", "i8"), ("initial_cost", "f8"),
                   ("cost", "f8"), ("effort", "f8"), ("violation", "f8"), ("iterations", "i8"),
                   ("solve_time", "f8")])
#: Result.starts: one row per initial guess; `cost` and `status_code` its
#: screening solve's, `refined_cost` (NaN: not refined) and
#: `control_points` where its refinement ended.
STARTS = np.dtype([("start", "i8"), ("kind", "U16"), ("status", "U40"), ("status_code", "i8"),
                   ("feasible", "?"), ("cost", "f8"), ("effort", "f8"), ("violation", "f8"),
                   ("iterations", "i8"), ("solve_time", "f8"), ("refined_cost", "f8"),
                   ("control_points", "i8")])


@dataclass
class Result:
    """A solved problem: the motion sampled uniformly over [0, T] and what
    the solver reports.

    t (N,) [s]; q, qd, qdd (N, n) [rad, rad/s, rad/s^2 or m, m/s, m/s^2];
    tau (N, n) the joint torques [N m or N] the drives must give (rigid
    body plus armature and friction when the problem has drives); the B-spline
    control points (m, n), duration [s] and payload [kg] of the solution;
    cost and initial_cost (the full objective), effort and initial_effort
    (J alone); status (Ipopt's return status, named), iterations,
    solve_time [s], violation (max constraint violation); history: the
    (iteration, cost, violation) of every iteration; hessian: the one Ipopt
    used, "newton", "gauss-newton" or "limited-memory" ([solver] hessian);
    violations: for a solve that did not converge, the constraint rows left
    violated most, named (kind, joint or entry, time, value, bounds);
    joint_types: "revolute", "continuous" or "prismatic" per joint.

    How well the limits hold: dense_violation, by limit kind ("velocity",
    "acceleration", "jerk", "torque", "cartesian N" for [[cartesian]] entry N),
    the largest violation over a 2 kHz grid of the motion (relative to the
    limit; m or rad for a Cartesian bound; 0: within it); rows, the
    constraint rows of the last NLP solved; refine_passes, the solves the
    dense-grid refinement added; refined, False when its pass limit came
    before the torques held on its grid to 1e-4 of their limits;
    added_rows, the rows it added as (kind, joint, s = t / T), for another
    solver to build the NLP poe ended with (not saved: the .npz has the
    motion).

    levels (LEVELS): each level of the solve, coarsest first (control
    points, status, cost at its start and end, effort, violation,
    iterations, time), and converged: whether the last change of the cost
    was within [trajectory] refine's tol; starts (STARTS): every initial
    guess of [solver] starts, its kind, status, cost and refined cost, so
    that the spread shows.

    With [[loop]]s, loop_wrench (N, loops, 6) is each cut's wrench on its
    first frame's body, (force [N], moment [N m] about the cut point), in
    the base frame: tau = RNEA(q, qd, qdd) + drives + sum_l J_l^T w_l, J_l =
    J_B - J_A the loop's Jacobian (poe.Model.loop_jacobian); and loop_gap is
    the largest closure error of the loops on a 2 kHz grid [m or rad]
    (both empty or 0 without loops)."""

    t: Array
    q: Array
    qd: Array
    qdd: Array
    tau: Array
    joint_names: Tuple[str, ...]
    control_points: Array
    degree: int
    duration: float
    payload: float
    cost: float
    initial_cost: float
    effort: float
    initial_effort: float
    status: str
    status_code: int
    iterations: int
    solve_time: float
    violation: float
    history: Array = field(default_factory=lambda: np.zeros((0, 3)))
    problem: str = ""
    hessian: str = ""
    loop_wrench: Array = field(default_factory=lambda: np.zeros((0, 0, 6)))
    loop_gap: float = 0.0
    violations: Tuple[str, ...] = ()
    joint_types: Tuple[str, ...] = ()
    dense_violation: Dict[str, float] = field(default_factory=dict)
    rows: int = 0
    refine_passes: int = 0
    refined: bool = True
    added_rows: Tuple[Tuple[str, int, float], ...] = ()
    levels: NDArray[np.void] = field(default_factory=lambda: np.zeros(0, LEVELS))
    converged: bool = False
    starts: NDArray[np.void] = field(default_factory=lambda: np.zeros(0, STARTS))

    @property
    def success(self) -> bool:
        """True if Ipopt converged (Solve_Succeeded or Solved_To_Acceptable_Level)."""
        return self.status_code in SUCCESS

    def spline(self) -> BSpline:
        """The solution as a BSpline (over [0, duration])."""
        return BSpline(self.degree, self.control_points, self.duration)

    def save(self, path: Union[PathLike, BinaryIO]) -> None:
        """Writes the result to the .npz file `path`, exactly as named (numpy's
        savez would add ".npz" to a name without it), or to a binary file
        object: numpy arrays, strings as 0-d arrays."""
        arrays = dict(t=self.t, q=self.q, qd=self.qd, qdd=self.qdd, tau=self.tau,
                      joint_names=np.array(self.joint_names), control_points=self.control_points,
                      degree=self.degree, duration=self.duration, payload=self.payload,
                      cost=self.cost, initial_cost=self.initial_cost, effort=self.effort,
                      initial_effort=self.initial_effort, status=self.status,
                      status_code=self.status_code, iterations=self.iterations,
                      solve_time=self.solve_time, violation=self.violation,
                      history=self.history, problem=self.problem,
                      hessian=self.hessian, violations=np.array(self.violations, dtype=str),
                      joint_types=np.array(self.joint_types, dtype=str),
                      dense_violation=_table(self.dense_violation), rows=self.rows,
                      refine_passes=self.refine_passes, refined=self.refined,
                      levels=self.levels, converged=self.converged, starts=self.starts,
                      loop_wrench=self.loop_wrench, loop_gap=self.loop_gap)
        if hasattr(path, "write"):
            np.savez(path, **arrays)
            return
        with open(path, "wb") as f:
            np.savez(f, **arrays)

    @classmethod
    def load(cls, path: PathLike) -> "Result":
        """A Result back from save(); ValueError naming the file if it is not
        one (older files lack violations, joint_types and hessian)."""
        try:
            with np.load(path, allow_pickle=False) as z:
                get = {k: z[k] for k in z.files}
        except OSError as e:
            raise ValueError(f"{os.fspath(path)}: cannot read it ({e.strerror or e})") from None
        except (ValueError, EOFError) as e:  # not a zip of arrays, or a truncated one
            raise ValueError(f"{os.fspath(path)}: not a result file of poe solve (.npz): "
                             f"{e}") from None
        missing = [f.name for f in fields(cls) if f.default is MISSING and
                   f.default_factory is MISSING and f.name not in get]
        if missing:
            raise ValueError(f"{os.fspath(path)}: not a result file of poe solve: it lacks "
                             f"{', '.join(missing)}")
        scalar = lambda k, f: f(get[k][()])  # noqa: E731
        strings = lambda k: tuple(str(x) for x in get.get(k, ()))  # noqa: E731
        return cls(t=get["t"], q=get["q"], qd=get["qd"], qdd=get["qdd"], tau=get["tau"],
                   joint_names=strings("joint_names"),
                   control_points=get["control_points"], degree=scalar("degree", int),
                   duration=scalar("duration", float), payload=scalar("payload", float),
                   cost=scalar("cost", float), initial_cost=scalar("initial_cost", float),
                   effort=scalar("effort", float), initial_effort=scalar("initial_effort", float),
                   status=scalar("status", str), status_code=scalar("status_code", int),
                   iterations=scalar("iterations", int), solve_time=scalar("solve_time", float),
                   violation=scalar("violation", float), history=get["history"],
                   problem=scalar("problem", str),
                   hessian=scalar("hessian", str) if "hessian" in get else "",
                   violations=strings("violations"), joint_types=strings("joint_types"),
                   dense_violation={str(k): float(v) for k, v in
                                    get.get("dense_violation", _table({}))},
                   rows=scalar("rows", int) if "rows" in get else 0,
                   refine_passes=scalar("refine_passes", int) if "refine_passes" in get else 0,
                   refined=scalar("refined", bool) if "refined" in get else True,
                   levels=get.get("levels", np.zeros(0, LEVELS)),
                   converged=scalar("converged", bool) if "converged" in get else False,
                   starts=get.get("starts", np.zeros(0, STARTS)),
                   loop_wrench=get.get("loop_wrench", np.zeros((0, 0, 6))),
                   loop_gap=scalar("loop_gap", float) if "loop_gap" in get else 0.0)


def _table(violations: Mapping[str, float]) -> np.ndarray:
    """dense_violation as the .npz holds it: a structured array of (kind,
    violation)."""
    return np.array(list(violations.items()), dtype=[("kind", "U32"), ("violation", "f8")])
