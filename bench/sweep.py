#!/usr/bin/env python3
"""Sweeps: cases per second of `poe sweep`, and what warm starts save.

The 200-case weightlifter sweep data/sweeps/weightlifter_payload.toml (20 payloads
of 0-40 kg added to the barbell x 10 durations of 1-2.5 s; the paper's 40 kg lift
in 1.5 s is among its neighbours) is solved into fresh data sets:

  cold, 1 and 2 workers    every case from the straight line (--no-warm-start),
                           the local process pool (spawned processes);
  warm, 1 and 2 workers    each case from the solution of its nearest solved
                           neighbour in normalized (payload, duration) space;
  warm, Dask               dask.distributed LocalCluster, 2 worker processes of 1
                           thread (skipped without dask).

Cases per second = cases / wall time of run_sweep (pool start-up included, data
set writes included), the fastest of --repeat runs (default 2) taken in alternating
order: the machine may be shared, and each run also records the CPU the rest of
the machine took meanwhile (/proc/stat less our own). Iterations: Ipopt's, per case. "Same optimum": the warm
case's cost within 1e-6 (relative) of the cold one.

Then motion primitives (poe.primitives): K principal components of the
converged control points of the warm 2-worker data set, 80 % of the cases to
fit, the other 20 % held out; every held-out case solved from the straight line,
from the primitive blend ([initial] primitives, weights fitted on payload and
duration) and from its nearest training case.

    python3 -m bench.sweep [--out BODY.md] [--quick] [-k K] [--repeat R]

--out writes the RESULTS.md section body (bench/Makefile hands it to results.py).
Needs the poe package (built by `make -C bench sweep`) and pyarrow; without
pyarrow it says so and exits 0. --quick: a 4 x 3 sweep, for a smoke test.
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Dict, Optional  # noqa: E402

import numpy as np  # noqa: E402

from bench.machine import cpu_name  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SWEEP = ROOT / "data" / "sweeps" / "weightlifter_payload.toml"


def busy_seconds() -> float:
    """CPU seconds the whole machine has been busy (all cores, /proc/stat)."""
    try:
        f = [float(x) for x in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    except (OSError, ValueError, IndexError):
        return float("nan")
    idle = f[3] + (f[4] if len(f) > 4 else 0.0)
    return (sum(f[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def own_seconds() -> float:
    """CPU seconds of this process and its reaped children (the pool's workers)."""
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


class Load:
    """The CPU the rest of the machine took while a run ran: busy core-seconds
    less our own (ours include the pool's workers once they are reaped)."""

    def __enter__(self) -> "Load":
        self.t, self.busy, self.own = time.perf_counter(), busy_seconds(), own_seconds()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.wall = time.perf_counter() - self.t
        self.ours = own_seconds() - self.own
        self.others = max(0.0, busy_seconds() - self.busy - self.ours) / self.wall


def run(label: str, sweep: Any, out: Path, cluster: Any = None, **kw: Any) -> Dict[str, Any]:
    import poe
    from poe.sweep import run_sweep

    with Load() as load:
        t0 = time.perf_counter()
        s = run_sweep(sweep, out, **kw)
        wall = time.perf_counter() - t0
        if cluster is not None:  # reap the Dask workers, so that their CPU counts as ours
            cluster.close()
    ds = poe.dataset.load(out)
    it = ds["iterations"][ds.success]
    row = {"label": label, "cases": s.solved, "wall": wall, "rate": s.solved / wall,
           "converged": int(ds.success.sum()), "mean_it": float(it.mean()),
           "median_it": float(np.median(it)), "cost": ds["cost"],
           "solve": float(np.nansum(ds["solve_time"])), "warm": list(ds["warm_start"]),
           "iterations": ds["iterations"], "cpu": load.ours, "others": load.others}
    print(f"bench: {label:>22s}: {s.solved} cases in {wall:6.1f} s = {row['rate']:5.2f} "
          f"cases/s, {row['converged']} converged, mean {row['mean_it']:.1f} iterations, "
          f"{load.ours:.1f} CPU s; other processes took {load.others:.2f} cores", flush=True)
    return row


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, help="write the RESULTS.md section body here")
    ap.add_argument("--quick", action="store_true", help="a 4 x 3 sweep (smoke test)")
    ap.add_argument("-k", type=int, default=4, help="primitives (default 4)")
    ap.add_argument("--repeat", type=int, default=2,
                    help="runs of each configuration, the fastest kept (default 2)")
    args = ap.parse_args()
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        print("bench: sweep skipped: needs pyarrow (pip install pyarrow; tools/setup.sh)")
        return 0
    import poe
    from poe.sweep import Sweep

    sweep = Sweep.from_toml(SWEEP)
    if args.quick:
        sweep.cases = [c for c in sweep.cases if c["payload.mass"] in
                       {sweep.cases[0]["payload.mass"], 40.0}][:12]
    n = len(sweep.cases)
    try:
        import distributed
    except ImportError:
        distributed = None
        print("bench: no dask.distributed: the Dask row is skipped")
    configs = [(f"{'warm' if warm else 'cold'}, {w} worker{'s' if w > 1 else ''}",
                {"workers": w, "warm_start": warm}) for warm in (False, True) for w in (1, 2)]
    if distributed is not None:
        configs.append(("warm, Dask, 2 workers", {"dask": True, "warm_start": True}))
    best: Dict[str, Dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix="poe-bench-sweep-") as tmp:
        base = Path(tmp)
        for rep in range(args.repeat):  # alternate the order; keep each one's fastest run
            for k, (label, kw) in enumerate(configs if rep % 2 == 0 else configs[::-1]):
                out = base / f"run-{rep}-{k}"
                if kw.get("dask"):
                    with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                                  processes=True, dashboard_address=None,
                                                  silence_logs=40) as cluster:
                        row = run(label, sweep, out, cluster, scheduler=cluster.scheduler_address,
                                  warm_start=True)
                else:
                    row = run(label, sweep, out, **kw)
                row["dir"] = out
                if label not in best or row["wall"] < best[label]["wall"]:
                    best[label] = row
        rows = [best[label] for label, _ in configs]
        dask_row: Optional[Dict[str, Any]] = rows[4] if len(rows) > 4 else None

        cold = rows[0]
        for r in rows:
            r["same"] = int(np.sum(np.abs(r["cost"] - cold["cost"]) <= 1e-6 * np.abs(
                cold["cost"])))
            r["lower"] = int(np.sum(r["cost"] < cold["cost"] * (1 - 1e-6)))
            rel = (r["cost"] - cold["cost"]) / np.abs(cold["cost"])
            r["higher"] = int(np.sum(rel > 1e-6))
            r["worst"] = float(rel.max())

        data = rows[3]["dir"]  # warm, 2 workers
        prim, train, held = poe.primitives.fit(data, args.k, holdout=0.2, seed=0)
        prim_file = data / "primitives.npz"
        prim.save(prim_file)
        print(f"bench: {prim.k} primitives from {len(train)} cases, explained "
              f"{', '.join(f'{100 * e:.1f}' for e in prim.explained)} %; evaluating "
              f"{len(held)} held-out cases", flush=True)
        t0 = time.perf_counter()
        report = poe.primitives.evaluate(data, prim_file, held, train)
        eval_time = time.perf_counter() - t0
        print(f"bench: held out: cold {report['cold']['mean_iterations']:.1f}, primitives "
              f"{report['primitives']['mean_iterations']:.1f}, nearest "
              f"{report['neighbour']['mean_iterations']:.1f} mean iterations ({eval_time:.0f} s)")

    r1c, r2c, r1w, r2w = rows[:4]
    lines = [
        f"`bench/sweep.py` on {cpu_name()}, {os.cpu_count()} cores (not pinned: the workers "
        f"need both), Python {platform.python_version()}. The sweep: "
        f"`data/sweeps/weightlifter_payload.toml`, {n} cases of the paper's weightlifter "
        "(payload 0-40 kg added to the 40 kg barbell, 20 values, x duration 1-2.5 s, "
        "10 values; cubic, 9 control points, tol 1e-8). Cases per second: the cases over "
        "the wall time of `run_sweep` (pool start-up and data set writes included), the "
        f"fastest of {args.repeat} runs, in alternating order. CPU: the seconds of this process and its workers; other load: the cores the "
        "rest of the machine kept busy meanwhile (from /proc/stat), which the workers could "
        "not have.",
        "",
        "| run | wall [s] | cases/s | speed-up | CPU [s] | cases per CPU s | other load "
        "[cores] | converged | mean (median) iterations | same optimum as cold |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        ref = r1c if r["label"].startswith("cold") else r1w
        other = [f"{r['lower']} lower"] if r["lower"] else []
        if r["higher"]:
            other.append(f"{r['higher']} higher, by up to {100 * r['worst']:.2g} %")
        same = f"{r['same']}/{n}" + (f" ({'; '.join(other)})" if other else "")
        lines.append(f"| {r['label']} | {r['wall']:.1f} | {r['rate']:.2f} | "
                     f"{ref['wall'] / r['wall']:.2f}x | {r['cpu']:.1f} | "
                     f"{r['cases'] / r['cpu']:.2f} | {r['others']:.2f} | "
                     f"{r['converged']}/{n} | "
                     f"{r['mean_it']:.1f} ({r['median_it']:.0f}) | {same} |")
    cut = 1 - r2w["mean_it"] / r2c["mean_it"]
    neighbours = r2w["warm"].count("neighbour")
    lines += [
        "",
        f"- **Scaling**: 2 workers solve {r2c['rate'] / r1c['rate']:.2f}x (cold) and "
        f"{r2w['rate'] / r1w['rate']:.2f}x (warm) the cases per second of 1 worker on this "
        f"2-core machine, while other processes kept {min(r['others'] for r in rows):.1f} to "
        f"{max(r['others'] for r in rows):.1f} of its cores busy"
        + (" (a shared machine: the second worker often waited for a core)"
           if max(r["others"] for r in rows) > 0.3 else "")
        + f". Cold cases per CPU second: {r1c['cases'] / r1c['cpu']:.2f} with 1 worker, "
        f"{r2c['cases'] / r2c['cpu']:.2f} with 2"
        + (" (the same work: on idle cores 2 workers would come near twice the rate)."
           if abs(r2c["cpu"] / r1c["cpu"] - 1) < 0.15 else "."),
        f"- **Warm starts**: {neighbours} of {n} cases started from a solved neighbour (the "
        f"others are seeds); mean iterations {r2c['mean_it']:.1f} -> {r2w['mean_it']:.1f} "
        f"({100 * cut:.0f} % fewer), {r2c['cpu'] / r2w['cpu']:.2f}x less CPU per case "
        f"({r1c['cpu'] / r1w['cpu']:.2f}x with 1 worker), and "
        f"{r2w['rate'] / r2c['rate']:.2f}x the cases per second with 2 workers "
        f"({r1w['rate'] / r1c['rate']:.2f}x with 1).",
    ]
    if dask_row is not None:
        extra = (dask_row["cpu"] - r2w["cpu"]) / n
        lines.append(f"- **Dask** (LocalCluster, 2 processes): {dask_row['rate']:.2f} cases/s, "
                     f"{dask_row['rate'] / r2w['rate']:.2f}x the local pool's; its scheduler, "
                     f"nannies and workers cost {1e3 * extra:.0f} ms more CPU per case, "
                     "worth it for the machines of a cluster, not on one.")
    c, p, nb = report["cold"], report["primitives"], report["neighbour"]
    m = report["count"]
    expl = ", ".join(f"{100 * e:.1f}" for e in prim.explained)
    lines += [
        "",
        f"**Motion primitives** (`poe primitives`, K = {prim.k}: {expl} % of the variance of "
        f"the control points about the start-goal line; weights a degree-{prim.poly} "
        f"polynomial of payload and duration fitted on {len(train)} cases). The {m} held-out "
        "cases, solved three ways:",
        "",
        "| start | mean (median) iterations | fewer than cold | converged | same optimum as "
        "cold |",
        "|---|---:|---:|---:|---:|",
        f"| straight line (cold) | {c['mean_iterations']:.1f} ({c['median_iterations']:.0f}) "
        f"| | {c['converged']}/{m} | |",
        f"| primitive blend | {p['mean_iterations']:.1f} ({p['median_iterations']:.0f}) | "
        f"{100 * p['cut']:.0f} % | {p['converged']}/{m} | {p['same_cost']}/{m} |",
        f"| nearest training case | {nb['mean_iterations']:.1f} "
        f"({nb['median_iterations']:.0f}) | {100 * nb['cut']:.0f} % | {nb['converged']}/{m} | "
        f"{nb['same_cost']}/{m} |",
    ]
    body = "\n".join(lines) + "\n"
    print(body)
    if args.out is not None:
        args.out.write_text(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
