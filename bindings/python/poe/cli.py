"""The `poe` command line: one subcommand per task.

    poe export-c MODEL.urdf -o model.c [--name NAME] [--gravity GX GY GZ]
    poe solve PROBLEM.toml -o RESULT.npz [--rate HZ] [--quiet]

Each subcommand is a function that adds its parser (`_add_<name>`) and one
that runs it; add new ones to COMMANDS. Errors in the input (a bad URDF, a
bad argument) print "poe <command>: error: ..." and exit with status 1.
"""
from __future__ import annotations

import argparse
import re
import sys
from typing import Callable, Dict, Optional, Sequence, Tuple

from ._errors import ModelError
from ._export import c_identifier
from ._model import Model

Runner = Callable[[argparse.Namespace], int]


def _default_name(model: Model) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", model.name) or "robot"
    if name[0].isdigit():
        name = "_" + name
    try:
        return c_identifier(name)
    except ValueError:
        return name + "_model"


def _run_export_c(args: argparse.Namespace) -> int:
    model = Model.from_urdf(args.urdf)
    if args.gravity is not None:
        model.gravity = args.gravity
    text = model.export_c(args.name or _default_name(model))
    if args.output == "-":
        sys.stdout.write(text)
    else:
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text)
    return 0


def _add_export_c(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> Runner:
    p = sub.add_parser(
        "export-c", help="write a URDF model as C source (static const poe_model)",
        description="Load MODEL.urdf and write it as C99 source declaring "
                    "`static const poe_model NAME`, exact for a double build of the C core.")
    p.add_argument("urdf", metavar="MODEL.urdf", help="URDF file")
    p.add_argument("-o", "--output", default="-", help="output file (default: standard output)")
    p.add_argument("--name", help="C name of the model (default: the URDF robot name)")
    p.add_argument("--gravity", nargs=3, type=float, metavar=("GX", "GY", "GZ"),
                   help="gravity in the base frame [m/s^2] (default: 0 0 -9.81)")
    return _run_export_c


def _run_solve(args: argparse.Namespace) -> int:
    from ._problem import Problem

    problem = Problem.from_toml(args.problem)
    out = sys.stdout

    def progress(it: int, cost: float, violation: float) -> None:
        if not args.quiet:
            out.write(f"  iter {it:4d}   cost {cost:14.6e}   violation {violation:9.2e}\n")
            out.flush()

    if not args.quiet:
        out.write(f"poe solve {args.problem}: {problem.model.nq} joints "
                  f"({', '.join(problem.model.joint_names)})\n")
    result = problem.solve(progress=progress, rate=args.rate)
    result.save(args.output)
    out.write(f"{result.status} after {result.iterations} iterations in "
              f"{result.solve_time:.3f} s\n"
              f"  cost {result.initial_cost:.6g} -> {result.cost:.6g}"
              f"   (effort {result.initial_effort:.6g} -> {result.effort:.6g})\n"
              f"  duration {result.duration:.4g} s   payload {result.payload:.4g} kg"
              f"   max constraint violation {result.violation:.2e}\n"
              f"  wrote {args.output} ({result.t.size} samples at {args.rate:g} Hz)\n")
    return 0 if result.success else 3


def _add_solve(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> Runner:
    p = sub.add_parser(
        "solve", help="solve an optimal-motion problem (TOML) with Ipopt",
        description="Solve PROBLEM.toml (docs/problems.md), print the progress and a "
                    "summary, and write the sampled motion to RESULT.npz. Exit status 3 if "
                    "the solver did not converge (the result is written anyway).")
    p.add_argument("problem", metavar="PROBLEM.toml", help="problem file")
    p.add_argument("-o", "--output", required=True, help="result file (.npz)")
    p.add_argument("--rate", type=float, default=200.0, help="sampling rate [Hz] (default 200; "
                   "at least 200 samples)")
    p.add_argument("--quiet", action="store_true", help="no per-iteration progress")
    return _run_solve


COMMANDS: Tuple[Callable[..., Runner], ...] = (_add_export_c, _add_solve)


def parser() -> Tuple[argparse.ArgumentParser, Dict[str, Runner]]:
    """The argument parser and the runner of each subcommand."""
    ap = argparse.ArgumentParser(
        prog="poe", description="poe: robot dynamics in the product-of-exponentials form")
    sub = ap.add_subparsers(dest="command", title="commands", metavar="COMMAND")
    runners: Dict[str, Runner] = {}
    for add in COMMANDS:
        runner = add(sub)
        runners[list(sub.choices)[-1]] = runner
    return ap, runners


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the `poe` console script; returns the exit status."""
    ap, runners = parser()
    args = ap.parse_args(argv)
    if args.command is None:
        ap.print_help(sys.stderr)
        return 2
    try:
        return runners[args.command](args)
    except (ModelError, ValueError, OSError, RuntimeError) as e:
        print(f"poe {args.command}: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
