"""A multi-start solve ([solver] starts > 1): the starts of _starts screened
at the problem's control points (the coarsest level of a refinement) in
parallel, on a local process pool or a Dask cluster (_backends, as sweeps
run); with [trajectory] refine, the best few distinct feasible optima are
refined level by level by knot insertion (poe_opt_refine_problem, one
level a task), joined at the first refined level by hops around its best
optimum (_starts.hops, solved there), the better half of the distinct
optima going on to each next level, until
each converged to tol or the next level would exceed max_points; the best
feasible kept. While a refinement follows, the screening solves hold the
torque limits at the check times only (their dense-grid refinement is
left to the refined levels, whose solve it is), and a start whose cost,
feasible, is far above the best of the starts LAG before it is stopped.
Every start's outcome is recorded. Each task's result depends on its
inputs only (a start's incumbent on the starts LAG before it, which are
waited for), and every choice on the results in start order, so a seed
gives the same motion whatever the number of workers."""
from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from . import _cproblem, _starts
from ._backends import Dask, Pool, WorkerLost, local_spec, ship_files, single_threaded
from ._cproblem import CProblem, refine_next, succeeded
from ._dotted import get_key, set_key
from ._outcome import Outcome
from ._schema import FILE_KEYS
from ._settings import model_of, read

__all__ = ["StartRecord", "feasible", "refinable", "refined_count", "solve", "solve_start",
           "stopped_early"]

Array = NDArray[np.float64]


#: With HOPS_FROM starts or more, hop_count(starts) hops (_starts.hops)
#: around the best optimum of the first refined level join it.
HOPS_FROM = 16


def hop_count(starts: int) -> int:
    """How many hops around the first refined level's best optimum."""
    return starts // 2


def refined_count(starts: int) -> int:
    """How many of the best screened starts (distinct optima) are refined:
    an eighth of the starts, at least two."""
    return max(2, starts // 8)


#: Costs closer than this (relative) are one optimum.
SAME = 1e-6

#: A screened start is stopped once, after EARLY iterations at a primal
#: infeasibility of at most FEASIBLE, its cost exceeds (1 + MARGIN) times
#: the best feasible cost of the starts at least LAG before it. On the
#: planar 5R swing (32 starts at 17 control points) that saves 9 % of the
#: screening's iterations and never stops one of the best four.
EARLY, FEASIBLE, MARGIN, LAG = 10, 1e-6, 0.25, 8


def stopped_early(it: int, cost: float, violation: float, incumbent: float) -> bool:
    """Whether a screening solve at iteration `it` (its cost and primal
    infeasibility) cannot be expected to beat `incumbent`."""
    return it >= EARLY and violation <= FEASIBLE and cost > (1 + MARGIN) * incumbent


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


def refinable(out: Optional[Outcome]) -> bool:
    """A level the next one may start from, as poe_opt_solve_refined has
    it (poe_opt_refinable): feasible, or out of iterations at a point within
    the rows: the finer level starts from that motion and solves on."""
    return out is not None and _cproblem.refinable(out.status_code, out.violation)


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


@contextlib.contextmanager
def _check_times_only(c: CProblem, yes: bool) -> Iterator[None]:
    """The problem's torque limits at the check times only (no dense-grid
    refinement passes) while the block runs, if `yes`."""
    lim = c.pb.limits
    kept = lim.refine
    if yes:
        lim.refine = 0
    try:
        yield
    finally:
        lim.refine = kept


def solve_start(task: Dict[str, Any]) -> Dict[str, Any]:
    """Solves one start (task "start": its trajectory variables and
    duration, None for the problem's own guess; "screen": torque limits at
    the check times only; stopped early against "incumbent") or refines
    one solved start by one level (task "solved": its x and Outcome); never
    raises: a failure is the message. Returns {"x", "outcome", "error"}."""
    try:
        c = _problem(task)
        if task["solved"] is None:
            incumbent = task["incumbent"]
            go_on = lambda it, cost, v: not stopped_early(it, cost, v, incumbent)  # noqa: E731
            with _check_times_only(c, task["screen"]), c.at(task.get("points", c.control_points)):
                x, out = c.solve(go_on, task["start"], max_iter=task["max_iter"])
        else:
            r = c.settings.refinement
            m = task["solved"][1].control_points
            with c.at(m):  # the problem at the solved level's control points
                x, out = c.solve_refined(lambda it, cost, v: True, r.tol,
                                         refine_next(c.settings.degree, m), solved=task["solved"],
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

    def run(self, count: int, make: Callable[[int], Dict[str, Any]],
            done: Callable[[int, Dict[str, Any]], None],
            lag: Optional[int] = None) -> List[Dict[str, Any]]:
        """Tasks 0..count-1, task i made by make(i) when it is submitted:
        with `lag`, once every task before i - lag has finished (and
        done(j, result) been called for it)."""
        out: List[Optional[Dict[str, Any]]] = [None] * count
        if self.backend is None:
            for i in range(count):
                out[i] = solve_start(make(i))
                done(i, out[i])
            return [o for o in out if o is not None]

        def ready(i: int) -> bool:
            return lag is None or all(o is not None for o in out[:max(0, i - lag)])

        pending, tries = list(range(count)), [0] * count
        inflight: Dict[Any, int] = {}
        while pending or inflight:
            while pending and len(inflight) < self.backend.capacity + self.backend.queued \
                    and ready(pending[0]):
                i = pending.pop(0)
                inflight[self.backend.submit(solve_start, make(i))] = i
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
    return _distinct([r for r in records if feasible(r.final)], lambda r: r.final, count)


def _distinct(records: Sequence[StartRecord], of: Callable[[StartRecord], Optional[Outcome]],
              count: Optional[int] = None) -> List[StartRecord]:
    """At most `count` records in order of the cost of their outcome `of`
    then start, one per optimum (costs within SAME)."""
    chosen: List[StartRecord] = []
    for r in sorted(records, key=lambda r: (of(r).cost, r.index)):  # type: ignore[union-attr]
        cost = of(r).cost  # type: ignore[union-attr]
        if all(abs(cost - of(o).cost) > SAME * max(1.0, abs(cost))  # type: ignore[union-attr]
               for o in chosen):
            chosen.append(r)
        if len(chosen) == count:
            break
    return chosen


Done = Callable[[StartRecord, int, int], None]


def _incumbent(records: Sequence[StartRecord], before: int) -> float:
    """The least feasible screened cost of the starts before `before`."""
    return min((r.screened.cost for r in records[:max(0, before)]  # type: ignore[union-attr]
                if feasible(r.screened)), default=math.inf)


def _goes_on(out: Optional[Outcome], degree: int, max_points: int) -> bool:
    """Whether a refined record goes on to the next level: refinable, not
    converged, and the next level within max_points."""
    return out is not None and refinable(out) and not out.converged and \
        refine_next(degree, out.control_points) <= max_points


def _last(r: StartRecord) -> Optional[Outcome]:
    """A record's last level: its refined outcome, else its screened one."""
    return r.refined if r.refined is not None else r.screened


def _levels(out: Outcome) -> List[Any]:
    return out.levels or [out.level()]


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
    refine = s.refinement
    starts = _starts.draw(s, c.model, spec, s.search.starts, s.search.seed)
    common = {**_shipped(spec, base, c.source), "max_iter": max_iter}
    records = [StartRecord(st.index, st.kind, None) for st in starts]
    n = workers if workers is not None else (s.search.workers or os.cpu_count() or 1)
    runner = _Runner(min(n, len(starts)), scheduler, client)
    xs: Dict[Tuple[int, bool], Array] = {}
    # a refinement to follow: the screening holds the torques at the check times
    screen = refine is not None and refine_next(s.degree, c.control_points) <= refine.max_points
    progress = {"done": 0, "total": len(starts)}

    def report(r: StartRecord) -> None:
        progress["done"] += 1
        if on_start is not None:
            on_start(r, progress["done"], progress["total"])

    def screened(i: int, res: Dict[str, Any]) -> None:
        records[i].screened, records[i].error = res["outcome"], res["error"]
        if res["x"] is not None:
            xs[(i, False)] = res["x"]
        report(records[i])

    def start_task(i: int) -> Dict[str, Any]:
        st = starts[i]
        return {**common, "key": f"start-{st.index}", "solved": None, "screen": screen,
                "incumbent": _incumbent(records, i - LAG),
                "start": None if st.control_points is None else
                (c.variables(st.control_points), st.duration)}

    try:
        runner.run(len(starts), start_task, screened, lag=LAG)
        best = _best(records, refined_count(len(starts))) if refine is not None else []
        hopped = s.search.starts < HOPS_FROM
        while best:
            _refine_level(runner, best, xs, common, report, progress)
            going = [r for r in best if _goes_on(r.refined, s.degree, refine.max_points)]
            keep = max(1, len(going) // 2)  # hops compete for the same places
            top = min(going, key=lambda r: r.refined.cost, default=None)  # type: ignore
            if top is not None and not hopped and feasible(top.refined):
                # hops around the best optimum of the first level, if it is one (solved)
                going += _hop(runner, c, spec, top, records, xs, common, report, progress)
            hopped = True
            going = _distinct([r for r in going if _goes_on(_last(r), s.degree,
                                                            refine.max_points)], _last)
            best = going[:keep]
    finally:
        runner.close()
    refined = [r for r in records if feasible(r.refined)]
    chosen = _best(refined or records, 1)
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


def _hop(runner: _Runner, c: CProblem, spec: Mapping[str, Any], best: StartRecord,
         records: List[StartRecord], xs: Dict[Tuple[int, bool], Array], common: Dict[str, Any],
         report: Callable[[StartRecord], None], progress: Dict[str, int]) -> List[StartRecord]:
    """Starts around `best`'s refined optimum (_starts.hops), solved at its
    control points, each stopped early against `best`'s cost as a screened
    start is: new records, their solve their `screened` outcome."""
    assert best.refined is not None
    m = best.refined.control_points
    with c.at(m):
        P, T, _ = c.decode(xs[(best.index, True)])
        hops = _starts.hops(c.settings, c.model, spec, P, hop_count(c.settings.search.starts),
                            c.settings.search.seed)
        start = [(c.variables(Q), T) for Q in hops]
    new = [StartRecord(len(records) + k, "hop", None) for k in range(len(hops))]
    records.extend(new)
    progress["total"] += len(new)

    def solved(i: int, res: Dict[str, Any]) -> None:
        new[i].screened, new[i].error = res["outcome"], res["error"]
        if res["x"] is not None:
            xs[(new[i].index, False)] = res["x"]
        report(new[i])

    runner.run(len(new), lambda i: {**common, "key": f"hop-{new[i].index}", "solved": None,
                                    "screen": False, "incumbent": best.refined.cost, "points": m,
                                    "start": start[i]}, solved)
    return [r for r in new if refinable(r.screened)]


def _refine_level(runner: _Runner, best: List[StartRecord], xs: Dict[Tuple[int, bool], Array],
                  common: Dict[str, Any], report: Callable[[StartRecord], None],
                  progress: Dict[str, int]) -> None:
    """The records `best` refined by one level from their last refinable
    solution: a record's `refined` becomes the finer level's outcome (its
    levels all so far) where that is refinable, or where there was none."""
    progress["total"] += len(best)

    def solved(r: StartRecord) -> Tuple[Array, Outcome]:
        if r.refined is not None and refinable(r.refined):
            return xs[(r.index, True)], r.refined
        assert r.screened is not None
        return xs[(r.index, False)], r.screened

    given = [solved(r) for r in best]

    def refined(i: int, res: Dict[str, Any]) -> None:
        r, out = best[i], res["outcome"]
        if res["error"]:
            r.error = res["error"]
        if out is not None:
            out.levels = _levels(given[i][1]) + out.levels[1:]
            if refinable(out) or r.refined is None:
                r.refined = out
                xs[(r.index, True)] = res["x"]
        report(r)

    runner.run(len(best), lambda i: {**common, "key": f"refine-{best[i].index}", "start": None,
                                     "screen": False, "incumbent": math.inf,
                                     "solved": given[i]}, refined)
