"""Running a sweep: the cases not done yet, scheduled so that each starts
from the solution of its nearest solved neighbour, solved in parallel and
written into the data set one by one (an interrupted sweep resumes)."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._backends import Dask, Pool, WorkerLost, ship_files, single_threaded
from ._dotted import get_key, set_key
from ._errors import SweepError
from ._schema import FILE_KEYS
from ._store import Store, collect
from ._sweep_case import complete_row, solve_case
from ._sweep_file import Sweep

__all__ = ["SweepSummary", "run_sweep"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]


class _Scheduler:
    """Which case next. With warm starts: the pending case nearest to a
    solved one of its group (its warm start); when none is near a solved
    case (the start, or a region of failures), a seed: the pending case
    farthest from every case started so far (the first: the one nearest the
    centre). Without: the cases in order."""

    def __init__(self, X: Array, groups: NDArray[np.int64], todo: Sequence[int],
                 warm: bool) -> None:
        n = X.shape[0]
        self.X, self.groups, self.warm = X, groups, warm
        self.pending = np.zeros(n, dtype=bool)
        self.pending[list(todo)] = True
        self.order = list(todo)
        self.best_d = np.full(n, np.inf)      # distance to the nearest solved case
        self.best = np.full(n, -1, dtype=np.int64)
        self.started_d = np.full(n, np.inf)   # distance to the nearest started case
        self.P: Dict[int, Any] = {}

    def __bool__(self) -> bool:
        return bool(self.pending.any())

    def _dist(self, i: int) -> Array:
        return np.sqrt(((self.X - self.X[i]) ** 2).sum(axis=1))

    def solved(self, i: int, control_points: Any) -> None:
        self.P[i] = control_points
        d = np.where(self.groups == self.groups[i], self._dist(i), np.inf)
        closer = d < self.best_d
        self.best_d[closer], self.best[closer] = d[closer], i

    def has_warm(self) -> bool:
        """Whether a pending case has a converged neighbour."""
        return self.warm and bool(np.isfinite(self.best_d[self.pending]).any())

    def started(self, i: int) -> None:
        self.started_d = np.minimum(self.started_d, self._dist(i))

    def next(self) -> int:
        if not self.warm:
            while not self.pending[self.order[0]]:
                self.order.pop(0)
            i = self.order.pop(0)
        else:
            idx = np.flatnonzero(self.pending)
            near = idx[np.isfinite(self.best_d[idx])]
            if near.size:
                i = int(near[np.argmin(self.best_d[near])])
            elif np.isfinite(self.started_d[idx]).any():
                i = int(idx[np.argmax(self.started_d[idx])])
            else:
                centre = self.X[idx].mean(axis=0) if idx.size else 0
                i = int(idx[np.argmin(((self.X[idx] - centre) ** 2).sum(axis=1))])
        self.pending[i] = False
        self.started(i)
        return i

    def warm_start(self, i: int) -> Optional[Dict[str, Any]]:
        j = int(self.best[i])
        if not self.warm or j < 0:
            return None
        return {"case": j, "distance": float(self.best_d[i]), "control_points": self.P[j]}


@dataclass
class SweepSummary:
    """What one run of a sweep did: cases in the sweep, skipped (done
    before), solved now, of which converged; wall time [s] of the solving
    and cases per second; whether it was interrupted."""
    cases: int
    skipped: int
    solved: int
    converged: int
    failed: int
    wall_time: float
    interrupted: bool = False
    iterations: List[int] = field(default_factory=list)
    table: Optional[Path] = None

    @property
    def rate(self) -> float:
        """Cases solved per second of wall time."""
        return self.solved / self.wall_time if self.wall_time > 0 else 0.0

    @property
    def complete(self) -> bool:
        return not self.interrupted and self.skipped + self.solved == self.cases


Progress = Callable[[Dict[str, Any], int, int], None]


def run_sweep(sweep: Union[Sweep, PathLike], out: PathLike, *, workers: Optional[int] = None,
              scheduler: Optional[str] = None, client: Any = None,
              warm_start: Optional[bool] = None, retry_failed: bool = False,
              progress: Optional[Progress] = None) -> SweepSummary:
    """Solves every case of `sweep` (a Sweep or a sweep file) not already in
    the data set directory `out`, and rebuilds out/dataset.parquet.

    Local process pool of `workers` processes (default: the CPU count), or
    the Dask cluster of `scheduler` (an address, e.g. tcp://host:8786) or of
    a distributed.Client `client`. `warm_start` overrides the file's;
    `retry_failed` solves failed and non-converged cases again.
    `progress(row, done, total)` is called after each case. Ctrl-C (or
    SIGTERM in `poe sweep`) stops it: the cases written so far stay, and
    running it again goes on from there (summary.interrupted)."""
    try:  # collect() needs pyarrow (optional: pip install 'poe[sweep]'): fail before solving
        import pyarrow  # noqa: F401
    except ImportError:
        raise SweepError("poe sweep needs pyarrow for the data set: pip install pyarrow") \
            from None
    sweep = sweep if isinstance(sweep, Sweep) else Sweep.from_toml(sweep)
    out = Path(out)
    store = Store(out, sweep)
    warm = sweep.warm_start if warm_start is None else warm_start
    done = store.rows()
    redo = {i for i, r in done.items() if retry_failed and not r.get("success")}
    todo = [i for i in range(len(sweep.cases)) if i not in done or i in redo]
    sched = _Scheduler(sweep.features(), sweep.groups(), todo, warm)
    for i, r in done.items():
        if i not in redo and r.get("success") and r.get("control_points") is not None:
            sched.solved(i, r["control_points"])
            sched.started(i)
    summary = SweepSummary(cases=len(sweep.cases), skipped=len(sweep.cases) - len(todo),
                           solved=0, converged=0, failed=0, wall_time=0.0)
    if not todo:
        summary.table = collect(out)
        return summary
    files, spec_files = _shipped_files(sweep)
    problem_file = str((out / "problem.toml").resolve())
    single_threaded()
    if scheduler is not None or client is not None:
        backend: Any = Dask(scheduler, client)
    else:
        backend = Pool(workers or os.cpu_count() or 1)

    def task(i: int) -> Dict[str, Any]:
        spec = sweep.case(i)
        for key, token in spec_files.items():
            if isinstance(get_key(spec, key), str):
                set_key(spec, key, token[get_key(spec, key)])
        given = "initial" in spec
        kind = ("primitives" if "primitives" in spec["initial"] else "given") if given else "none"
        return {"case": i, "key": f"case-{i}", "params": sweep.cases[i], "spec": spec, "files": files,
                "warm": None if given else sched.warm_start(i), "warm_kind": kind,
                "rate": sweep.rate, "source": f"{sweep.source} case {i}",
                "problem_file": problem_file}

    t0 = time.perf_counter()
    inflight: Dict[Any, Tuple[int, bool]] = {}
    suspects: List[int] = []
    broken = False

    def record(i: int, row: Dict[str, Any], result: Any) -> None:
        store.write(i, row, result)
        summary.solved += 1
        if row["success"]:
            summary.converged += 1
            summary.iterations.append(int(row["iterations"]))
            sched.solved(i, row["control_points"])
        else:
            summary.failed += 1
        if progress is not None:
            progress(row, summary.skipped + summary.solved, summary.cases)

    try:
        while sched or inflight or suspects:
            if broken and not inflight:
                backend.restart()
                broken = False
            cap = 1 if suspects else backend.capacity
            while not broken and (suspects or sched) and (
                    len(inflight) < cap or (not suspects and sched.has_warm() and
                                            len(inflight) < cap + backend.queued)):
                isolated = bool(suspects)
                i = suspects.pop(0) if isolated else sched.next()
                inflight[backend.submit(solve_case, task(i))] = (i, isolated)
            for fut in backend.wait(list(inflight)):
                i, isolated = inflight.pop(fut)
                try:
                    outcome = backend.result(fut)
                except WorkerLost as e:
                    broken = not backend.retries  # a local pool is unusable now
                    if backend.retries or isolated:
                        record(i, complete_row({"case": i, "params": sweep.cases[i],
                                             "status": "worker_lost", "warm_start": "none",
                                             "warm_case": -1, "warm_distance": None,
                                             "worker": "", "error": f"the worker died: {e}"}),
                               None)
                    else:  # which of the cases in flight killed it? one at a time
                        suspects.append(i)
                    continue
                except Exception as e:  # noqa: BLE001 - e.g. a task that failed to pickle
                    outcome = {"result": None, "row": complete_row({
                        "case": i, "params": sweep.cases[i], "warm_start": "none",
                        "warm_case": -1, "warm_distance": None, "worker": "",
                        "error": f"{type(e).__name__}: {e}"})}
                record(i, outcome["row"], outcome["result"])
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        summary.wall_time = time.perf_counter() - t0
        backend.close(abandon=summary.interrupted or bool(inflight))
        summary.table = collect(out)
    return summary


def _shipped_files(sweep: Sweep) -> Tuple[Dict[str, Tuple[str, bytes]], Dict[str, Dict[str, str]]]:
    """The files the cases name (URDF, primitives), read once (ship_files)."""
    return ship_files({k: {get_key(sweep.base, k)} | {c.get(k) for c in sweep.cases}
                       for k in FILE_KEYS}, sweep.source)
