#!/usr/bin/env python3
"""Reference optima ("anchors") of minimum-effort problems, found without poe.

For each problem of PLANS (data/problems/NAME.toml), the least effort
J = integral of 1/2 sum_j (w_j tau_j)^2 dt that independent methods reach:

  collocation  direct transcription with Hermite-Simpson defects and the
               effort by Gauss-Legendre on each interval, CasADi + Ipopt with
               the exact Hessian (collocation.py), multi-start: the straight line
               and seeded draws (time-warped lines, paths through via-points
               within the joint limits) on a coarse grid, then the best
               distinct optima re-solved on a fine grid from their coarse
               motions; the best of those is the anchor;
  crocoddyl    (the Panda) box-FDDP, 100 knots, torque bounds, joint and
               velocity limits as quadratic barriers (croc.py, run in
               Crocoddyl's own venv: --croc-python).

Every anchor's motion is checked by Pinocchio (verify.py): its effort
recomputed by pin.rnea on a 2 kHz grid, its limits on the same grid. Beside
them, today's poe solve of the problem (the straight-line start) with the
file's control points and 10, 20 and 30, checked the same way: the gap
a multi-start and a refined spline are to close.

    python3 bench/anchors/run.py [--json data/anchors.json] [--out BODY.md]
        [--croc-python PYTHON] [--workers 2] [--only NAME ...] [--quick] [--table]

`make -C bench anchors` runs it (and builds Crocoddyl's venv when missing).
Needs casadi, pin and the poe package on PYTHONPATH.
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # before numpy: the workers share two cores

import argparse  # noqa: E402
import copy  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import multiprocessing  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Dict, List, Optional, Sequence, Tuple  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # bench/: machine.py
from machine import cpu_name  # noqa: E402
from task import ROOT, Task  # noqa: E402
import collocation as co  # noqa: E402
import verify  # noqa: E402

COMMAND = "make -C bench anchors"
POE_POINTS = (10, 20, 30)
SAME = 1e-4   # two optima are the same when their costs agree to this, relative
TIGHT = 1e-4  # the fine solutions' velocity and torque limits hold to this on the dense grid
BACKOFF = 3   # ... tightening them at most this often


@dataclass
class Plan:
    coarse: int        # collocation intervals of the multi-start
    fine: int          # ... of the re-solve
    starts: int        # initial guesses: the straight line and starts - 1 seeded draws
    refine: int        # distinct coarse optima re-solved on the fine grid
    croc: bool = False


PLANS = {
    "planar2r_swing": Plan(30, 100, 48, 3),
    "planar3r_swing": Plan(30, 100, 64, 3),
    "planar5r_swing": Plan(30, 80, 32, 3),
    "weightlifter": Plan(30, 100, 16, 2),
    "panda_move": Plan(24, 64, 8, 1, croc=True),
}
QUICK = {"planar2r_swing": Plan(20, 40, 4, 1), "panda_move": Plan(10, 20, 2, 1, croc=True)}


def problem_path(name: str) -> Path:
    return ROOT / "data" / "problems" / f"{name}.toml"


# ------------------------------------------------------- collocation workers

_worker: Dict[str, Any] = {}


def _build(name: str, N: int) -> None:
    """Pool initializer: each worker builds the NLP once."""
    task = Task.from_toml(problem_path(name))
    _worker["c"], _worker["checker"] = co.Collocation(task, N), verify.Checker(task)


def _from_guess(seed: Optional[int]) -> Dict[str, Any]:
    c = _worker["c"]
    s = c.solve(c.guess(co.initial_path(c.task, seed)))
    s["seed"] = seed
    return s


def _from_coarse(item: Tuple[Dict[str, Any], int]) -> Dict[str, Any]:
    coarse, N = item
    c = _worker["c"]
    n = c.task.n
    X = coarse["x"].reshape(2 * N + 1, 3 * n)
    f = co.motion(np.linspace(0, c.task.T, 2 * N + 1), X[0, :n], X[0, n:2 * n], X[:, 2 * n:])
    s = c.solve(c.from_motion(f))
    s["seed"], s["coarse_J"] = coarse["seed"], coarse["J"]
    # the limits hold at the rows' times; where the dense grid still finds
    # them exceeded (a torque leaving its limit has a corner the piecewise
    # quadratic acceleration rounds off), tighten them there and re-solve
    factors = {"velocity": np.ones(n), "torque": np.ones(n)}
    tg = verify.grid(c.task)
    for _ in range(BACKOFF):
        s["check"] = _worker["checker"].check([(tg, *c.motion(s)(tg))])
        over = s["check"]["joints"]
        if max(over["velocity"].max(), over["torque"].max()) <= TIGHT:
            break
        for k in factors:
            factors[k] *= 1 - 1.5 * over[k]
        c.tighten(factors["velocity"], factors["torque"])
        s = dict(c.solve(s["x"]), seed=s["seed"], coarse_J=s["coarse_J"])
    else:
        s["check"] = _worker["checker"].check([(tg, *c.motion(s)(tg))])
    s["check"].pop("joints")
    s["tightened"] = {k: float(1 - v.min()) for k, v in factors.items()}
    return s


def pool(name: str, N: int, workers: int) -> Any:
    return multiprocessing.get_context("fork").Pool(workers, _build, (name, N))


def distinct(solutions: List[Dict[str, Any]], count: int) -> List[Dict[str, Any]]:
    """The `count` lowest converged optima whose costs differ by more than SAME."""
    out: List[Dict[str, Any]] = []
    for s in sorted((s for s in solutions if s["success"]), key=lambda s: s["J"]):
        if all(abs(s["J"] - o["J"]) > SAME * o["J"] for o in out):
            out.append(s)
    return out[:count]


def collocation_anchor(task: Task, plan: Plan, workers: int) -> Dict[str, Any]:
    t0 = time.perf_counter()
    with pool(task.name, plan.coarse, workers) as p:
        starts = p.map(_from_guess, [None] + list(range(plan.starts - 1)))
    t1 = time.perf_counter()
    best = distinct(starts, plan.refine)
    _build(task.name, plan.fine)  # in this process: one build for the few re-solves
    fine = [_from_coarse((s, plan.coarse)) for s in best]
    t2 = time.perf_counter()
    ok = [s for s in fine if s["success"]]
    win = min(ok or fine, key=lambda s: s["check"]["effort"])
    converged = [s["J"] for s in starts if s["success"]]
    return {
        "method": "collocation",
        "settings": {"scheme": "Hermite-Simpson defects, Gauss-Legendre effort",
                     "hessian": "exact", "coarse_intervals": plan.coarse,
                     "fine_intervals": plan.fine, "starts": plan.starts, "refined": len(best)},
        "effort": win["check"]["effort"], "effort_method": win["J"],
        "coarse_effort": win["coarse_J"], "seed": win["seed"], "status": win["status"],
        "iterations": win["iterations"], "wall": t2 - t0, "wall_starts": t1 - t0,
        "wall_refine": t2 - t1, "violation": limits(win["check"]),
        "tightened": win["tightened"],
        "within_limits": not verify.violates(win["check"]),
        "starts": {"converged": len(converged), "distinct": len(distinct(starts, len(starts))),
                   "best": min(converged, default=None),
                   "line": starts[0]["J"] if starts[0]["success"] else None,
                   "median": float(np.median(converged)) if converged else None,
                   "worst": max(converged, default=None)},
        "refined": [{"seed": s["seed"], "coarse": s["coarse_J"], "fine": s["J"],
                     "checked": s["check"]["effort"], "status": s["status"],
                     "tightened": s["tightened"]} for s in fine],
    }


def limits(check: Dict[str, float]) -> Dict[str, float]:
    return {k: check[k] for k in verify.KINDS if k in check}


# ------------------------------------------------------------------ Crocoddyl


def crocoddyl_anchor(task: Task, croc_python: str, checker: verify.Checker) -> Dict[str, Any]:
    free = task.free
    finite = lambda v: [float(x) if np.isfinite(x) else 1e10 for x in v]  # noqa: E731
    req = {"urdf": str(task.urdf), "locked": {task.names[j]: float(task.q0[j])
                                              for j in task.locked},
           "joints": [task.names[j] for j in free], "q0": task.q0[free].tolist(),
           "q1": task.q1[free].tolist(), "T": task.T, "knots": 100,
           "weights": task.w[free].tolist(), "lower": finite(task.lower[free]),
           "upper": finite(task.upper[free]), "vmax": finite(task.vmax[free]),
           "tmax": finite(task.tmax[free]) if np.isfinite(task.tmax[free]).any() else None}
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "req.json").write_text(json.dumps(req))
        t0 = time.perf_counter()
        run = subprocess.run([croc_python, str(HERE / "croc.py"), str(Path(tmp) / "req.json"),
                              str(Path(tmp) / "res.json")], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if run.returncode != 0:
            raise RuntimeError(f"croc.py failed:\n{run.stderr}")
        res = json.loads((Path(tmp) / "res.json").read_text())
    xs, us = np.array(res["xs"]), np.array(res["us"])
    segments, gap = checker.simulate(xs, us, task.T / len(us))
    check = dict(checker.check(segments), gaps=gap)
    return {"method": "crocoddyl",
            "settings": {"solver": "SolverBoxFDDP", "knots": len(us), "integrator": "RK4",
                         "limits": "torque: box; joint, velocity: quadratic barrier"},
            "effort": check["effort"], "effort_method": res["effort"], "seed": None,
            "status": "converged" if res["converged"] else "not converged",
            "iterations": res["iterations"], "wall": wall, "wall_solver": res["time"],
            "violation": limits(check), "within_limits": not verify.violates(check),
            "aba_error": res["aba_error"], "versions": res["versions"]}


# ------------------------------------------------------------------------ poe


def poe_runs(task: Task, checker: verify.Checker) -> List[Dict[str, Any]]:
    import poe
    out = []
    m0 = int(task.spec["trajectory"]["control_points"])
    for m in [m0] + [m for m in POE_POINTS if m != m0]:
        spec = copy.deepcopy(task.spec)
        spec["trajectory"]["control_points"] = m
        problem = poe.Problem.from_dict(spec, task.path.parent, str(task.path))
        t0 = time.perf_counter()
        r = problem.solve()
        wall = time.perf_counter() - t0
        tg = verify.grid(task)
        check = checker.check([(tg, *r.spline().sample(tg))])
        out.append({"method": "poe", "settings": {"control_points": m, "file": m == m0,
                                                  "hessian": r.hessian, "start": "line"},
                    "effort": check["effort"], "effort_method": r.effort, "seed": None,
                    "status": r.status, "iterations": r.iterations, "wall": wall,
                    "violation": limits(check), "within_limits": not verify.violates(check)})
    return out


# --------------------------------------------------------------------- report


def best_anchor(entries: List[Dict[str, Any]]) -> Optional[Dict[str, Any]]:
    ok = [e for e in entries if e["method"] != "poe" and e["within_limits"]]
    return min(ok, key=lambda e: e["effort"]) if ok else None


def table(doc: Dict[str, Any]) -> str:
    problems = doc["problems"]
    lines = [
        "Reference optima of minimum-effort problems, found without poe "
        "(`bench/anchors/`, written to `data/anchors.json`), beside today's `poe solve` "
        "(straight-line start). Every effort J = ∫ ½|w τ|² dt [N² m² s] is recomputed "
        "from the motion by Pinocchio's RNEA on a 2 kHz grid (trapezoid), and the limits are "
        "checked on that grid; an entry outside its limits by more than 1e-3 (relative for "
        "velocity and torque, rad for positions and the ends) is marked ✗ and is not an "
        "anchor. Collocation (`bench/anchors/collocation.py`): Hermite-Simpson defects on "
        "N intervals, the effort of the interpolated C² motion by Gauss-Legendre, CasADi + "
        "Ipopt (exact Hessian), multi-start on the coarse grid (the straight line and seeded "
        "draws), the best distinct optima re-solved on the fine grid (limits the dense grid "
        "finds exceeded tightened and re-solved). Crocoddyl: box-FDDP, 100 knots, torque "
        "bounds, joint and velocity limits as quadratic barriers. Wall times: the whole "
        "method (all starts, 2 worker processes; poe: one solve), on a shared "
        "machine.",
        "",
        "| problem | anchor J | method | its wall [s] | collocation: coarse starts "
        "(line / best / distinct optima) | Crocoddyl J | poe J: file's m | m = 10 | 20 | 30 | "
        "gap: poe (file's m) above anchor |",
        "|---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|"]
    for p in problems:
        e = p["entries"]
        best = best_anchor(e)
        col = next(x for x in e if x["method"] == "collocation")
        croc = next((x for x in e if x["method"] == "crocoddyl"), None)
        poes = [x for x in e if x["method"] == "poe"]
        mark = lambda x: "" if x["within_limits"] else " ✗"  # noqa: E731
        st = col["starts"]
        fmt = lambda v: f"{v:.4g}" if v is not None else "failed"  # noqa: E731

        def poe_cell(m: int) -> str:
            x = next((x for x in poes if x["settings"]["control_points"] == m), None)
            if x is None:
                return "(file's)"
            bad = "" if x["status"] == "Solve_Succeeded" else f" ({x['status']})"
            return f"{x['effort']:.4g}{mark(x)}{bad}"
        file_poe = next(x for x in poes if x["settings"]["file"])
        if best is None:
            head = "| — | none within limits | — |"
            ratio = "—"
        else:
            how = best["method"] + (f", N = {best['settings']['fine_intervals']}"
                                    if best["method"] == "collocation" else "")
            head = f"| {best['effort']:.4g} | {how} | {best['wall']:.3g} |"
            ratio = f"{100 * (file_poe['effort'] / best['effort'] - 1):.0f} %"
        lines.append(
            f"| {p['problem']} {head} {st['converged']}/{col['settings']['starts']} converged: "
            f"{fmt(st['line'])} / {fmt(st['best'])} / {st['distinct']} | "
            f"{(fmt(croc['effort']) + mark(croc)) if croc else '—'} | "
            f"{file_poe['effort']:.4g}{mark(file_poe)} (m = "
            f"{file_poe['settings']['control_points']}) | "
            + " | ".join(poe_cell(m) for m in POE_POINTS) + f" | {ratio} |")
    lines += ["", "Limits of the anchors (largest violation on the 2 kHz grid; velocity and "
              "torque relative to the limit, positions and ends in rad; poe's are in "
              "`data/anchors.json`):", "",
              "| problem | method | J (method's own) | J (Pinocchio) | position | velocity | "
              "torque | ends | wall [s] |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for p in problems:
        for x in (x for x in p["entries"] if x["method"] != "poe"):
            v = x["violation"]
            lines.append(f"| {p['problem']} | {x['method']} | {x['effort_method']:.6g} | "
                         f"{x['effort']:.6g} | {v['position']:.1e} | {v['velocity']:.1e} | "
                         f"{v['torque']:.1e} | {max(v['ends'], v['end_speed']):.1e} | "
                         f"{x['wall']:.3g} |")
    lines += ["", f"From `data/anchors.json`, written on {doc['generated']} ({doc['machine']}, "
              + ", ".join(f"{k} {v}" for k, v in sorted(doc["versions"].items()))
              + f"). Regenerate: `{COMMAND}` (about 30 minutes on 2 cores; Crocoddyl's venv is "
              "built under build/venv-croc when missing); this table alone from the file: "
              "`bench/anchors/run.py --table --json data/anchors.json`."]
    return "\n".join(lines)


def versions() -> Dict[str, str]:
    import casadi
    import pinocchio
    return {"casadi": casadi.__version__, "pinocchio": pinocchio.__version__,
            "numpy": np.__version__}


def document(problems: List[Dict[str, Any]]) -> Dict[str, Any]:
    return {"description": "Reference optima (anchors) of minimum-effort problems, found "
                           "without poe, and poe's straight-line solves beside them "
                           "(bench/anchors/run.py). effort: J recomputed by Pinocchio on a "
                           "2 kHz grid; effort_method: the method's own value; generated: "
                           "when each problem was solved (UTC).",
            "command": COMMAND, "generated": datetime.date.today().isoformat(),
            "machine": cpu_name(), "versions": versions(), "problems": problems}


def write(path: Path, problems: List[Dict[str, Any]]) -> Dict[str, Any]:
    """The problems solved into the anchors of path: the others as they were."""
    kept = {p["problem"]: p for p in json.loads(path.read_text())["problems"]} \
        if path.exists() else {}
    kept.update({p["problem"]: p for p in problems})
    doc = document([kept[n] for n in PLANS if n in kept])
    path.write_text(json.dumps(doc, indent=1) + "\n")
    return doc


def emit(body: str, out: Optional[Path]) -> int:
    """The table to stdout and to out (the RESULTS.md section's body)."""
    print(body)
    if out:
        out.write_text(body + "\n")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", type=Path, help="write the anchors here (data/anchors.json)")
    ap.add_argument("--out", type=Path, help="write the RESULTS.md section body here")
    ap.add_argument("--croc-python", help="the Python of Crocoddyl's venv (none: no Crocoddyl)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", nargs="*", help="these problems only")
    ap.add_argument("--quick", action="store_true", help="a few seconds: a smoke run")
    ap.add_argument("--table", action="store_true", help="solve nothing: the table of the "
                    "anchors in --json, to --out and stdout")
    args = ap.parse_args(argv)
    if args.table:
        if not args.json:
            ap.error("--table reads the anchors of --json")
        return emit(table(json.loads(args.json.read_text())), args.out)
    plans = QUICK if args.quick else PLANS
    names = [n for n in plans if not args.only or n in args.only]
    problems = []
    for name in names:
        plan = plans[name]
        started = time.perf_counter()
        task = Task.from_toml(problem_path(name))
        checker = verify.Checker(task)
        print(f"anchors: {name} ...", file=sys.stderr, flush=True)
        entries = [collocation_anchor(task, plan, args.workers)]
        if plan.croc and args.croc_python:
            entries.append(crocoddyl_anchor(task, args.croc_python, checker))
        entries += poe_runs(task, checker)
        best = best_anchor(entries)
        problems.append({"problem": name, "file": f"data/problems/{name}.toml",
                         "generated": datetime.datetime.now(datetime.timezone.utc)
                         .isoformat(timespec="minutes"),
                         "wall": time.perf_counter() - started,
                         "best": None if best is None else
                         {"effort": best["effort"], "method": best["method"]},
                         "entries": entries})
        for e in entries:
            print(f"  {e['method']:12s} {e['effort']:12.6g} {e['wall']:8.2f} s "
                  f"{'' if e['within_limits'] else 'outside its limits'}",
                  file=sys.stderr, flush=True)
        if args.json:  # after each problem: an interrupted run keeps the finished ones
            write(args.json, problems)
    return emit(table(write(args.json, problems) if args.json else document(problems)), args.out)


if __name__ == "__main__":
    sys.exit(main())
