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

and results.md, the table of the results, and index.html, the page of it all:
the table, and for each problem its two videos, its strip and its plots
(write_page). Run from the repository root with the built package on
PYTHONPATH (the Makefile does both):

    PYTHONPATH=build/cc-double/python python3 tools/demo.py [--out DIR] [--max-iter N] [NAME ...]

`--check` only checks that what the demo needs is installed (exit status 1
and the list of what is missing otherwise); `--quick` is the smoke test's
reduced size: the weightlifter alone, at most 15 iterations, small video.
"""
from __future__ import annotations

import argparse
import base64
import html
import importlib
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "data" / "problems"

#: The demo's problems, in order: NAME is data/problems/NAME.toml.
DEMO = ["weightlifter", "weightlifter_free_start", "puma_1dof", "puma_3dof", "puma_6dof",
        "panda_cup", "humanoid_dumbbell", "rising_camel", "fivebar_pick_place", "dual_arm_box",
        "dual_arm_payload", "diver"]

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
    rows, videos = [], []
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
        both = render.render_video([initial, motion], out / f"{name}_vs_initial.mp4",
                                   height=height, trail="")
        render.render_strip([initial, motion], out / f"{name}_strip.png", trail="",
                            height=min(360, height))
        plot_result(npz, out / f"{name}_plots.png", model=problem_urdf(path))
        _say(f"    wrote {name}.npz, {name}.mp4 ({video.frames} frames, {video.codec}), "
             f"{name}_vs_initial.mp4, {name}_strip.png, {name}_plots.png "
             f"({time.perf_counter() - t0:.1f} s)")
        rows.append((name, result))
        videos.append((video, both))
    table = results_table(rows)
    (out / "results.md").write_text(table)
    write_page(out / "index.html", rows, videos)
    _say(f"\n{table}\nwrote {out}/results.md and {out}/index.html; {len(rows)} problem(s) in "
         f"{time.perf_counter() - start:.1f} s")
    return 0


def problem_urdf(path: Path) -> Path:
    with open(path, "rb") as f:
        return path.parent / tomllib.load(f)["model"]["urdf"]


#: The results table's columns: heading, right-aligned, the cell of a Result.
COLUMNS: List[Tuple[str, bool, Callable[[Any], str]]] = [
    ("status", False, lambda r: str(r.status)),
    ("iterations", True, lambda r: str(r.iterations)),
    ("solve time [s]", True, lambda r: f"{r.solve_time:.2f}"),
    ("initial cost", True, lambda r: f"{r.initial_cost:.5g}"),
    ("final cost", True, lambda r: f"{r.cost:.5g}"),
    ("initial effort", True, lambda r: f"{r.initial_effort:.5g}"),
    ("effort", True, lambda r: f"{r.effort:.5g}"),
    ("payload [kg]", True, lambda r: f"{r.payload:.4g}"),
    ("duration [s]", True, lambda r: f"{r.duration:.4g}"),
]
NOTE = "Effort J in N² m² s; cost as in docs/problems.md."


def results_table(rows: List[Any]) -> str:
    lines = ["| problem | " + " | ".join(h for h, _, _ in COLUMNS) + " |",
             "|---|" + "|".join("---:" if right else "---" for _, right, _ in COLUMNS) + "|"]
    for name, r in rows:
        lines.append(f"| {name} | " + " | ".join(cell(r) for _, _, cell in COLUMNS) + " |")
    return "\n".join(lines) + f"\n\n{NOTE}\n"


# The page's script: what each video did when the browser loaded it, written
# into the page (its readyState and duration, or its error), which a test
# reads from the DOM that headless Chromium dumps (tests/python/test_page.py).
_PAGE_SCRIPT = """
for (const v of document.querySelectorAll("video")) {
  const out = document.getElementById(v.dataset.status);
  const show = (what) => { out.textContent = what; };
  const state = () => show("readyState " + v.readyState + " duration " + v.duration.toFixed(3));
  v.addEventListener("loadedmetadata", state);
  v.addEventListener("loadeddata", state);
  v.addEventListener("canplaythrough", state);
  v.addEventListener("error", () => show("error " + (v.error ? v.error.code : "?")));
  if (v.readyState > 0) state();
}
"""

_PAGE_STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
section { margin-top: 2em; }
video { height: 360px; max-width: 100%; border: 1px solid #ddd; }
img { max-width: 100%; border: 1px solid #ddd; }
.videos { display: flex; flex-wrap: wrap; gap: 1em; align-items: flex-start; }
.status { color: #777; font-size: 0.8em; }
"""


def _data_uri(path: Path) -> str:
    """A PNG as a data: URI, so that the page carries its pictures."""
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def write_page(path: Path, rows: List[Any], videos: List[Any]) -> None:
    """index.html: the results table, and for each problem its video, the
    comparison with its initial guess, its strip and its plots. The
    pictures are in the page (data: URIs); the videos are the .mp4 files
    beside it (a few MB of H.264 that the browser streams and seeks as
    files, where data: URIs would add a third to their size and load them
    whole): keep the folder together. No network resource."""
    out = path.parent
    head = "".join(f"<th>{html.escape(h)}</th>" for h, _, _ in COLUMNS)
    body = []
    for name, r in rows:
        cells = "".join(f'<td class="{"n" if right else ""}">{html.escape(cell(r))}</td>'
                        for _, right, cell in COLUMNS)
        body.append(f'<tr><td><a href="#{name}">{html.escape(name)}</a></td>{cells}</tr>')
    sections = []
    for (name, r), pair in zip(rows, videos):
        clips = []
        for info, what in zip(pair, ("the optimized motion", "the initial guess and the "
                                     "optimized motion")):
            file = Path(info.path).name
            sid = f"status-{file}"
            note = "" if info.codec == "H.264" else f" ({info.codec}: browsers do not play it)"
            clips.append(
                f'<figure><video src="{html.escape(file)}" controls loop muted playsinline '
                f'preload="auto" data-status="{sid}" '
                f'data-expected="{info.frames / info.fps:.3f}"></video>'
                f"<figcaption>{html.escape(what)}{html.escape(note)} "
                f'<span class="status" id="{sid}">not loaded</span></figcaption></figure>')
        pictures = "".join(
            f'<figure><img src="{_data_uri(out / f"{name}_{kind}.png")}" alt="{name} {kind}">'
            f"<figcaption>{caption}</figcaption></figure>"
            for kind, caption in (("strip", "snapshots: the initial guess (top) and the "
                                            "optimized motion"),
                                  ("plots", "joint angles, speeds, torques with their limits, "
                                            "and the cost history")))
        sections.append(f'<section id="{name}"><h2>{html.escape(name)}: '
                        f"{html.escape(str(r.status))}</h2>"
                        f'<div class="videos">{"".join(clips)}</div>{pictures}</section>')
    path.write_text(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>poe: the example problems</title><style>{_PAGE_STYLE}</style></head><body>"
        "<h1>poe: the example problems</h1>"
        f"<table><tr><th>problem</th>{head}</tr>{''.join(body)}</table>"
        f"<p>{html.escape(NOTE)}</p>{''.join(sections)}"
        f"<script>{_PAGE_SCRIPT}</script></body></html>\n")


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
