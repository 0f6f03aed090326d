#!/usr/bin/env python3
"""The demo of `make demo`: solve the paper's example problems and draw them.

For each problem of DEMO found in data/problems/ (missing ones are skipped:
add a name to DEMO when its problem file lands), writes to the output
folder (default out/):

    NAME.npz              the result of poe solve
    NAME.mp4              the optimized motion as a stick-figure video
    NAME_vs_initial.mp4   the initial guess and the optimized motion side by side
    NAME_strip.png        snapshots of both, one row each
    NAME_plots.png        joint angles, speeds, torques and the cost history

and results.md, the table of the results. Run from the repository root with
the built package on PYTHONPATH (the Makefile does both):

    PYTHONPATH=build/cc-double/python python3 tools/demo.py [--out DIR] [--max-iter N] [NAME ...]

`--check` only checks that what the demo needs is installed (exit status 1
and the list of what is missing otherwise); `--quick` is the smoke test's
reduced size: the weightlifter alone, at most 15 iterations, small video.
"""
from __future__ import annotations

import argparse
import importlib
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any, Dict, List, Optional

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "data" / "problems"

#: The demo's problems, in order: NAME is data/problems/NAME.toml.
DEMO = ["weightlifter", "weightlifter_free_start", "puma_1dof", "puma_3dof", "puma_6dof",
        "humanoid_dumbbell", "rising_camel", "diver"]

# What the demo needs: Python modules (pip name) and programs.
MODULES = {"numpy": "numpy", "cffi": "cffi", "setuptools": "setuptools", "cv2":
           "opencv-python-headless", "matplotlib": "matplotlib"}


def check() -> List[str]:
    """What is missing for the demo, as 'what (how to get it)' lines."""
    missing = []
    for module, pip in MODULES.items():
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append(f"Python module {module} (pip install {pip})")
    if shutil.which("cc") is None:
        missing.append("a C compiler cc (apt-get install gcc)")
    if shutil.which("pkg-config") is None or subprocess.run(
            ["pkg-config", "--exists", "ipopt"]).returncode != 0:
        missing.append("Ipopt (apt-get install pkg-config coinor-libipopt-dev liblapack-dev "
                       "libblas-dev)")
    return missing


def _say(text: str, end: str = "\n") -> None:
    sys.stdout.write(text + end)
    sys.stdout.flush()


class _Progress:
    """The solver's iterations on one line (a terminal) or every 25 (a log)."""

    def __init__(self) -> None:
        self.tty = sys.stdout.isatty()

    def __call__(self, it: int, cost: float, violation: float) -> None:
        line = f"    iteration {it:4d}   cost {cost:12.5e}   violation {violation:8.1e}"
        if self.tty:
            _say("\r" + line, end="")
        elif it % 25 == 0:
            _say(line)

    def done(self) -> None:
        if self.tty:
            _say("\r" + " " * 70 + "\r", end="")


def _problem(path: Path, max_iter: Optional[int]) -> Any:
    """The problem of `path`, recorded by its path in the repository (the
    results name it so), with at most max_iter iterations if given."""
    import poe

    with open(path, "rb") as f:
        spec: Dict[str, Any] = tomllib.load(f)
    if max_iter is not None:
        spec.setdefault("solver", {})["max_iter"] = max_iter
    return poe.Problem.from_dict(spec, path.parent, str(path.relative_to(ROOT)))


def run(names: List[str], out: Path, max_iter: Optional[int], height: int) -> int:
    from poe import render
    from poe.plot import plot_result

    out.mkdir(parents=True, exist_ok=True)
    todo = []
    for name in names:
        path = PROBLEMS / f"{name}.toml"
        if path.is_file():
            todo.append((name, path))
        else:
            _say(f"skipping {name}: {path.relative_to(ROOT)} does not exist (yet)")
    rows = []
    start = time.perf_counter()
    for k, (name, path) in enumerate(todo, 1):
        t0 = time.perf_counter()
        _say(f"[{k}/{len(todo)}] {name}: solving {path.relative_to(ROOT)}")
        problem = _problem(path, max_iter)
        progress = _Progress()
        result = problem.solve(progress=progress)
        progress.done()
        npz = out / f"{name}.npz"
        result.save(npz)
        _say(f"    {result.status} after {result.iterations} iterations in "
             f"{result.solve_time:.2f} s: cost {result.initial_cost:.5g} -> {result.cost:.5g}")
        motion = render.load_motion(npz)
        motion.problem = str(path)  # absolute: found whatever the working directory
        motion.label = f"optimized ({result.status})"
        initial = render.initial_motion(path)
        initial.label = "initial guess" + (
            "" if "initial" in problem.spec else
            " (straight line in joint space)")
        video = render.render_video([motion], out / f"{name}.mp4", height=height, trail="")
        render.render_video([initial, motion], out / f"{name}_vs_initial.mp4", height=height,
                            trail="")
        render.render_strip([initial, motion], out / f"{name}_strip.png", trail="",
                            height=min(360, height))
        plot_result(npz, out / f"{name}_plots.png", model=problem_urdf(path))
        _say(f"    wrote {name}.npz, {name}.mp4 ({video.frames} frames, {video.codec}), "
             f"{name}_vs_initial.mp4, {name}_strip.png, {name}_plots.png "
             f"({time.perf_counter() - t0:.1f} s)")
        rows.append((name, result))
    table = results_table(rows)
    (out / "results.md").write_text(table)
    _say(f"\n{table}\nwrote {out}/results.md; {len(rows)} problem(s) in "
         f"{time.perf_counter() - start:.1f} s")
    return 0


def problem_urdf(path: Path) -> Path:
    with open(path, "rb") as f:
        return path.parent / tomllib.load(f)["model"]["urdf"]


def results_table(rows: List[Any]) -> str:
    lines = ["| problem | status | iterations | solve time [s] | initial cost | final cost | "
             "initial effort | effort | payload [kg] | duration [s] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, r in rows:
        lines.append(f"| {name} | {r.status} | {r.iterations} | {r.solve_time:.2f} | "
                     f"{r.initial_cost:.5g} | {r.cost:.5g} | {r.initial_effort:.5g} | "
                     f"{r.effort:.5g} | {r.payload:.4g} | {r.duration:.4g} |")
    return "\n".join(lines) + "\n\nEffort J in N² m² s; cost as in docs/problems.md.\n"


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description="make demo: solve and draw the example problems")
    ap.add_argument("names", nargs="*", metavar="NAME",
                    help=f"problems (data/problems/NAME.toml; default: {' '.join(DEMO)})")
    ap.add_argument("--out", type=Path, default=ROOT / "out", help="output folder (default out/)")
    ap.add_argument("--max-iter", type=int, help="at most this many solver iterations")
    ap.add_argument("--height", type=int, default=540, help="video height [px] (default 540)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: the weightlifter, 15 iterations, 240 px videos")
    ap.add_argument("--check", action="store_true", help="only check what is installed")
    args = ap.parse_args(argv)
    if args.check:
        missing = check()
        for m in missing:
            _say(f"missing: {m}")
        return 1 if missing else 0
    if args.quick:
        args.names = args.names or ["weightlifter"]
        args.max_iter = args.max_iter or 15
        args.height = 240
    try:
        import poe  # noqa: F401
    except ImportError as e:
        _say(f"demo: cannot import poe ({e}): build it first (make demo does)")
        return 1
    return run(args.names or DEMO, args.out, args.max_iter, args.height)


if __name__ == "__main__":
    sys.exit(main())
