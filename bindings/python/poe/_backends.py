"""One case of a sweep, solved in a worker process (never raising: a
failure is the case's row), and where the workers run: a local process pool
or a Dask cluster."""
from __future__ import annotations

import copy
import ctypes
import multiprocessing
import os
import signal
import socket
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Set, Tuple

import numpy as np

from ._cproblem import HAVE_OPTIMIZER
from ._errors import ProblemError, SweepError
from ._problem import Problem
from ._schema import FILE_KEYS, get_key, set_key
from ._version import __version__
from ._warm import shifted_control_points, within_limits

__all__ = ["Dask", "Pool", "WorkerLost", "complete_row", "solve_case"]

_CACHE: Dict[str, str] = {}


def _materialize(files: Mapping[str, Tuple[str, bytes]]) -> Dict[str, str]:
    """The shipped files (token -> (name, bytes)) as local paths, written
    once per process into the temporary directory (workers need not share a
    file system with the client)."""
    out = {}
    for token, (name, data) in files.items():
        if token not in _CACHE:
            d = Path(tempfile.gettempdir()) / "poe-sweep" / token
            d.mkdir(parents=True, exist_ok=True)
            p = d / name
            if not p.exists() or p.read_bytes() != data:
                tmp = d / f".{name}.{os.getpid()}.tmp"
                tmp.write_bytes(data)
                os.replace(tmp, p)
            _CACHE[token] = str(p)
        out[token] = _CACHE[token]
    return out


def solve_case(task: Dict[str, Any]) -> Dict[str, Any]:
    """Solves one case; never raises: a failure is a row with status
    'error' and the message. Returns {'row': dict, 'result': Result|None}.
    (The environment variable POE_SWEEP_CRASH_CASES, a comma-separated list
    of case numbers, kills the worker on those: the tests' lost worker.)"""
    t0 = time.perf_counter()
    row: Dict[str, Any] = {"case": task["case"], "params": task["params"],
                           "worker": f"{socket.gethostname()}:{os.getpid()}",
                           "warm_start": task["warm_kind"], "warm_case": -1,
                           "warm_distance": None, "error": ""}
    result = None
    if str(task["case"]) in os.environ.get("POE_SWEEP_CRASH_CASES", "").split(","):
        os._exit(70)  # fault injection for the tests: this worker dies on this case
    try:
        paths = _materialize(task["files"])
        spec = copy.deepcopy(task["spec"])
        for path in FILE_KEYS:
            token = get_key(spec, path)
            if isinstance(token, str) and token in paths:
                set_key(spec, path, paths[token])
        problem = Problem.from_dict(spec, ".", task["source"])
        warm = task.get("warm")
        if warm is not None:
            P = within_limits(shifted_control_points(np.asarray(warm["control_points"]),
                                                     problem.q_start, problem.q_end, spec,
                                                     problem.degree), spec, problem.degree,
                              problem.model.lower, problem.model.upper)
            spec.setdefault("initial", {})["control_points"] = P.tolist()
            try:
                problem = Problem.from_dict(spec, ".", task["source"])
                row.update(warm_start="neighbour", warm_case=warm["case"],
                           warm_distance=warm["distance"])
            except ProblemError as e:  # e.g. another control point count: start cold
                row["warm_start"] = "none"
                row["error"] = f"warm start from case {warm['case']} not usable: {e}"
                spec.pop("initial")
        result = problem.solve(rate=task["rate"])
        result.problem = task["problem_file"]
        row.update(status=result.status, status_code=int(result.status_code),
                   success=bool(result.success), cost=float(result.cost),
                   effort=float(result.effort), initial_cost=float(result.initial_cost),
                   iterations=int(result.iterations), solve_time=float(result.solve_time),
                   violation=float(result.violation), duration=float(result.duration),
                   payload=float(result.payload), control_points=result.control_points.tolist(),
                   q_start=problem.q_start.tolist(), q_end=problem.q_end.tolist())
    except Exception as e:  # noqa: BLE001 - one case's failure is its row
        row.update(status="error", error=f"{type(e).__name__}: {e}")
    row["wall_time"] = time.perf_counter() - t0
    return {"row": complete_row(row), "result": result}


_ROW_DEFAULTS: Dict[str, Any] = {
    "status": "error", "status_code": -1000, "success": False, "cost": None, "effort": None,
    "initial_cost": None, "iterations": None, "solve_time": None, "violation": None,
    "duration": None, "payload": None, "control_points": None, "q_start": None, "q_end": None,
    "wall_time": None}


def complete_row(row: Dict[str, Any]) -> Dict[str, Any]:
    """The row with every column of the data set (None where it has none)."""
    for k, v in _ROW_DEFAULTS.items():
        row.setdefault(k, v)
    return row


def _probe() -> str:
    """What a Dask worker runs first: poe importable, with the optimizer."""
    if not HAVE_OPTIMIZER:
        raise RuntimeError("poe on this worker was built without Ipopt")
    return __version__


def _worker_init() -> None:
    """A pool worker: Ctrl-C is the parent's to handle, and the worker dies
    with its parent (Linux: prctl PR_SET_PDEATHSIG)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


class WorkerLost(Exception):
    """The process running a case died (a crash in C, killed)."""


class Pool:
    """A local process pool (spawned processes: no forked threads)."""
    retries = False  # a lost worker fails every case in flight: isolate them

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._start()

    def _start(self) -> None:
        self.pool = ProcessPoolExecutor(self.workers, multiprocessing.get_context("spawn"),
                                        initializer=_worker_init)

    queued = 0  # the pool's own queue hides the hand-over

    @property
    def capacity(self) -> int:
        return self.workers

    def submit(self, task: Dict[str, Any]) -> Any:
        try:
            return self.pool.submit(solve_case, task)
        except BrokenProcessPool as e:  # broke since the last wait: a suspect too
            lost: Future = Future()
            lost.set_exception(e)
            return lost

    def wait(self, futures: Sequence[Any]) -> Set[Any]:
        return set(wait(futures, return_when=FIRST_COMPLETED)[0])

    def result(self, future: Any) -> Dict[str, Any]:
        try:
            return future.result()
        except BrokenProcessPool as e:
            raise WorkerLost(str(e)) from None

    def restart(self) -> None:
        self.close(abandon=True)
        self._start()

    def close(self, abandon: bool = False) -> None:
        if not abandon:
            self.pool.shutdown(wait=True)
            return
        procs = list((getattr(self.pool, "_processes", None) or {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:  # cases still running are abandoned (resumed next time)
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(5)


class Dask:
    """A Dask cluster (dask.distributed): the scheduler at `address`, or a
    Client given. The scheduler retries a case whose worker died on another
    worker (distributed's allowed-failures) before it reports KilledWorker."""
    retries = True

    def __init__(self, address: Optional[str] = None, client: Any = None) -> None:
        try:  # dask is optional (pip install 'poe[sweep]'): imported where needed
            import distributed
        except ImportError:
            raise SweepError("--scheduler needs dask.distributed: pip install "
                             "'dask[distributed]'") from None
        self.distributed = distributed
        self.own = client is None
        try:
            self.client = client if client is not None else distributed.Client(address,
                                                                               timeout=30)
        except (OSError, TimeoutError) as e:
            raise SweepError(f"--scheduler {address}: cannot connect ({e})") from None
        try:
            self.client.submit(_probe, pure=False).result(timeout=120)
        except Exception as e:  # noqa: BLE001
            self.close()
            raise SweepError(f"the Dask workers cannot run poe: {type(e).__name__}: {e}") \
                from None

    _threads, _asked = 1, -1e9

    @property
    def capacity(self) -> int:
        """Worker threads of the cluster (asked again every few seconds:
        workers may come and go)."""
        if time.monotonic() - self._asked > 5.0:
            self._threads = max(1, sum(self.client.nthreads().values()))
            self._asked = time.monotonic()
        return self._threads

    @property
    def queued(self) -> int:
        """Warm-started cases sent beyond the threads, one per thread: a
        thread finds its next case waiting (the round trip to the scheduler
        hidden)."""
        return self.capacity

    def submit(self, task: Dict[str, Any]) -> Any:
        return self.client.submit(solve_case, task, pure=False,
                                  key=f"poe-case-{task['case']}-{os.urandom(4).hex()}")

    def wait(self, futures: Sequence[Any]) -> Set[Any]:
        return set(self.distributed.wait(futures, return_when="FIRST_COMPLETED").done)

    def result(self, future: Any) -> Dict[str, Any]:
        try:
            return future.result()
        except self.distributed.KilledWorker as e:
            raise WorkerLost(str(e)) from None

    def restart(self) -> None:  # pragma: no cover - the scheduler restarts workers
        pass

    def close(self, abandon: bool = False) -> None:
        if self.own:
            self.client.close()
