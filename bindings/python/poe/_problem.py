"""poe.Problem: optimal motions from TOML problem files (docs/problems.md),
built (_schema, _settings, _cproblem) and solved by the C optimizer
(libpoe/opt, Ipopt); Problem.playback samples and replays their motions."""
from __future__ import annotations

import dataclasses
import os
import warnings
from pathlib import Path
from typing import Any, Callable, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _cproblem, _diagnose, _layout, _multistart, _schema, _settings
from ._cproblem import CProblem
from ._errors import ProblemError, ProblemWarning
from ._model import Model
from ._playback import Playback
from ._result import LEVELS, STARTS, SUCCESS, Result
from ._starts import own_kind

__all__ = ["Problem", "ProblemError"]

PathLike = Union[str, "os.PathLike[str]"]
Progress = Callable[[int, float, float], Optional[bool]]
#: Solves of a problem with loops at most: the first, then one after each
#: dense check that found the loops open (Problem.solve).
LOOP_ROUNDS = 6
#: The grid of Result.dense_violation [Hz].
DENSE_RATE = 2000.0


class Problem:
    """An optimal-motion problem: minimize effort_weight * J + Phi(q(T)) -
    payload_weight * m_payload over B-spline joint paths (and the duration
    and payload mass when free), subject to joint, velocity, torque,
    passive-joint and Cartesian constraints (poe/opt.h; docs/problems.md):
    `cartesian` lists the waypoints and path constraints (poe.Cartesian).

    Build it with Problem.from_toml(path) (or from_dict); solve() runs
    Ipopt with exact gradients and returns a Result; `playback` samples
    and replays motions of the problem (Playback).
    """

    def __init__(self, model: Model, spec: Mapping[str, Any], source: str = "<dict>") -> None:
        _cproblem.require()
        self.model = model
        self.source = source
        # what a result records: the file, absolute, so that it is found
        # from any working directory
        self.file = os.path.abspath(source) if os.path.isfile(source) else source
        self.spec = spec
        self.base = Path(".")  # where the files of `spec` are (from_dict's base)
        self.settings = _settings.read(model, spec, source)
        self.c = CProblem(model, self.settings, source)
        self.playback = Playback(self.c)
        s = self.settings
        self.degree, self.control_points = s.degree, s.control_points
        self.q_start, self.q_end = s.q_start, s.q_end
        self.integrated = s.integrated    # passive joints integrated
        # the control points of [initial], if any
        self.initial_control_points = s.initial.control_points if s.initial else None
        # the [[cartesian]] entries: waypoints and path constraints (poe.Cartesian)
        self.cartesian = list(s.cartesian)

    @classmethod
    def from_toml(cls, path: PathLike) -> "Problem":
        """The problem of a TOML file (docs/problems.md); paths in it are
        relative to the file."""
        path = Path(path)
        spec, _ = _schema.read_toml(path)
        return cls.from_dict(spec, path.parent, str(path))

    @classmethod
    def from_dict(cls, spec: Mapping[str, Any], base: PathLike = ".",
                  source: str = "<dict>") -> "Problem":
        """The problem of a dict shaped like the TOML file; [model] urdf is
        relative to `base`."""
        model, spec = _settings.model_of(spec, base, source)
        problem = cls(model, spec, source)
        problem.base = Path(base)
        return problem

    @property
    def passive(self) -> Tuple[bool, ...]:
        """Which joints are passive (unactuated)."""
        return _layout.passive(self.model)

    def check(self) -> List[str]:
        """What rules the problem out before a solve (docs/problems.md,
        Infeasible problems): a joint's travel against its velocity limit
        and the duration, the torque that holds an end at rest against the
        effort limits, a Cartesian target beyond the arm's reach. Raises
        ProblemError naming them; returns the warnings (a target that may be
        out of reach)."""
        errors, warnings = _diagnose.infeasible(self.c)
        if errors:
            raise ProblemError(f"{self.source}: {'; '.join(errors)}")
        return [f"{self.source}: {w}" for w in warnings]

    def solve(self, progress: Optional[Progress] = None, rate: float = 200.0,
              max_iter: Optional[int] = None, *, workers: Optional[int] = None,
              scheduler: Optional[str] = None, client: Any = None,
              on_start: Optional[_multistart.Done] = None) -> Result:
        """Solves the problem with Ipopt, after check() (its warnings as
        ProblemWarning); `progress(iteration, cost, violation)` is called at
        every iteration (return False to stop). The motion is sampled at
        `rate` Hz (at least 200 samples). `max_iter` overrides [solver]
        max_iter. A result that did not converge names the constraint rows
        left violated most (Result.violations).

        With [trajectory] control_points = "auto" (or refine) the solve is
        refined level by level (Result.levels); with [solver] starts > 1,
        several initial guesses are solved on `workers` processes
        (overriding [solver] workers; a script that starts them needs the
        `if __name__ == "__main__":` guard) or on the Dask cluster of
        `scheduler` (an address) or `client`, the best feasible kept
        (Result.starts); on_start(record, done, total) is called as each
        start finishes, and `progress` is not."""
        for w in self.check():
            warnings.warn(w, ProblemWarning, stacklevel=2)
        history: List[Tuple[int, float, float]] = []

        def on_iteration(it: int, cost: float, violation: float) -> bool:
            history.append((it, cost, violation))
            return progress is None or progress(it, cost, violation) is not False

        refine, search = self.settings.refinement, self.settings.search
        records: List[_multistart.StartRecord] = []
        if search.starts > 1:
            x, out, records = _multistart.solve(self.c, self.spec, self.base, workers=workers,
                                                scheduler=scheduler, client=client,
                                                on_start=on_start, max_iter=max_iter)
        elif refine is not None:
            x, out = self.c.solve_refined(on_iteration, refine.tol, refine.max_points,
                                          max_iter=max_iter)
        else:
            x, out = self.c.solve(on_iteration, max_iter=max_iter)
            if self.settings.loops:
                x, out = self._close_loops(x, out, on_iteration, max_iter)
            out.levels = [out.level()]
        if not records:
            records = [_multistart.StartRecord(0, own_kind(self.settings, self.spec), out)]
        with self.c.at(out.control_points):
            s = self.playback.samples(x, rate)
            violated = () if out.status_code in SUCCESS else \
                tuple(_diagnose.violated(self.c, x, s["duration"]))
            dense = self.c.dense_violation(x, DENSE_RATE)
        return Result(t=s["t"], q=s["q"], qd=s["qd"], qdd=s["qdd"], tau=s["tau"],
                      joint_names=self.model.joint_names, control_points=s["control_points"],
                      degree=self.degree, duration=s["duration"], payload=s["payload"],
                      cost=out.cost, initial_cost=out.initial_cost, effort=out.effort,
                      initial_effort=out.initial_effort, status=out.status,
                      status_code=out.status_code, iterations=out.iterations,
                      solve_time=out.solve_time, violation=out.violation,
                      history=np.array(history).reshape(-1, 3), problem=self.file,
                      hessian=out.hessian, violations=violated,
                      joint_types=self.model.joint_types,
                      dense_violation=dense, rows=out.rows,
                      refine_passes=out.refine_passes, refined=out.refined,
                      added_rows=tuple(out.added),
                      levels=np.array([tuple(vars(level).values()) for level in out.levels],
                                      dtype=LEVELS),
                      converged=out.converged, starts=_start_rows(records),
                      loop_wrench=s["loop_wrench"],
                      loop_gap=self.playback.loop_gap_of(s["control_points"], s["duration"]))

    def _close_loops(self, x: np.ndarray, out: Any,
                     on_iteration: Callable[[int, float, float], bool],
                     max_iter: Optional[int]) -> Tuple[np.ndarray, Any]:
        """The refinement of the loop rows: where the closure error on the
        2 kHz grid (Playback.loop_gaps) exceeds a loop's tolerance, a row at
        each local maximum joins the loop rows (poe_opt_loops.extra), and the
        problem is solved again from x; up to LOOP_ROUNDS solves. The
        outcome sums their iterations and times."""
        s = self.settings
        first, iterations, seconds = out, out.iterations, out.solve_time
        for _ in range(LOOP_ROUNDS - 1):
            P, T, _ = self.c.decode(x)
            t, gap = self.playback.loop_gaps(P, T)
            inner = gap[1:-1]
            peaks = np.flatnonzero((inner > 1) & (inner >= gap[:-2]) & (inner > gap[2:])) + 1
            if peaks.size == 0:
                break
            s.loop_times = sorted(set(s.loop_times) | {float(v) for v in t[peaks] / T})
            self.c = CProblem(self.model, s, self.source)
            self.c.warm_start(x)
            self.playback = Playback(self.c)
            x, out = self.c.solve(on_iteration, max_iter=max_iter)
            iterations, seconds = iterations + out.iterations, seconds + out.solve_time
        return x, dataclasses.replace(out, iterations=iterations, solve_time=seconds,
                                      initial_cost=first.initial_cost,
                                      initial_effort=first.initial_effort)

    def initial_effort(self) -> float:
        """The effort J of the initial guess (without solving)."""
        return self.c.initial_effort()


def _start_rows(records: List[_multistart.StartRecord]) -> np.ndarray:
    """Result.starts (STARTS) of the records of a solve's starts."""
    rows = []
    for r in records:
        s, f = r.screened, r.refined
        rows.append((r.index, r.kind, s.status if s else "error", s.status_code if s else -1000,
                     _multistart.feasible(r.final), s.cost if s else np.nan,
                     s.effort if s else np.nan, s.violation if s else np.nan,
                     s.iterations if s else 0, s.solve_time if s else 0.0,
                     f.cost if f else np.nan, (f or s).control_points if s else 0))
    return np.array(rows, dtype=STARTS)

