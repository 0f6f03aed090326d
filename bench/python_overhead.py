#!/usr/bin/env python3
"""Python front end: per-call overhead and the batch form.

Measures, side by side in one process, on the UR5 of example-robot-data
(6R, loaded from the same URDF by both libraries):

1. one state: `model.inverse_dynamics(q, qd, qdd)`, `model.forward_dynamics(q,
   qd, tau)` and `model.mass_matrix(q)` against Pinocchio's own binding
   `pin.rnea`, `pin.aba`, `pin.crba` (float64 arrays of shape (6,), the same
   ones for both; target: poe at most 1.0x Pinocchio);
2. 10,000 states: the batch form `model.inverse_dynamics(Q, Qd, Qdd)` with
   (10000, 6) arrays (the loop in C) against a Python loop of single calls
   over the same rows, `for i in range(N): tau[i] = model.inverse_dynamics(
   Q[i], Qd[i], Qdd[i])` (target: batch >= 20x faster per state). The loop
   over pre-split rows (a list of (6,) arrays, no indexing) and Pinocchio's
   loop are shown too;
3. the same batch on two threads against one, unpinned (the glue shares
   batches of 512 states or more with a helper thread when the process may
   use two CPUs).

Method: pinned to the last core (os.sched_setaffinity; unpinned for 3.); each measurement is
a batch of calls (~2 ms for single calls, one whole pass for the 10,000
states), batches of the two contenders alternate (and which goes first), so
that both see the same machine noise; times are medians over batches, and a
ratio is the median of the ratios of neighbouring batches. Before timing,
poe's and Pinocchio's results are checked to agree (1e-9 relative).

Usage: python3 -m bench.python_overhead [--batches 101] [--results bench/RESULTS.md]
With --results, the section "Python front end" of that file is
replaced (or appended) by bench/results.py's writer, and the rest of the file
is left alone. Needs the poe
package (pip install ./bindings/python), pin and example-robot-data.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, List, Tuple

import numpy as np

from bench.results import rewrite

SECTION = "## Python front end"
STATES = 10_000


def _imports():
    try:
        import poe
    except ImportError:
        sys.exit("python_overhead: the poe package is not importable: pip install "
                 "./bindings/python (or run with PYTHONPATH=build/cc-double/python after "
                 "make test)")
    try:
        import pinocchio as pin
    except ImportError:
        sys.exit("python_overhead: Pinocchio is not installed: pip install pin")
    return poe, pin


def ur5_path() -> Path:
    prefix = subprocess.run([sys.executable, "-m", "cmeel", "cmake"], capture_output=True,
                            text=True, check=True).stdout.strip()
    path = Path(prefix) / "share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    if not path.is_file():
        sys.exit(f"python_overhead: {path} not found: pip install example-robot-data")
    return path


def pin_core() -> str:
    if not hasattr(os, "sched_setaffinity"):
        return "not pinned"
    cpu = max(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return f"pinned to CPU {cpu}"


def load() -> str:
    try:
        return "load average %.2f %.2f %.2f" % os.getloadavg()
    except OSError:  # pragma: no cover
        return "load average unknown"


def per_call(f: Callable[[], object], calls: int) -> float:
    """Mean time of one call of f [s] over `calls` calls."""
    t0 = time.perf_counter()
    for _ in range(calls):
        f()
    return (time.perf_counter() - t0) / calls


def duel(a: Callable[[], float], b: Callable[[], float],
         batches: int) -> Tuple[float, float, float]:
    """Median time of a, of b, and the median ratio a/b over batch pairs."""
    ta: List[float] = []
    tb: List[float] = []
    for k in range(batches):
        if k % 2:
            x = a()
            y = b()
        else:
            y = b()
            x = a()
        ta.append(x)
        tb.append(y)
    ratios = [x / y for x, y in zip(ta, tb)]
    return statistics.median(ta), statistics.median(tb), statistics.median(ratios)


def calibrate(f: Callable[[], object], target: float = 2e-3) -> int:
    calls = 16
    while per_call(f, calls) * calls < target:
        calls *= 2
    return calls


def measure(batches: int) -> dict:
    poe, pin = _imports()
    from poe._poe_cffi import lib
    cpus = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else set()
    load_before = load()
    where = pin_core()
    urdf = ur5_path()
    model = poe.Model.from_urdf(urdf)
    pm = pin.buildModelFromUrdf(str(urdf))
    pd = pm.createData()
    assert [pm.names[i] for i in range(1, pm.njoints)] == list(model.joint_names)
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, 6) for _ in range(3))
    Q, Qd, Qdd = (rng.uniform(-1.5, 1.5, (STATES, 6)) for _ in range(3))
    rows = list(zip(list(Q), list(Qd), list(Qdd)))
    tau = np.empty((STATES, 6))

    # Agreement first.
    ref = np.array([pin.rnea(pm, pd, Q[i], Qd[i], Qdd[i]) for i in range(STATES)])
    batch = model.inverse_dynamics(Q, Qd, Qdd)
    err = float(np.abs(batch - ref).max() / np.abs(ref).max())
    assert err < 1e-9, f"poe and Pinocchio disagree: {err:.2e}"

    tau1 = model.inverse_dynamics(q, qd, qdd)
    err = max(err, float(np.abs(model.forward_dynamics(q, qd, tau1) - qdd).max()
                         / np.abs(qdd).max()))
    singles = []  # (poe call, Pinocchio call, poe s, pin s, ratio)
    for poe_name, pin_name, poe_one, pin_one in (
            ("model.inverse_dynamics(q, qd, qdd)", "pin.rnea(model, data, q, qd, qdd)",
             lambda: model.inverse_dynamics(q, qd, qdd), lambda: pin.rnea(pm, pd, q, qd, qdd)),
            ("model.forward_dynamics(q, qd, tau)", "pin.aba(model, data, q, qd, tau)",
             lambda: model.forward_dynamics(q, qd, tau1), lambda: pin.aba(pm, pd, q, qd, tau1)),
            ("model.mass_matrix(q)", "pin.crba(model, data, q)",
             lambda: model.mass_matrix(q), lambda: pin.crba(pm, pd, q))):
        for f in (poe_one, pin_one):  # warm-up
            per_call(f, 20000)
        calls = max(calibrate(poe_one), calibrate(pin_one))
        t1, t2, r = duel(lambda: per_call(poe_one, calls), lambda: per_call(pin_one, calls),
                         batches)
        singles.append((poe_name, pin_name, t1, t2, r))
    t_poe, t_pin, r_single = singles[0][2:]

    def poe_batch() -> float:
        t0 = time.perf_counter()
        model.inverse_dynamics(Q, Qd, Qdd)
        return (time.perf_counter() - t0) / STATES

    def poe_loop() -> float:
        f = model.inverse_dynamics
        t0 = time.perf_counter()
        for i in range(STATES):
            tau[i] = f(Q[i], Qd[i], Qdd[i])
        return (time.perf_counter() - t0) / STATES

    def poe_rows() -> float:
        f = model.inverse_dynamics
        t0 = time.perf_counter()
        for a, b, c in rows:
            f(a, b, c)
        return (time.perf_counter() - t0) / STATES

    def pin_loop() -> float:
        t0 = time.perf_counter()
        for i in range(STATES):
            tau[i] = pin.rnea(pm, pd, Q[i], Qd[i], Qdd[i])
        return (time.perf_counter() - t0) / STATES

    loops = max(11, batches // 5)
    t_loop, t_batch, r_loop = duel(poe_loop, poe_batch, loops)
    t_rows, _, r_rows = duel(poe_rows, poe_batch, loops)
    t_pin_loop, _, r_pin_loop = duel(pin_loop, poe_batch, loops)

    # The batch in each build of poe_rnea_lanes this CPU runs, and row by row
    # (poe_rnea per state: the batch before poe_rnea_lanes), against the default.
    builds = []
    if hasattr(lib, "poepy_set_batch_isa"):
        best = lib.poepy_set_batch_isa(2)
        for k in range(-1, best + 1):
            lib.poepy_set_batch_isa(k)
            name = ffi_string(lib.poepy_batch_kernel())

            def in_build(k: int = k) -> float:
                lib.poepy_set_batch_isa(k)
                return poe_batch()

            def in_best() -> float:
                lib.poepy_set_batch_isa(2)
                return poe_batch()

            t_k, _, r_k = duel(in_build, in_best, loops)
            builds.append((name, t_k, r_k))
        lib.poepy_set_batch_isa(2)

    # The batch on two threads against one, unpinned (pinned, the glue keeps
    # to one thread: a second would share the core).
    threads = None
    if hasattr(lib, "poepy_set_threads") and len(cpus) > 1:
        os.sched_setaffinity(0, cpus)

        def batch_on(k: int) -> Callable[[], float]:
            def run() -> float:
                lib.poepy_set_threads(k)
                return poe_batch()
            return run

        try:
            t_two, t_one, r_threads = duel(batch_on(2), batch_on(1), loops)
        finally:
            lib.poepy_set_threads(2)  # the default
        threads = dict(t_two=t_two, t_one=t_one, r_threads=r_threads, cpus=len(cpus))
    kernel = (ffi_string(lib.poepy_batch_kernel()) if hasattr(lib, "poepy_batch_kernel")
              else "poe_rnea row by row")
    return dict(
        where=where, calls=calls, batches=batches, loops=loops, err=err, singles=singles,
        t_poe=t_poe, t_pin=t_pin, r_single=r_single, t_batch=t_batch, t_loop=t_loop,
        r_loop=r_loop, t_rows=t_rows, r_rows=r_rows, t_pin_loop=t_pin_loop,
        r_pin_loop=r_pin_loop, pin_version=pin.__version__, numpy=np.__version__,
        poe_version=poe.__version__, threads=threads, kernel=kernel, load=load_before,
        builds=builds)


def ffi_string(p: object) -> str:
    from poe._poe_cffi import ffi
    return ffi.string(p).decode()


def section(r: dict) -> str:
    us = 1e6
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    try:
        import cffi
        cffi_version = cffi.__version__
    except ImportError:  # pragma: no cover
        cffi_version = "?"
    ok2 = "met" if r["r_loop"] >= 20 else "NOT met"
    rows = [
        ("measurement (UR5, 6R)", "time", "ratio", "target"),
        ("---", "---:", "---:", "---"),
    ]
    for poe_name, pin_name, t1, t2, ratio in r["singles"]:
        rows += [(f"`{poe_name}`, one state", f"{t1 * us:.2f} µs", "", ""),
                 (f"`{pin_name}`, one state", f"{t2 * us:.2f} µs", f"poe / pin = {ratio:.2f}",
                  f"≤ 1: {'met' if ratio <= 1 else 'NOT met'}")]
    rows += [
        ("batch `model.inverse_dynamics(Q, Qd, Qdd)`, (10000, 6)",
         f"{r['t_batch'] * us:.3f} µs / state", "", ""),
        ("Python loop `tau[i] = model.inverse_dynamics(Q[i], Qd[i], Qdd[i])`",
         f"{r['t_loop'] * us:.2f} µs / state", f"loop / batch = {r['r_loop']:.1f}",
         f"≥ 20: {ok2}"),
        ("Python loop over pre-split rows (a list of (6,) arrays)",
         f"{r['t_rows'] * us:.2f} µs / state", f"loop / batch = {r['r_rows']:.1f}", ""),
        ("Python loop `tau[i] = pin.rnea(model, data, Q[i], Qd[i], Qdd[i])`",
         f"{r['t_pin_loop'] * us:.2f} µs / state",
         f"loop / poe batch = {r['r_pin_loop']:.1f}", ""),
    ]
    th = r["threads"]
    if th:
        rows.append((f"batch on 2 threads, not pinned ({th['cpus']} CPUs; 1 thread: "
                     f"{th['t_one'] * us:.3f} µs / state)", f"{th['t_two'] * us:.3f} µs / state",
                     f"1 thread / 2 threads = {1 / th['r_threads']:.2f}", ""))
    table = "\n".join("| " + " | ".join(row) + " |" for row in rows)
    build_rows = [("batch of 10,000 states (UR5), one thread, pinned", "time",
                   "/ default build", "Python loop / this"), ("---", "---:", "---:", "---:")]
    for name, t, ratio in r["builds"]:
        build_rows.append((name, f"{t * us:.3f} µs / state", f"{ratio:.2f}",
                           f"{r['t_loop'] / t:.1f}"))
    builds = ("\n\nThe batch form in each build this CPU runs (the default is the last), and row by\n"
              "row, one `poe_rnea` each (`poepy_set_batch_isa`; the same alternating method;\n"
              "the last column is a ratio of medians, the Python loop's above over this time):\n\n"
              + "\n".join("| " + " | ".join(row) + " |" for row in build_rows)
              if r["builds"] else "")
    return f"""{SECTION}

Generated by `python3 -m bench.python_overhead --results bench/RESULTS.md` on {stamp};
rerun it to refresh this section (it rewrites the section, numbers and all).

{table}{builds}

Times are medians over batches; ratios the medians of the ratios of neighbouring
batches, the two contenders alternating (single calls: {r['batches']} batches of
~2 ms; 10,000 states: {r['loops']} passes each). Before timing, the batch
result agrees with Pinocchio's to {r['err']:.1e} relative (and forward_dynamics
undoes inverse_dynamics to that).

What the times are made of: a single call is ~{r['t_poe'] * us:.1f} µs, of which the C
`poe_rnea` is about a third (see "Core dynamics vs Pinocchio"): one state goes through
`poe._fastcall` (bindings/python/fastcall/fastcall.c), one CPython function that takes
the three arrays through the buffer protocol, allocates the result and calls the glue's
loop (the Model's lock, the finiteness checks, the core) with the GIL released; through
cffi, four `ffi.from_buffer` and the checks in Python had cost more than the C itself.
Anything but one float64 state (batches, sequences, errors) takes the cffi path. The
batch form runs `poe_rnea_lanes` (libpoe/rnea_lanes.c): the same
recursions on 8 states per pass, stored side by side so that the compiler vectorizes
every step, with a vectorized sine and cosine; the glue copies each pass's states in
and out and redoes a failing pass row by row, for the error report. The extension
carries two more builds of that file, for AVX2 + FMA and for AVX-512, and picks the best
the CPU runs (the core's own flags stay those of any x86-64); here it ran the
{r['kernel']} build.
Batches of 512 states or more are shared, 128 rows at a time, with a helper thread (one
per process) when the process may use two CPUs; the caller takes rows until none are
left and waits only for rows the helper is running, so a helper that gets no CPU costs
a wake-up, not the batch. In the pinned rows above the process may use one CPU, so they
are one core's times; the last row is the same batch unpinned, with the helper against
without, on a machine whose other users set how much of a second CPU there is
({r['load']} before the run). The loop's
per-state time is a single call's plus the row indexing `Q[i]` and the copy into
`tau[i]`, so loop / batch is about (Python overhead + C RNEA) / (batch time per state).

Setup: {platform.machine()}, {os.cpu_count()} cores, {platform.platform()}; {r['where']};
Python {platform.python_version()}, numpy {r['numpy']}, cffi {cffi_version}, poe
{r['poe_version']} (cffi API mode, the C core compiled with the interpreter's flags
plus -O3), Pinocchio {r['pin_version']} (PyPI wheel `pin`).
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batches", type=int, default=101,
                    help="batches per single-call measurement (default 101)")
    ap.add_argument("--results", type=Path, help="RESULTS.md to update")
    args = ap.parse_args()
    text = section(measure(args.batches))
    print(text)
    if args.results:
        rewrite(args.results, SECTION, text)
        print(f"wrote the section to {args.results}")


if __name__ == "__main__":
    main()
