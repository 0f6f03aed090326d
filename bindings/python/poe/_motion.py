"""Sampled motions to draw or plot: a result file of `poe solve` (.npz), or
a problem's initial guess, with what the problem file tells about them."""
from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._problem import Problem
from ._schema import read_toml

__all__ = ["Motion", "load_motion", "initial_motion", "problem_spec"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]


@dataclass
class Motion:
    """A sampled motion to draw: times t (N,) [s], joint positions q (N, n),
    joint torques tau (N, n) (None: no effort text), the joint names, the
    payload mass [kg], the problem file it solves ("" if unknown), a label
    for its panel, the file it came from and the passive joints (left out
    of the effort, as in the problem's J)."""

    t: Array
    q: Array
    tau: Optional[Array]
    joint_names: Tuple[str, ...]
    payload: float = 0.0
    problem: str = ""
    label: str = ""
    source: str = ""
    passive: Tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def effort_so_far(self) -> Array:
        """The cumulative effort E(t_i) = integral over [0, t_i] of
        1/2 |tau|^2 dt, the passive joints left out (trapezoid rule), shape
        (N,); zeros without tau."""
        if self.tau is None:
            return np.zeros(self.t.size)
        actuated = [j for j, name in enumerate(self.joint_names) if name not in self.passive]
        p = 0.5 * np.sum(self.tau[:, actuated] ** 2, axis=1)
        E = np.zeros(self.t.size)
        E[1:] = np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(self.t))
        return E

    def problem_file(self) -> Optional[Path]:
        """The problem file, if found: as recorded (relative to the working
        directory), else relative to the result file's folder."""
        if not self.problem:
            return None
        p = Path(self.problem)
        folder = Path(self.source).parent
        for candidate in [p] if p.is_absolute() else [p, folder / p, folder / p.name]:
            if candidate.is_file():
                return candidate
        return None

    def at(self, times: Array) -> Tuple[Array, Array]:
        """q (F, n) interpolated linearly at `times` (clamped to [0, T]) and
        the effort so far there (F,)."""
        ts = np.clip(times, self.t[0], self.t[-1])
        q = np.stack([np.interp(ts, self.t, self.q[:, j]) for j in range(self.q.shape[1])],
                     axis=1)
        return np.ascontiguousarray(q), np.interp(ts, self.t, self.effort_so_far())


_NEEDED = ("t", "q", "joint_names")


def load_motion(path: PathLike) -> Motion:
    """The motion of a result file of `poe solve` (docs/problems.md). Needs
    the keys t, q and joint_names; tau, payload, problem and status are
    used when present. Raises ValueError naming the file and what is wrong."""
    src = os.fspath(path)
    if not os.path.isfile(src):
        raise ValueError(f"{src}: no such result file")
    if not zipfile.is_zipfile(src):
        raise ValueError(f"{src}: not a result file of poe solve (an .npz archive)")
    try:
        with np.load(src, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception as e:  # not an .npz: zipfile, pickle and format errors
        raise ValueError(f"{src}: not a result file of poe solve (.npz): {e}") from None
    missing = [k for k in _NEEDED if k not in data]
    if missing:
        raise ValueError(f"{src}: not a poe result: missing {', '.join(missing)} (it has: "
                         f"{', '.join(sorted(data)) or 'nothing'})")
    t = np.asarray(data["t"], dtype=np.float64)
    q = np.asarray(data["q"], dtype=np.float64)
    names = tuple(str(s) for s in np.atleast_1d(data["joint_names"]))
    if t.ndim != 1 or t.size < 2 or q.shape != (t.size, len(names)):
        raise ValueError(f"{src}: t {t.shape}, q {q.shape} and {len(names)} joint names do not "
                         "fit together (expected t (N,), N >= 2, q (N, n))")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q)) and np.all(np.diff(t) > 0)):
        raise ValueError(f"{src}: t must increase and t, q be finite")
    tau = None
    if "tau" in data:
        tau = np.asarray(data["tau"], dtype=np.float64)
        if tau.shape != q.shape or not np.all(np.isfinite(tau)):
            raise ValueError(f"{src}: tau {tau.shape} is not finite or not shaped as q {q.shape}")
    scalar = lambda k, default: data[k][()] if k in data else default  # noqa: E731
    status = str(scalar("status", ""))
    label = Path(src).name + (f": {status}" if status else "")
    motion = Motion(t=t, q=q, tau=tau, joint_names=names, payload=float(scalar("payload", 0.0)),
                    problem=str(scalar("problem", "")), label=label, source=src)
    problem = motion.problem_file()
    if problem is not None:
        motion.passive = passive_joints(problem_spec(problem))
    return motion


def passive_joints(spec: Dict[str, Any]) -> Tuple[str, ...]:
    """The passive joints a problem dict names ([model] passive)."""
    names = spec.get("model", {}).get("passive", [])
    return tuple(str(n) for n in names) if isinstance(names, list) else ()


def initial_motion(problem_path: PathLike, rate: float = 200.0) -> Motion:
    """The initial guess of a problem file, sampled like a result
    (Playback.initial: the optimizer's own starting point, its
    [initial] control points or else the straight line from start to goal),
    so its effort is the result's initial_effort."""
    problem = Problem.from_toml(problem_path)
    s = problem.playback.initial(rate)
    return Motion(t=s["t"], q=s["q"], tau=s["tau"], joint_names=problem.model.joint_names,
                  payload=s["payload"], problem=os.fspath(problem_path), label="initial guess",
                  source=os.fspath(problem_path), passive=passive_joints(problem.spec))


def problem_spec(path: Path) -> Dict[str, Any]:
    """The problem dict of a problem file (ProblemError if unreadable)."""
    return read_toml(path)[0]
