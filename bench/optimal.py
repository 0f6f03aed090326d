#!/usr/bin/env python3
"""What refinement and multi-start buy: shipped problems solved as shipped
(their fixed control points, the straight line), with control_points =
"auto" (refinement by knot insertion to [trajectory] refine's defaults),
and with "auto" and [solver] starts = STARTS (seed 0, two workers): the
effort, the levels' control points, the last level's change of the cost
(converged: within tol), the wall and CPU time (this process and its
workers), the worst dense-grid violation of the limits
(Result.dense_violation; 0: within them) and the gap to the problem's
anchor (data/anchors.json: the best optimum found without poe).

    python3 -m bench.optimal [--starts N] [--out FILE] [NAME ...]

Writes the bench/RESULTS.md section "Optimal motions: refinement and
starts" (`make -C bench optimal`). Needs the poe package
(tests/python/run.sh --build-only).
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import resource
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence


import poe
from poe._schema import REFINE, read_toml

from .machine import cpu_name

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "data" / "problems"
NAMES = ("weightlifter", "planar2r_swing", "planar3r_swing", "planar5r_swing", "panda_move")
ANCHORS = ROOT / "data" / "anchors.json"


def anchors() -> Dict[str, float]:
    """The best effort known without poe, by problem (bench/anchors)."""
    if not ANCHORS.exists():
        return {}
    return {p["problem"]: float(p["best"]["effort"])
            for p in json.loads(ANCHORS.read_text())["problems"] if p.get("best")}


def cpu() -> float:
    """CPU seconds of this process and of its finished workers."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                 resource.getrusage(resource.RUSAGE_CHILDREN)))


def solve(name: str, auto: bool, starts: int) -> Dict[str, Any]:
    spec, _ = read_toml(PROBLEMS / f"{name}.toml")
    spec = copy.deepcopy(spec)
    if auto:
        spec["trajectory"]["control_points"] = "auto"
    spec.setdefault("solver", {}).update(starts=starts, seed=0, workers=2)
    wall, used = time.perf_counter(), cpu()
    r = poe.Problem.from_dict(spec, PROBLEMS, f"{name}.toml").solve()
    return {"result": r, "wall": time.perf_counter() - wall, "cpu": cpu() - used,
            "load": os.getloadavg()[0]}


def rows(names: Sequence[str], starts: int) -> List[str]:
    out = ["| problem | solve | effort J | anchor gap | control points | last change | "
           "wall [s] | CPU [s] | load | worst limit |",
           "|---|---|---:|---:|---|---:|---:|---:|---:|---:|"]
    best = anchors()
    for name in names:
        for label, auto, n in (("as shipped", False, 1), ('"auto"', True, 1),
                               (f'"auto", {starts} starts', True, starts)):
            got = solve(name, auto, n)
            r = got["result"]
            L = r.levels
            worst = max(r.dense_violation.values(), default=0.0)
            points = " → ".join(str(m) for m in L["control_points"])
            change = "—" if L.size < 2 else \
                f"{100 * abs(L['cost'][-1] - L['cost'][-2]) / L['cost'][-2]:.2f} %" + \
                (" ✓" if r.converged else "")
            gap = f"{100 * (r.effort / best[name] - 1):+.1f} %" if name in best else "—"
            out.append(f"| {name} | {label} | {r.effort:.6g} | {gap} | {points} | {change} | "
                       f"{got['wall']:.1f} | {got['cpu']:.1f} | {got['load']:.1f} | "
                       f"{worst:.1e} |")
            print(out[-1], file=sys.stderr, flush=True)
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m bench.optimal", description=__doc__.split(
        "\n\n")[0])
    p.add_argument("names", nargs="*", metavar="NAME",
                   help=f"problems of data/problems (default: {' '.join(NAMES)})")
    p.add_argument("--starts", type=int, default=16, help="starts of the multi-start rows")
    p.add_argument("--out", type=Path, help="write the RESULTS.md section body here")
    args = p.parse_args(argv)
    best = anchors()
    table = rows(args.names or NAMES, args.starts)
    body = "\n".join([
        f"`make -C bench optimal` on {cpu_name()}, {os.cpu_count()} cores shared with other "
        "jobs (load: the 1-minute load average after the solve; wall times inflate with it, "
        "CPU times much less).", "",
        "Each problem solved as shipped, with `control_points = \"auto\"` (refinement by knot "
        f"insertion, `refine = {{ tol = {REFINE['tol']}, max_points = {REFINE['max_points']} }}`)"
        f", and with \"auto\" and {args.starts} starts (seed 0, two workers). Effort J: poe's; "
        "anchor gap: above (+) or below (−) the best optimum found without poe "
        f"(`data/anchors.json`: {', '.join(f'{k} {v:.4g}' for k, v in best.items())}); last "
        "change: of the cost from the level before (✓: within tol, converged); CPU: this "
        "process and its workers; worst limit: the largest of `Result.dense_violation` "
        "(relative to the limit, on a 2 kHz grid).", "", *table, ""])
    if args.out:
        args.out.write_text(body)
    print(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
