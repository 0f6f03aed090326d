#!/usr/bin/env python3
"""The paper's examples at full size: every problem file
of data/problems solved, with its solve time, iterations, effort before and
after, payload and duration, and the open-loop replay check of
Problem.playback.verify (RK4, the planned torques, zero passive torque; for
unstable motions the replay restarted every e-folding time as well).

    python3 -m bench.examples [--runs 3] [--out BODY.md] [NAME ...]

Wall time: the median of --runs solves (1 for problems over 5 s). --out
writes the RESULTS.md section body (bench/Makefile hands it to results.py).
Needs the poe package (built by `make -C bench examples`).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import List, Optional

import numpy as np

import poe

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "data" / "problems"

#: The rising camel before [[loop]], for comparison: `[closed_chain]`, removed since, can no
#: longer be run (its row of `make bench` on 2026-12-12).
CLOSED_CHAIN_CAMEL = (
    "The rising camel before `[[loop]]`, as `[closed_chain]` (the object's path a cubic "
    "B-spline of 10 control points, the joints by closed-form inverse kinematics; removed "
    "since, its row of 2026-12-12): Solve_Succeeded, 92 iterations, 0.32 s, "
    "cost 3.547e4 → 1.827e4. Through `[[loop]]` (the rising_camel row: every joint a B-spline of "
    "40 control points, the loop as rows) the optimum is lower and the solve far longer.")


def row(name: str, runs: int) -> str:
    problem = poe.Problem.from_toml(PROBLEMS / f"{name}.toml")
    times, result = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        result = problem.solve()
        times.append(time.perf_counter() - t0)
        if times[-1] > 5:
            break
    assert result is not None
    effort = f"{result.initial_effort:.3g} → {result.effort:.3g}"
    step = 6.25e-5 if name.startswith("weightlifter") else 1e-3
    check = problem.playback.verify(result, dt=step)
    worst = int(np.argmax(check["max_deviation"]))
    replay = (f"{check['max_deviation'][worst]:.2g} ({check['joint_names'][worst]}, "
              f"step {step:g} s)")
    if check["interval"] < result.duration:  # unstable over T: the restarted replay too
        replay += (f"; e^({check['growth_rate']:.3g} t), every {check['interval']:.2g} s: "
                   f"{check['interval_deviation'].max():.2g}")
    return (f"| {name} | {problem.model.nq} | {result.status} | {result.iterations} | "
            f"{statistics.median(times):.3g} | {len(times)} | "
            f"{result.initial_cost:.4g} → {result.cost:.4g} | {effort} | "
            f"{result.payload:.4g} | {result.duration:.4g} | {replay} |")


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="problems (default: all of data/problems)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    names = args.names or sorted(p.stem for p in PROBLEMS.glob("*.toml"))
    lines = ["Every problem file of `data/problems` solved at full size by `bench/examples.py` "
             "(`poe.Problem.solve`, Ipopt, exact gradients). Wall time: median of "
             "the runs (one run above 5 s). Replay: the largest deviation of an open-loop "
             "forward simulation of the planned torques (RK4 and ABA, passive joints "
             "unactuated; with `[[loop]]`s the constrained forward dynamics) from the plan, "
             "`Problem.playback.verify`; for a motion unstable over its duration, the growth "
             "e^(rate t) of its errors (the dynamics linearized along the plan) and the "
             "largest deviation of the replay restarted from the plan every e-folding time. "
             "The weightlifters end balancing 40 kg overhead: the small step keeps the "
             "fixed-start lift (T = 1.5 s) within millimetres, but over the free-start lift's "
             "2.8 s any error grows past recovery, which says the plan needs feedback, not "
             "that it is wrong; so do the camel's and the two arms' 3.6 rad "
             "(docs/closed_chains.md). The Puma's payload problems trade effort for payload "
             "(cost = effort - w payload), so their effort may rise.",
             "",
             "| problem | joints | status | iterations | wall [s] | runs | cost | "
             "effort J [N² m² s] | payload [kg] | T [s] | replay: max deviation [rad or m] |",
             "|---|---:|---|---:|---:|---:|---|---|---:|---:|---|"]
    for name in names:
        print(f"bench: {name}", file=sys.stderr, flush=True)
        lines.append(row(name, args.runs))
    lines += ["", CLOSED_CHAIN_CAMEL]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
