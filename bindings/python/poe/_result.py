"""poe.Result: a solved problem's motion, sampled, and what the solver
reported; saved to and loaded from .npz files (docs/problems.md)."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._spline import BSpline

__all__ = ["Result"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]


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
    used, "newton", "gauss-newton" or "limited-memory" ([solver] hessian).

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

    @property
    def success(self) -> bool:
        """True if Ipopt converged (Solve_Succeeded or Solved_To_Acceptable_Level)."""
        return self.status_code in (0, 1)

    def spline(self) -> BSpline:
        """The solution as a BSpline (over [0, duration])."""
        return BSpline(self.degree, self.control_points, self.duration)

    def save(self, path: PathLike) -> None:
        """Writes the result to an .npz file (numpy arrays; strings as 0-d
        arrays)."""
        np.savez(path, t=self.t, q=self.q, qd=self.qd, qdd=self.qdd, tau=self.tau,
                 joint_names=np.array(self.joint_names), control_points=self.control_points,
                 degree=self.degree, duration=self.duration, payload=self.payload,
                 cost=self.cost, initial_cost=self.initial_cost, effort=self.effort,
                 initial_effort=self.initial_effort, status=self.status,
                 status_code=self.status_code, iterations=self.iterations,
                 solve_time=self.solve_time, violation=self.violation, history=self.history,
                 problem=self.problem,
                 hessian=self.hessian, loop_wrench=self.loop_wrench, loop_gap=self.loop_gap)

    @classmethod
    def load(cls, path: PathLike) -> "Result":
        """A Result back from save()."""
        with np.load(path, allow_pickle=False) as z:
            get = {k: z[k] for k in z.files}
        scalar = lambda k, f: f(get[k][()])  # noqa: E731
        return cls(t=get["t"], q=get["q"], qd=get["qd"], qdd=get["qdd"], tau=get["tau"],
                   joint_names=tuple(str(s) for s in get["joint_names"]),
                   control_points=get["control_points"], degree=scalar("degree", int),
                   duration=scalar("duration", float), payload=scalar("payload", float),
                   cost=scalar("cost", float), initial_cost=scalar("initial_cost", float),
                   effort=scalar("effort", float), initial_effort=scalar("initial_effort", float),
                   status=scalar("status", str), status_code=scalar("status_code", int),
                   iterations=scalar("iterations", int), solve_time=scalar("solve_time", float),
                   violation=scalar("violation", float), history=get["history"],
                   problem=scalar("problem", str),
                   hessian=scalar("hessian", str) if "hessian" in get else "",
                   loop_wrench=get.get("loop_wrench", np.zeros((0, 0, 6))),
                   loop_gap=scalar("loop_gap", float) if "loop_gap" in get else 0.0)
