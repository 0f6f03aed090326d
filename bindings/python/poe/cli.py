"""The `poe` command line: one subcommand per task.

    poe export-c MODEL.urdf -o model.c [--name NAME] [--gravity GX GY GZ]
    poe solve PROBLEM.toml -o RESULT.npz [--rate HZ] [--max-iter N] [--quiet]
              [--verify [--verify-step DT]] [--starts N] [--seed S]
              [--workers N | --scheduler ADDRESS]
    poe export-motion RESULT.npz -o FILE [--format c|csv|json] [--name NAME] [--rate HZ]
    poe render RESULT.npz -o motion.mp4 [--strip motion.png] [--view VIEW] [--fps FPS]
               [--compare OTHER.npz|initial] [--trail [LINK]] [--model MODEL.urdf]
    poe plot RESULT.npz -o plots.png [--model MODEL.urdf]
    poe sweep SWEEP.toml -o DATASET/ [--workers N | --scheduler ADDRESS] [--no-warm-start]
    poe primitives DATASET/ -k K [-o FILE.npz] [--holdout F] [--evaluate N]

Each subcommand is a function that adds its parser (`_add_<name>`) and one
that runs it; add new ones to COMMANDS. Errors in the input (a bad URDF, a
bad argument, an output file that cannot be written) print one line "poe
<command>: error: ..." and exit with status 1, before any long work;
warnings print "poe <command>: warning: ...".
"""
from __future__ import annotations

import argparse
import math
import os
import re
import sys
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

from . import _dotted, _export_motion, _schema, _solve_report, render
from ._cli_sweep import add_primitives, add_sweep
from ._errors import ModelError
from ._export import c_identifier
from ._model import Model
from ._playback import BAUMGARTE
from ._problem import Problem
from ._result import Result
from .plot import plot_result

Runner = Callable[[argparse.Namespace], int]


def _default_name(model: Model) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", model.name) or "robot"
    if name[0].isdigit():
        name = "_" + name
    try:
        return c_identifier(name)
    except ValueError:
        return name + "_model"


def writable(path: Optional[str], option: str = "-o") -> None:
    """ValueError unless a file can be written at `path` (None and "-",
    standard output, can): its directory exists and is writable, and it is
    not a directory itself. Checked before the work that makes the file
    (render and plot check theirs: render.check_output)."""
    if path is None or path == "-":
        return
    p = Path(path)
    folder = p.parent
    if p.is_dir():
        raise ValueError(f"{option} {path}: is a directory, not a file")
    if not folder.is_dir():
        raise ValueError(f"{option} {path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ValueError(f"{option} {path}: not writable")


def _positive(kind: Callable[[str], Any], what: str,
              zero: bool = False) -> Callable[[str], Any]:
    """An argparse type: a positive (finite) `kind` (or zero)."""
    def parse(text: str) -> Any:
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what}") from None
        if not (math.isfinite(v) and (v > 0 or (zero and v == 0))):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what}")
        return v
    return parse


def _run_export_c(args: argparse.Namespace) -> int:
    writable(args.output)
    model = Model.from_urdf(args.urdf)
    if args.gravity is not None:
        model.gravity = args.gravity
    _write(args.output, model.export_c(args.name or _default_name(model)))
    return 0


def _write(path: str, text: str) -> None:
    """Writes text to the file `path` ("-": standard output)."""
    if path == "-":
        sys.stdout.write(text)
        return
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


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
    writable(args.output)
    if args.verify_step is not None and not args.verify:
        raise ValueError("--verify-step is the step of --verify: give both")
    if args.workers is not None and args.scheduler is not None:
        raise ValueError("--workers is for the local pool; a --scheduler has its own workers")
    path = Path(args.problem)
    spec, _ = _schema.read_toml(path)
    for name in ("starts", "seed"):
        if getattr(args, name) is not None:
            _dotted.set_key(spec, f"solver.{name}", getattr(args, name))
    problem = Problem.from_dict(spec, path.parent, str(path))
    step = args.verify_step or 1e-3
    out = sys.stdout

    def progress(it: int, cost: float, violation: float) -> None:
        if not args.quiet:
            out.write(f"  iter {it:4d}   cost {cost:14.6e}   violation {violation:9.2e}\n")
            out.flush()

    if not args.quiet:
        out.write(f"poe solve {args.problem}: {problem.model.nq} joints "
                  f"({', '.join(problem.model.joint_names)})\n")

    def on_start(record: Any, done: int, total: int) -> None:
        if not args.quiet:
            out.write(_solve_report.start_line(record, done, total) + "\n")
            out.flush()

    result = problem.solve(progress=progress, rate=args.rate, max_iter=args.max_iter,
                           workers=args.workers, scheduler=args.scheduler, on_start=on_start)
    result.save(args.output)
    refine, search = problem.settings.refinement, problem.settings.search
    for line in _solve_report.starts_table(result, search.seed) + _solve_report.levels_table(
            result, refine and refine.tol, refine and refine.max_points):
        out.write(line + "\n")
    out.write(f"{result.status} after {result.iterations} iterations in "
              f"{result.solve_time:.3f} s\n"
              f"  cost {result.initial_cost:.6g} -> {result.cost:.6g}"
              f"   (effort {result.initial_effort:.6g} -> {result.effort:.6g})\n"
              f"  duration {result.duration:.4g} s   payload {result.payload:.4g} kg"
              f"   max constraint violation {result.violation:.2e}\n")
    if result.dense_violation:
        table = "   ".join(f"{kind} {v:.2e}" for kind, v in result.dense_violation.items())
        refined = "" if result.refined else "; the refinement stopped at its pass limit"
        out.write(f"  limits on a 2 kHz grid, largest violation relative to the limit: {table}\n"
                  f"  {result.rows} constraint rows, {result.refine_passes} refinement "
                  f"passes{refined}\n")
    if problem.settings.loops:
        out.write(f"  loops closed to {result.loop_gap:.2e} (m or rad) on a 2 kHz grid\n")
    out.write(f"  wrote {args.output} ({result.t.size} samples at {args.rate:g} Hz)\n")
    if result.violations:
        out.write("  the constraints violated most at the last iterate:\n")
        out.writelines(f"    {v}\n" for v in result.violations)
    if args.verify:
        v = problem.playback.verify(result, step)
        out.write(f"forward simulation (RK4, {step * 1e3:g} ms, planned torques on the "
                  "actuated joints, zero on the passive ones), deviation from the plan open "
                  f"loop over T and restarted from the plan every {v['interval']:.3g} s:\n")
        for name, passive, worst, last, piece in zip(
                v["joint_names"], problem.passive, v["max_deviation"], v["final_deviation"],
                v["interval_deviation"]):
            out.write(f"  {name:>16s}{' (passive)' if passive else '          '}  max "
                      f"{worst:.3e}   at T {last:.3e}   restarted {piece:.3e}\n")
        out.write(f"  open loop, errors grow up to e^({v['growth_rate']:.3g} t) (the dynamics "
                  "linearized along the plan)\n")
        if "loop_gap" in v:
            out.write(f"  the loops (constrained dynamics, Baumgarte {BAUMGARTE:g}/s): largest "
                      f"gap {v['loop_gap']:.3e} (m or rad)\n")
    return 0 if result.success else 3


def _add_solve(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> Runner:
    p = sub.add_parser(
        "solve", help="solve an optimal-motion problem (TOML) with Ipopt",
        description="Solve PROBLEM.toml (docs/problems.md), print the progress and a "
                    "summary, and write the sampled motion to RESULT.npz. Exit status 3 if "
                    "the solver did not converge (the result is written anyway).")
    p.add_argument("problem", metavar="PROBLEM.toml", help="problem file")
    p.add_argument("-o", "--output", required=True,
                   help="result file (.npz; written exactly as named)")
    p.add_argument("--rate", type=_positive(float, "a positive number of Hz"), default=200.0,
                   help="sampling rate [Hz] (default 200; at least 200 samples)")
    p.add_argument("--max-iter", type=_positive(int, "a positive number of iterations"),
                   metavar="N",
                   help="at most N iterations (overrides [solver] max_iter)")
    p.add_argument("--quiet", action="store_true", help="no per-iteration progress")
    p.add_argument("--verify", action="store_true",
                   help="forward-simulate the planned torques (passive joints unactuated) and "
                        "print how far the simulated motion drifts from the plan")
    p.add_argument("--verify-step", type=_positive(float, "a positive step in seconds"),
                   metavar="DT", help="the RK4 step of --verify [s] (default 0.001)")
    p.add_argument("--starts", type=_positive(int, "a positive number of starts"), metavar="N",
                   help="initial guesses to solve, the best feasible kept (overrides [solver] "
                        "starts)")
    p.add_argument("--seed", type=_positive(int, "an integer >= 0", zero=True), metavar="S",
                   help="the seed of the starts' draws (overrides [solver] seed)")
    p.add_argument("--workers", type=_positive(int, "a positive number of processes"),
                   metavar="N", help="local processes solving starts (overrides [solver] "
                                     "workers)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="solve the starts on the Dask cluster of this scheduler, e.g. "
                        "tcp://host:8786 (needs dask.distributed)")
    return _run_solve


def _run_export_motion(args: argparse.Namespace) -> int:
    writable(args.output)
    if args.format == "c" and args.rate is not None:
        raise ValueError("--rate is for the samples of csv and json; --format c writes the "
                         "B-spline itself")
    result = Result.load(args.result)
    if args.format == "c":
        stem = re.sub(r"\W", "_", Path(args.output).stem).upper() if args.output != "-" else ""
        name = args.name or (stem if stem and not stem[0].isdigit() else "MOTION")
        text = _export_motion.c_header(result, name, args.result)
        what = f"{name}_P, the B-spline"
    else:
        if args.name is not None:
            raise ValueError("--name is the C prefix of --format c")
        s = _export_motion.samples(result, args.result, args.rate)
        text = _export_motion.json_text(s, result.joint_names) if args.format == "json" else \
            _export_motion.csv_text(s, result.joint_names,
                                    _export_motion.joint_types(result, args.result))
        what = f"{s['t'].size} samples"
    _write(args.output, text)
    if args.output != "-":
        print(f"wrote {args.output}: {what} of {len(result.joint_names)} joints ({args.format})")
    return 0


def _add_export_motion(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> Runner:
    p = sub.add_parser(
        "export-motion", help="write a result's motion for a controller: C header, CSV or JSON",
        description="Write the motion of RESULT.npz (from poe solve) for a controller: "
                    "--format c, a C header of its B-spline (NAME_P control points, "
                    "NAME_DEGREE, NAME_M, NAME_N, NAME_T, NAME_JOINT_NAMES) for "
                    "poe_bspline_eval; csv, its samples t, q, qd, qdd, tau per joint with a "
                    "header row of names and units; json, a ROS trajectory_msgs/"
                    "JointTrajectory (joint_names; points with positions, velocities, "
                    "accelerations, effort, time_from_start).")
    p.add_argument("result", metavar="RESULT.npz", help="result file of poe solve")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="file to write (- for standard output)")
    p.add_argument("--format", choices=_export_motion.FORMATS, default="c",
                   help="c (default), csv or json")
    p.add_argument("--name", help="prefix of the C names (default: the output file's name in "
                                  "capitals, e.g. LIFT_SPLINE for lift_spline.h)")
    p.add_argument("--rate", type=_positive(float, "a positive number of Hz"),
                   help="csv and json: sample the B-spline at t = k / HZ up to T (and T), "
                        "the torques from the result's problem file (default: the result's "
                        "own samples)")
    return _run_export_motion


def _size(text: str) -> Tuple[Optional[int], int]:
    """'WxH' or 'H' (the width then follows the motion) -> (W or None, H)."""
    try:
        if "x" in text:
            w, h = text.lower().split("x")
            return int(w), int(h)
        return None, int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected WIDTHxHEIGHT or HEIGHT in "
                                         "pixels, e.g. 960x540") from None


def _run_render(args: argparse.Namespace) -> int:
    if args.output is None and args.strip is None:
        raise ValueError("nothing to write: give -o motion.mp4, --strip motion.png, or both")
    motions = [render.load_motion(args.result)]
    if args.compare == "initial":
        problem = motions[0].problem_file()
        if problem is None:
            raise ValueError(f"--compare initial: the problem file of {args.result} "
                             f"({motions[0].problem or 'not recorded'}) is not found")
        motions.insert(0, render.initial_motion(problem))
    elif args.compare is not None:
        motions.insert(0, render.load_motion(args.compare))
    width, height = args.size
    if args.output is not None:
        info = render.render_video(motions, args.output, view=args.view, fps=args.fps,
                                   height=height, width=width, codec=args.codec,
                                   trail=args.trail, model=args.model, speed=args.speed)
        print(f"wrote {info.path}: {info.frames} frames of {info.width}x{info.height} at "
              f"{info.fps:g} fps, {info.codec}")
    if args.strip is not None:
        w, h = render.render_strip(motions, args.strip, view=args.view,
                                   snapshots=args.snapshots, trail=args.trail, model=args.model)
        print(f"wrote {args.strip}: {args.snapshots} snapshots a row, {w}x{h}")
    return 0


def _add_render(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> Runner:
    p = sub.add_parser(
        "render", help="draw a result as a stick-figure video (.mp4) and snapshot strip (.png)",
        description="Draw the motion of RESULT.npz (from poe solve) as a stick figure of its "
                    "model: links, joints, payload and held objects, the ground, the time and "
                    "the effort so far; orthographic views with the camera fitted to the "
                    "whole motion. The model is the URDF of the result's problem file unless "
                    "--model is given.")
    p.add_argument("result", metavar="RESULT.npz", help="result file of poe solve")
    p.add_argument("-o", "--output", metavar="motion.mp4", help="video to write (.mp4)")
    p.add_argument("--strip", metavar="motion.png",
                   help="also (or only) write a row of snapshots to this .png")
    p.add_argument("--snapshots", type=int, default=6, help="snapshots in the strip (default 6)")
    p.add_argument("--view", default="auto",
                   help=f"{', '.join(render.VIEWS)} (side: x-z, front: y-z, top: x-y); auto "
                        "(default): the motion's principal plane")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (default 30)")
    p.add_argument("--speed", type=float, default=1.0,
                   help="playback speed, 1 = real time (default)")
    p.add_argument("--size", type=_size, default=(None, 540), metavar="WxH",
                   help="a panel's size in pixels, or its height alone (default 540, the width "
                        "following the motion)")
    p.add_argument("--compare", metavar="OTHER.npz",
                   help="draw OTHER.npz beside RESULT.npz (OTHER on the left / on top); the "
                        "word 'initial' draws the initial guess of RESULT's problem file")
    p.add_argument("--trail", nargs="?", const="", metavar="LINK",
                   help="draw a faint trail of LINK (default: the payload's link, else the last "
                        "link, the end effector)")
    p.add_argument("--model", metavar="MODEL.urdf", help="URDF overriding the problem file's")
    p.add_argument("--codec", default="auto",
                   help="h264 (an ffmpeg with libx264, e.g. PyPI imageio-ffmpeg; browsers play "
                        "it), mp4v (OpenCV's MPEG-4 Part 2), auto (default): h264 if possible")
    return _run_render


def _run_plot(args: argparse.Namespace) -> int:
    titles = plot_result(args.result, args.output, model=args.model)
    print(f"wrote {args.output}: {', '.join(titles)}")
    return 0


def _add_plot(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> Runner:
    p = sub.add_parser(
        "plot", help="plot a result's joint angles, speeds, torques and cost history",
        description="Plot RESULT.npz: joint angles, speeds and torques over time, one panel "
                    "each, the model's velocity and torque limits dotted, and the cost "
                    "history of the solve when the result holds one.")
    p.add_argument("result", metavar="RESULT.npz", help="result file of poe solve")
    p.add_argument("-o", "--output", required=True, metavar="plots.png",
                   help="picture to write (.png, .pdf or .svg)")
    p.add_argument("--model", metavar="MODEL.urdf",
                   help="URDF for the limits, overriding the problem file's")
    return _run_plot


COMMANDS: Tuple[Callable[..., Runner], ...] = (_add_export_c, _add_solve, _add_export_motion,
                                               _add_render, _add_plot, add_sweep,
                                               add_primitives)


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
    def show(message: Any, category: Any, *rest: Any, **kw: Any) -> None:
        print(f"poe {args.command}: warning: {message}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = show
        try:
            return runners[args.command](args)
        except (ModelError, ValueError, OSError, RuntimeError) as e:
            print(f"poe {args.command}: error: {e}", file=sys.stderr)
            return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
