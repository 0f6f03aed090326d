"""`poe sweep` and `poe primitives`, added to poe.cli's COMMANDS.

    poe sweep SWEEP.toml -o DATASET/ [--workers N | --scheduler ADDRESS] [--no-warm-start]
              [--retry-failed] [--quiet]
    poe primitives DATASET/ -k K [-o FILE.npz] [--holdout F] [--seed S] [--evaluate N]
"""
from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import Any, Callable, Dict

from .dataset import load
from .primitives import evaluate, fit, write_report
from .sweep import Sweep, run_sweep

Runner = Callable[[argparse.Namespace], int]
SubParsers = "argparse._SubParsersAction[argparse.ArgumentParser]"


def _params(params: Dict[str, Any]) -> str:
    return "  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                     for k, v in params.items())


def _run_sweep(args: argparse.Namespace) -> int:
    sweep = Sweep.from_toml(args.sweep)
    out = sys.stdout
    if args.workers is not None and args.scheduler is not None:
        raise ValueError("--workers is for the local pool; a --scheduler has its own workers")
    where = f"the Dask scheduler {args.scheduler}" if args.scheduler else \
        f"{args.workers or 'all'} local worker processes"
    out.write(f"poe sweep {args.sweep}: {len(sweep.cases)} cases over "
              f"{', '.join(sweep.keys) or 'no axis'}, on {where}, into {args.output}/\n")
    out.flush()

    def progress(row: Dict[str, Any], done: int, total: int) -> None:
        if args.quiet:
            return
        warm = f"warm from case {row['warm_case']}" if row["warm_start"] == "neighbour" else \
            f"start: {row['warm_start']}"
        what = f"{row['iterations']:4d} it  {row['solve_time']:6.3f} s" \
            if row["iterations"] is not None else row["error"]
        out.write(f"  [{done:{len(str(total))}d}/{total}] case {row['case']:<5d} "
                  f"{_params(row['params'])}   {row['status']}  {what}   {warm}\n")
        out.flush()

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, stop)
    try:
        s = run_sweep(sweep, args.output, workers=args.workers, scheduler=args.scheduler,
                      warm_start=False if args.no_warm_start else None,
                      retry_failed=args.retry_failed, progress=progress)
    finally:
        signal.signal(signal.SIGTERM, old)
    mean = f", mean {sum(s.iterations) / len(s.iterations):.1f} iterations" \
        if s.iterations else ""
    out.write(f"{'interrupted: ' if s.interrupted else ''}solved {s.solved} cases in "
              f"{s.wall_time:.1f} s ({s.rate:.2f} cases/s): {s.converged} converged, "
              f"{s.failed} not{mean}; {s.skipped} were done before, "
              f"{s.cases - s.skipped - s.solved} to go\n"
              f"  wrote {s.table}\n")
    if s.interrupted:
        out.write("  run the same command again to go on\n")
        return 130
    return 0 if s.failed == 0 and all_converged(args.output) else 3


def all_converged(path: str) -> bool:
    return bool(load(path).success.all())


def add_sweep(sub: Any) -> Runner:
    p = sub.add_parser(
        "sweep", help="solve a problem over parameter grids and samples, in parallel",
        description="Solve every case of SWEEP.toml (a base problem and parameter axes; "
                    "docs/sweeps.md) in parallel, each warm started from its nearest "
                    "solved neighbour, into the data set directory DATASET (one row per "
                    "case in DATASET/dataset.parquet, the motions in DATASET/cases/). An "
                    "interrupted sweep goes on where it stopped when run again. Exit "
                    "status 0 if every case converged, 3 if some did not (recorded with "
                    "their status), 130 if interrupted, 1 for a bad sweep file.")
    p.add_argument("sweep", metavar="SWEEP.toml", help="sweep file")
    p.add_argument("-o", "--output", required=True, metavar="DATASET",
                   help="data set directory (created; an existing one of the same sweep is "
                        "resumed)")
    p.add_argument("--workers", type=int, help="local worker processes (default: the CPUs)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the Dask cluster of this scheduler (dask.distributed), e.g. "
                        "tcp://10.0.0.1:8786")
    p.add_argument("--no-warm-start", action="store_true",
                   help="every case from the straight line (overrides [sweep] warm_start)")
    p.add_argument("--retry-failed", action="store_true",
                   help="solve failed and non-converged cases of the data set again")
    p.add_argument("--quiet", action="store_true", help="no line per case")
    return _run_sweep


def _run_primitives(args: argparse.Namespace) -> int:
    out = sys.stdout
    prim, train, held = fit(args.dataset, args.k, args.holdout, args.seed)
    path = Path(args.output or Path(args.dataset) / "primitives.npz")
    prim.save(path)
    out.write(f"poe primitives {args.dataset}: {prim.k} components of {prim.shape[0]} x "
              f"{prim.shape[1]} control points from {len(train)} converged cases "
              f"({len(held)} held out); weights fitted on {', '.join(prim.keys) or 'nothing'} "
              f"(polynomial degree {prim.poly})\n")
    total = 0.0
    for i, e in enumerate(prim.explained):
        total += float(e)
        out.write(f"  component {i + 1}: {100 * e:5.1f} % of the variance "
                  f"(cumulative {100 * total:5.1f} %)\n")
    out.write(f"  wrote {path}\n")
    report = None
    if args.evaluate and held:
        out.write("held-out cases, iterations from: the straight line / the primitive blend / "
                  "the nearest training case\n")

        def show(row: Dict[str, Any]) -> None:
            out.write(f"  case {row['case']:<5d} {_params(row['params'])}   "
                      f"{row['cold']['iterations']:4d} / {row['primitives']['iterations']:4d} / "
                      f"{row['neighbour']['iterations']:4d}\n")
            out.flush()

        report = evaluate(args.dataset, path, held, train, args.evaluate, show)
        for name, label in (("primitives", "primitive blend"), ("neighbour", "nearest case")):
            r = report[name]
            out.write(f"  {label}: mean {r['mean_iterations']:.1f} iterations vs "
                      f"{report['cold']['mean_iterations']:.1f} cold: "
                      f"{100 * r['cut']:.0f} % fewer; converged {r['converged']}/"
                      f"{report['count']}, same cost as cold {r['same_cost']}/{report['count']}\n")
    write_report(prim, report, path.with_suffix(".json"))
    out.write(f"  wrote {path.with_suffix('.json')}\n")
    return 0


def add_primitives(sub: Any) -> Runner:
    p = sub.add_parser(
        "primitives", help="principal components of a sweep's optimized motions",
        description="Fit K motion primitives (principal components of the optimized control "
                    "points, relative to the start-to-goal line) to the converged cases of a "
                    "sweep data set, write them (an .npz for [initial] primitives in a "
                    "problem file; docs/sweeps.md), and measure on held-out cases how many "
                    "iterations a start from their blend saves.")
    p.add_argument("dataset", metavar="DATASET", help="data set directory of poe sweep")
    p.add_argument("-k", type=int, required=True, help="number of components")
    p.add_argument("-o", "--output", metavar="FILE.npz",
                   help="primitives file (default DATASET/primitives.npz; the report goes "
                        "beside it as .json)")
    p.add_argument("--holdout", type=float, default=0.2,
                   help="fraction of the converged cases held out of the fit (default 0.2)")
    p.add_argument("--seed", type=int, default=0, help="seed of the held-out choice")
    p.add_argument("--evaluate", type=int, default=20, metavar="N",
                   help="held-out cases to solve cold, from the blend and from the nearest "
                        "training case (default 20; 0: none)")
    return _run_primitives
