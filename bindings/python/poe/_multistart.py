"""A multi-start solve ([solver] starts > 1): the starts of _starts solved
at the problem's control points (the coarsest level of a refinement) in
parallel, on a local process pool or a Dask cluster (_backends, as sweeps
run), then, with [trajectory] refine, the best few feasible ones refined
(poe_opt_solve_refined from their solutions); the best feasible kept.
Every start's outcome is recorded. Each task's result depends on its
inputs only, and the choice on the results in start order, so a seed
gives the same motion whatever the number of workers."""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from . import _starts
from ._backends import Dask, Pool, WorkerLost, local_spec, ship_files, single_threaded
from ._cproblem import CProblem, succeeded
from ._outcome import Outcome
from ._schema import FILE_KEYS, get_key, set_key
from ._settings import model_of, read

__all__ = ["StartRecord", "feasible", "refined_count", "solve", "solve_start"]

Array = NDArray[np.float64]


def refined_count(starts: int) -> int:
    """How many of the best screened starts (distinct optima) are refined:
    an eighth of the starts, at least two."""
    return max(2, starts // 8)


#: Costs closer than this (relative) are one optimum.
SAME = 1e-6


@dataclass
class StartRecord:
    """What became of one start: its screening solve's outcome, and the
    refined one's if it was refined (else None). Its final outcome is the
    refined one where that succeeded: a refinement that fails at a finer
    level leaves the start its screened optimum."""
    index: int
    kind: str
    screened: Optional[Outcome]
    refined: Optional[Outcome] = None
    error: str = ""

    @property
    def kept_refined(self) -> bool:
        return feasible(self.refined) or (self.refined is not None and
                                          not feasible(self.screened))

    @property
    def final(self) -> Optional[Outcome]:
        return self.refined if self.kept_refined else self.screened


def feasible(out: Optional[Outcome]) -> bool:
    """A solve that counts: Ipopt succeeded (or solved to its acceptable
    level), so the limits hold at its rows."""
    return out is not None and succeeded(out.status_code)


# ---------------------------------------------------------------- the worker

_PROBLEMS: Dict[str, CProblem] = {}


def _problem(task: Mapping[str, Any]) -> CProblem:
    """The task's problem, built once per process."""
    c = _PROBLEMS.get(task["problem"])
    if c is None:
        model, spec = model_of(local_spec(task["spec"], task["files"]), ".", task["source"])
        c = _PROBLEMS[task["problem"]] = CProblem(model, read(model, spec, task["source"]),
                                                  task["source"])
    return c


def solve_start(task: Dict[str, Any]) -> Dict[str, Any]:
    """Solves one start (task "start": its trajectory variables and
    duration, None for the problem's own guess) or refines one solved start
    (task "solved": its x and Outcome); never raises: a failure is the
    message. Returns {"x", "outcome", "error"}."""
    try:
        c = _problem(task)
        never_stop = lambda it, cost, violation: True  # noqa: E731
        if task["solved"] is None:
            x, out = c.solve(never_stop, task["start"], max_iter=task["max_iter"])
        else:
            r = c.settings.refinement
            x, out = c.solve_refined(never_stop, r.tol, r.max_points, solved=task["solved"],
                                     max_iter=task["max_iter"])
        return {"x": x, "outcome": out, "error": ""}
    except Exception as e:  # noqa: BLE001 - one start's failure is its record
        return {"x": None, "outcome": None, "error": f"{type(e).__name__}: {e}"}


# ---------------------------------------------------------------- the client

def _shipped(spec: Mapping[str, Any], base: Path, source: str) -> Dict[str, Any]:
    """The problem dict with its files as tokens, the files, and a key of
    the problem for the workers' cache."""
    spec = json.loads(json.dumps(spec))
    paths = {}
    for k in FILE_KEYS:
        p = get_key(spec, k)
        if isinstance(p, str):
            paths[k] = {str(base / p)}
            set_key(spec, k, str(base / p))
    files, tokens = ship_files(paths, source)
    for k, found in tokens.items():
        for path, token in found.items():
            set_key(spec, k, token)
    key = hashlib.sha256((source + json.dumps(spec, sort_keys=True)).encode()).hexdigest()[:16]
    return {"spec": spec, "files": files, "source": source, "problem": key}


class _Runner:
    """Tasks run in order of submission on a backend, or here when there is
    one worker; results in the tasks' order."""

    def __init__(self, workers: int, scheduler: Optional[str], client: Any) -> None:
        self.backend: Any = None
        if scheduler is not None or client is not None:
            self.backend = Dask(scheduler, client)
        elif workers > 1:
            single_threaded()
            self.backend = Pool(workers)

    def run(self, tasks: Sequence[Dict[str, Any]],
            done: Callable[[int, Dict[str, Any]], None]) -> List[Dict[str, Any]]:
        out: List[Optional[Dict[str, Any]]] = [None] * len(tasks)
        if self.backend is None:
            for i, task in enumerate(tasks):
                out[i] = solve_start(task)
                done(i, out[i])
            return [o for o in out if o is not None]
        pending, tries = list(range(len(tasks))), [0] * len(tasks)
        inflight: Dict[Any, int] = {}
        while pending or inflight:
            while pending and len(inflight) < self.backend.capacity + self.backend.queued:
                i = pending.pop(0)
                inflight[self.backend.submit(solve_start, tasks[i])] = i
            for fut in self.backend.wait(list(inflight)):
                i = inflight.pop(fut)
                try:
                    out[i] = self.backend.result(fut)
                except WorkerLost as e:
                    lost = [i] if self.backend.retries else [i] + list(inflight.values())
                    for k in lost:  # a second loss is the task's own fault
                        tries[k] += 1
                        if tries[k] < 2:
                            pending.append(k)
                        else:
                            out[k] = {"x": None, "outcome": None, "error": (
                                f"the worker died: {e} (a script that starts workers needs "
                                "the `if __name__ == '__main__':` guard)")}
                            done(k, out[k])
                    pending.sort()
                    if not self.backend.retries:  # every task in flight is lost with it
                        self.backend.restart()
                        inflight = {}
                        break
                    continue
                done(i, out[i])
        return [o for o in out if o is not None]

    def close(self) -> None:
        if self.backend is not None:
            self.backend.close()


def _best(records: Sequence[StartRecord], count: int) -> List[StartRecord]:
    """The `count` feasible records of least final cost, one per optimum
    (costs within SAME), in order of cost then start."""
    ranked = sorted((r for r in records if feasible(r.final)),
                    key=lambda r: (r.final.cost, r.index))  # type: ignore[union-attr]
    chosen: List[StartRecord] = []
    for r in ranked:
        cost = r.final.cost  # type: ignore[union-attr]
        if all(abs(cost - c.final.cost) > SAME * max(1.0, abs(cost))  # type: ignore[union-attr]
               for c in chosen):
            chosen.append(r)
        if len(chosen) == count:
            break
    return chosen


Done = Callable[[StartRecord, int, int], None]


def solve(c: CProblem, spec: Mapping[str, Any], base: Path, *, workers: Optional[int] = None,
          scheduler: Optional[str] = None, client: Any = None, on_start: Optional[Done] = None,
          max_iter: Optional[int] = None) -> Tuple[Array, Outcome, List[StartRecord]]:
    """The best feasible solution of [solver] starts starts of the problem
    `c` (its dict `spec`, files relative to `base`): its variables (at
    Outcome.control_points), its Outcome (its levels when refined) and the
    record of every start. `workers` overrides [solver] workers;
    `scheduler` (an address) or `client` run the starts on Dask.
    on_start(record, done, total) is called as each finishes; `max_iter`
    overrides [solver] max_iter."""
    s = c.settings
    starts = _starts.draw(s, c.model, spec, s.search.starts, s.search.seed)
    common = {**_shipped(spec, base, c.source), "max_iter": max_iter}
    records = [StartRecord(st.index, st.kind, None) for st in starts]
    n = workers if workers is not None else (s.search.workers or os.cpu_count() or 1)
    runner = _Runner(min(n, len(starts)), scheduler, client)
    xs: Dict[Tuple[int, bool], Array] = {}
    total = len(starts)

    def screened(i: int, res: Dict[str, Any]) -> None:
        records[i].screened, records[i].error = res["outcome"], res["error"]
        if res["x"] is not None:
            xs[(i, False)] = res["x"]
        if on_start is not None:
            on_start(records[i], i + 1, total)

    try:
        tasks = [{**common, "key": f"start-{st.index}", "solved": None,
                  "start": None if st.control_points is None else
                  (c.variables(st.control_points), st.duration)} for st in starts]
        runner.run(tasks, screened)
        best = _best(records, refined_count(len(starts))) if s.refinement is not None else []
        total += len(best)

        def refined(i: int, res: Dict[str, Any]) -> None:
            r = best[i]
            r.refined = res["outcome"]
            if res["error"]:
                r.error = res["error"]
            if res["x"] is not None:
                xs[(r.index, True)] = res["x"]
            if on_start is not None:
                on_start(r, len(starts) + i + 1, total)

        runner.run([{**common, "key": f"refine-{r.index}", "start": None,
                     "solved": (xs[(r.index, False)], r.screened)} for r in best], refined)
    finally:
        runner.close()
    chosen = _best(records, 1)
    pick = chosen[0] if chosen else next((r for r in records if r.final is not None), None)
    if pick is None:
        raise RuntimeError(f"{c.source}: every start failed; the first: {records[0].error}")
    out = pick.final
    assert out is not None and pick.screened is not None
    x = xs[(pick.index, pick.kept_refined)]
    if not out.levels:
        out.levels = [out.level()]
    # the cost of the start's own guess, before its screening solve
    out.initial_cost = pick.screened.initial_cost
    out.initial_effort = pick.screened.initial_effort
    return x, out, records
