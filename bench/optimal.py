#!/usr/bin/env python3
"""What refinement and multi-start buy: shipped problems solved as shipped
(their fixed control points, the straight line), with control_points =
"auto" (refinement by knot insertion to [trajectory] refine's defaults),
and with "auto" and [solver] starts = STARTS (seed 0, two workers): the
cost, effort, the levels' control points, whether converged, the wall
time, the worst dense-grid violation of the limits
(Result.dense_violation; 0: within them) and the gap to the problem's
anchor (data/anchors.json: the best optimum found without poe), where
there is one.

    python3 -m bench.optimal [--starts N] [NAME ...]

Prints the Markdown table of docs/problems.md ("Refinement and starts").
Needs the poe package (tests/python/run.sh --build-only).
"""
from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

import poe
from poe._schema import read_toml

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


def solve(name: str, auto: bool, starts: int) -> Dict[str, Any]:
    spec, _ = read_toml(PROBLEMS / f"{name}.toml")
    spec = copy.deepcopy(spec)
    if auto:
        spec["trajectory"]["control_points"] = "auto"
    spec.setdefault("solver", {}).update(starts=starts, seed=0, workers=2)
    wall = time.perf_counter()
    r = poe.Problem.from_dict(spec, PROBLEMS, f"{name}.toml").solve()
    return {"result": r, "wall": time.perf_counter() - wall}


def rows(names: Sequence[str], starts: int) -> List[str]:
    out = ["| problem | solve | cost | effort J | control points | converged | wall [s] | "
           "worst limit | anchor |",
           "|---|---|---|---|---|---|---|---|---|"]
    best = anchors()
    for name in names:
        for label, auto, n in (("as shipped", False, 1), ('"auto"', True, 1),
                               (f'"auto", {starts} starts', True, starts)):
            got = solve(name, auto, n)
            r = got["result"]
            worst = max(r.dense_violation.values(), default=0.0)
            points = " → ".join(str(m) for m in r.levels["control_points"])
            gap = f"{100 * (r.effort / best[name] - 1):+.1f} % of {best[name]:.6g}" \
                if name in best else "—"
            out.append(f"| {name} | {label} | {r.cost:.6g} | {r.effort:.6g} | {points} | "
                       f"{'yes' if r.converged else '—'} | {got['wall']:.1f} | {worst:.1e} | "
                       f"{gap} |")
            print(out[-1], file=sys.stderr, flush=True)
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m bench.optimal", description=__doc__.split(
        "\n\n")[0])
    p.add_argument("names", nargs="*", metavar="NAME",
                   help=f"problems of data/problems (default: {' '.join(NAMES)})")
    p.add_argument("--starts", type=int, default=16, help="starts of the multi-start rows")
    args = p.parse_args(argv)
    print("\n".join(rows(args.names or NAMES, args.starts)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
