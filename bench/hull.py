#!/usr/bin/env python3
"""What the convex-hull velocity limits cost, against sampled ones: every
shipped problem with velocity limits solved as shipped (hull) and with
[limits] method = "sampled" at its check times, the cost, effort, duration
and payload of each, and how far each exceeds its velocity and torque
limits on a 2 kHz grid (Result.dense_violation; tests/python/test_limits.py
checks the same numbers against Pinocchio's RNEA).

    python3 -m bench.hull [NAME ...]

Prints the Markdown table of docs/problems.md ("Limits along the whole
motion"). Needs the poe package (tests/python/run.sh --build-only).
"""
from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path
from typing import List, Optional, Sequence

import poe
from poe._schema import read_toml

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "data" / "problems"
NAMES = ("puma_1dof", "puma_3dof", "puma_6dof", "humanoid_dumbbell")


def solve(name: str, method: str) -> poe.Result:
    spec, _ = read_toml(PROBLEMS / f"{name}.toml")
    spec = copy.deepcopy(spec)
    spec.setdefault("limits", {})["method"] = method
    return poe.Problem.from_dict(spec, PROBLEMS, f"{name}.toml").solve()


def rows(names: Sequence[str]) -> List[str]:
    out = ["| problem | method | rows | cost | effort J | T [s] | payload [kg] | velocity | torque |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        for method in ("hull", "sampled"):
            r = solve(name, method)
            d = r.dense_violation
            out.append(f"| {name} | {method} | {r.rows} | {r.cost:.6g} | {r.effort:.6g} | "
                       f"{r.duration:.4f} | {r.payload:.4f} | {d.get('velocity', 0):.2e} | "
                       f"{d.get('torque', 0):.2e} |")
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("names", nargs="*", default=list(NAMES), help="problems of data/problems")
    args = p.parse_args(argv)
    print("\n".join(rows(args.names)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
