"""Where work runs in parallel: a local process pool or a Dask cluster, each
running a module-level function on one task (a dict) at a time, and the
files a task names shipped with it (workers need not share a file system
with the client): the cases of a sweep (_sweep_case), the starts of a
multi-start solve (_multistart)."""
from __future__ import annotations

import copy
import ctypes
import hashlib
import multiprocessing
import os
import signal
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Mapping, Optional, Sequence, Set, Tuple

from ._cproblem import HAVE_OPTIMIZER
from ._dotted import get_key, set_key
from ._errors import SweepError
from ._schema import FILE_KEYS
from ._version import __version__

__all__ = ["Dask", "Pool", "WorkerLost", "local_spec", "ship_files", "single_threaded"]

Task = Dict[str, Any]
Files = Dict[str, Tuple[str, bytes]]

_CACHE: Dict[str, str] = {}


def _materialize(files: Files) -> Dict[str, str]:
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


def ship_files(paths: Mapping[str, Iterable[Any]], source: str) -> Tuple[Files, Dict[str, Dict[str, str]]]:
    """The files named by each file key (FILE_KEYS: key -> the paths it
    takes; values that are not strings are skipped), read once: token ->
    (file name, bytes), and per key the map from path to token."""
    files: Files = {}
    tokens: Dict[str, Dict[str, str]] = {k: {} for k in paths}
    for key, found in paths.items():
        for p in found:
            if not isinstance(p, str):
                continue
            try:
                data = Path(p).read_bytes()
            except OSError as e:
                raise SweepError(f"{source}: {key} {p}: cannot read it ({e.strerror})") \
                    from None
            token = hashlib.sha256(data).hexdigest()[:24]
            files[token] = (Path(p).name, data)
            tokens[key][p] = token
    return files, tokens


def local_spec(spec: Mapping[str, Any], files: Files) -> Dict[str, Any]:
    """A task's problem dict with its file tokens (ship_files) replaced by
    the local copies of the files."""
    paths = _materialize(files)
    out = copy.deepcopy(dict(spec))
    for path in FILE_KEYS:
        token = get_key(out, path)
        if isinstance(token, str) and token in paths:
            set_key(out, path, paths[token])
    return out


def single_threaded() -> None:
    """One BLAS thread per process (inherited by the workers started
    after): the parallelism is the workers'."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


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

    def submit(self, fn: Callable[[Task], Any], task: Task) -> Any:
        """fn(task) in a worker: a module-level function (pickled by name)."""
        try:
            return self.pool.submit(fn, task)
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

    def submit(self, fn: Callable[[Task], Any], task: Task) -> Any:
        return self.client.submit(fn, task, pure=False,
                                  key=f"poe-{task.get('key', fn.__name__)}-"
                                      f"{os.urandom(4).hex()}")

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
