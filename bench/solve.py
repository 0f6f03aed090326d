#!/usr/bin/env python3
"""Motion optimization: poe against CasADi + Ipopt, time to solve.

For each problem file (data/problems/*.toml), the same B-spline NLP solved by:

  poe                      poe.Problem(...).solve(): libpoe's exact gradients and
                           Jacobians, Ipopt (Debian's 3.11) with [solver] hessian =
                           "auto" (Newton's, libpoe/opt/hessian.c, where it is the
                           whole Hessian of the Lagrangian; else the limited-memory
                           BFGS one), libpoe/opt/solve.c's options;
  poe, L-BFGS              where auto is Newton's: the same with hessian =
                           "limited-memory" (poe's default, the paper's method), and
                           with hessian = "gauss-newton" (Newton's without the
                           residual curvature);
  poe, finite differences  the same with [solver] gradient = "finite-difference"
                           (central differences of libpoe's cost and constraints; the
                           Hessian is then L-BFGS);
  CasADi, L-BFGS           tools/compare_casadi.py's SplineNLP: the same variables,
                           bounds, cost (Gauss-Legendre on each knot span), rows and
                           initial guess, in CasADi SX symbols with this repository's
                           own URDF reader and RNEA (not poe's); CasADi's bundled
                           Ipopt (3.14) with poe's options (tol, max_iter, L-BFGS,
                           its history rule, limited_memory_aug_solver extended);
  CasADi, exact Hessian    the same with CasADi's default, the exact Hessian of the
                           Lagrangian by automatic differentiation.

Method: pinned to one core (the bench's taskset), BLAS threads off; every solver is
built once (CasADi's build time is reported apart) and run once untimed (except
a contender timed once: CasADi's exact Hessian on the Puma problems); then the
contenders' timed runs alternate (and which goes first), and the table shows the
median wall time of solve() / the solver call. The final costs are compared with
poe's; CasADi's cost and constraints at poe's solution are compared with what poe
reports (the two formulations must be the same function). One more run of each
with timers (Ipopt's print_timing_statistics for poe, wall clock; CasADi's own)
splits the time into function evaluations and the rest (Ipopt itself).

    python3 -m bench.solve [--runs 7] [--out BODY.md] [--quick]

--out writes the RESULTS.md section body (bench/Makefile hands it to results.py).
Needs the poe package (built by `make -C bench solve`) and casadi (pip install
casadi); without casadi it says so and exits 0.
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")  # before numpy: no spinning BLAS threads on our core

import argparse  # noqa: E402
import copy  # noqa: E402
import glob  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Callable, Dict, Iterator, List, Optional, Tuple  # noqa: E402

import numpy as np  # noqa: E402

from bench.machine import cpu_name  # noqa: E402
from tools import compare_casadi as cc  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

SECTION = "Motion optimization"
TARGET_TIME = 0.1    # [s], weightlifter with poe
TARGET_RATIO = 5.0   # poe at least this much faster than CasADi at equal cost
EQUAL = 1e-6         # final costs "equal": relative difference below this
HESSIAN_NAMES = {"newton": "Newton", "gauss-newton": "Gauss-Newton", "limited-memory": "L-BFGS"}


@dataclass
class Run:
    wall: float
    cpu: float
    iterations: int
    cost: float
    status: str
    x: Optional[np.ndarray] = None


@dataclass
class Contender:
    name: str
    hessian: str
    solve: Callable[[], Run]
    build: float = 0.0
    runs: int = 0            # timed runs wanted
    times: List[float] = field(default_factory=list)
    cpus: List[float] = field(default_factory=list)  # the same runs' CPU seconds
    last: Optional[Run] = None
    split: Tuple[float, float] = (float("nan"), float("nan"))  # functions, Ipopt [s]
    note: str = ""


@contextmanager
def captured_stdout() -> Iterator[List[str]]:
    """What C code prints to file descriptor 1 inside the block."""
    out: List[str] = []
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 1)
        try:
            yield out
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
            tmp.seek(0)
            out.append(tmp.read().decode(errors="replace"))


def poe_x(nlp: "cc.SplineNLP", r: Any) -> np.ndarray:
    """poe's solution as the variables of the CasADi formulation."""
    parts = [r.control_points[nlp.r:nlp.m - nlp.r].ravel()]
    if nlp.free_T:
        parts.append([r.duration])
    if nlp.nx > (nlp.m - 2 * nlp.r) * nlp.n + nlp.free_T:
        parts.append([r.payload])
    return np.concatenate(parts)


def contenders(name: str, exact: bool,
               finite_differences: bool = True) -> Tuple[List[Contender], Dict[str, Any]]:
    import casadi as ca
    import poe
    path = ROOT / "data" / "problems" / f"{name}.toml"
    spec = tomllib.loads(path.read_text())
    out: List[Contender] = []

    def poe_solver(gradient: str, hessian: str = "auto") -> Tuple[Callable[[], Run], Any]:
        s = copy.deepcopy(spec)
        s.setdefault("solver", {})["gradient"] = gradient
        s["solver"]["hessian"] = hessian
        problem = poe.Problem.from_dict(s, path.parent, str(path))

        def go() -> Run:
            t0, c0 = time.perf_counter(), time.process_time()
            r = problem.solve()
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            go.result = r  # type: ignore[attr-defined]
            return Run(wall, cpu, r.iterations, r.cost, r.status)
        return go, s

    specs = []
    t0 = time.perf_counter()
    go, s_exact = poe_solver("exact")
    go()
    default = HESSIAN_NAMES[go.result.hessian]  # type: ignore[attr-defined]
    out.append(Contender("poe", default, go, time.perf_counter() - t0))
    specs.append(s_exact)
    if default != "L-BFGS":  # Gauss-Newton's does not converge with torque limits (3000 it.)
        torque = spec.get("limits", {}).get("torque", False)
        for h in ("limited-memory",) + (() if torque else ("gauss-newton",)):
            t0 = time.perf_counter()
            go_h, s_h = poe_solver("exact", h)
            out.append(Contender("poe", HESSIAN_NAMES[h], go_h, time.perf_counter() - t0))
            specs.append(s_h)
    if finite_differences:
        t0 = time.perf_counter()
        go_fd, s_fd = poe_solver("finite-difference")
        out.append(Contender("poe, finite differences", "L-BFGS", go_fd,
                             time.perf_counter() - t0))
        specs.append(s_fd)
    t0 = time.perf_counter()
    added = go.result.added_rows  # type: ignore[attr-defined]
    nlp = cc.SplineNLP(spec, path.parent,
                       torque_rows=[(j, s) for kind, j, s in added if kind == "torque"],
                       cartesian_rows=[(c, s) for kind, c, s in added if kind == "cartesian"])
    t_nlp = time.perf_counter() - t0
    info = {"spec": spec, "nlp": nlp, "path": path, "poe_specs": specs}
    hessians = ["limited-memory"] + (["exact"] if exact else [])
    for h in hessians:
        t0 = time.perf_counter()
        solver = nlp.make_solver(h)
        build = t_nlp + time.perf_counter() - t0

        def go_ca(solver: Any = solver) -> Run:
            c0 = time.process_time()
            r = nlp.solve(solver)
            cpu = time.process_time() - c0
            return Run(r["time"], cpu, r["iterations"], r["cost"], r["status"], r["x"])
        c = Contender("CasADi", "L-BFGS" if h == "limited-memory" else "exact", go_ca, build)
        c.solver = solver  # type: ignore[attr-defined]
        out.append(c)
    info["cost_f"] = ca.Function("cost", [nlp.x], [nlp.cost, nlp.g])
    return out, info


def split_poe(spec: Dict[str, Any], path: Path,
              wall: float) -> Tuple[Tuple[float, float], List[int]]:
    """((function evaluations [wall s] from Ipopt's timing statistics, the rest of `wall`),
    the iterations of each Ipopt run: the first solve, then each refinement pass, whose
    statistics Ipopt prints apart and which are summed). Wall clock, as CasADi's
    counters: on a shared machine Ipopt's CPU seconds can be half the wall time of the
    same evaluations."""
    import poe
    s = copy.deepcopy(spec)
    s["solver"]["print_level"] = 3
    s["solver"].setdefault("ipopt", {})["print_timing_statistics"] = "yes"
    problem = poe.Problem.from_dict(s, path.parent, str(path))
    with captured_stdout() as text:
        problem.solve()
    t = "".join(text)
    funcs = re.findall(r"Function Evaluations\.*:\s*[0-9.]+\s*\(sys:\s*[0-9.]+\s*wall:\s*"
                       r"([0-9.]+)\)", t)
    passes = [int(k) for k in re.findall(r"Number of Iterations\.*:\s*([0-9]+)", t)]
    if not funcs:
        return (float("nan"), float("nan")), passes
    f = sum(float(v) for v in funcs)
    return (f, wall - f), passes


def split_casadi(solver: Any, wall: float) -> Tuple[float, float]:
    """(function evaluations [wall s] of the solver's last call, the rest of `wall`)."""
    st = solver.stats()
    funcs = sum(v for k, v in st.items() if k.startswith("t_wall_nlp_"))
    return funcs, wall - funcs


def bench(name: str, runs: int, exact_runs: int,
          finite_differences: bool = True) -> Dict[str, Any]:
    cs, info = contenders(name, exact_runs > 0, finite_differences)
    for c in cs:
        c.runs = exact_runs if c.hessian == "exact" else runs
        c.last = c.solve()  # untimed: warm-up (a single run, for the slowest, is timed)
        if c.runs == 1:
            c.times.append(c.last.wall)
            c.cpus.append(c.last.cpu)
    for k in range(max(c.runs for c in cs)):
        order = cs if k % 2 == 0 else cs[::-1]
        for c in order:
            if len(c.times) < c.runs:
                r = c.solve()
                c.times.append(r.wall)
                c.cpus.append(r.cpu)
                c.last = r
    poe_result = cs[0].solve.result  # type: ignore[attr-defined]
    passes: List[int] = []
    for i, c in enumerate(cs):
        if c.name.startswith("poe"):
            c.split, p = split_poe(info["poe_specs"][i], info["path"], statistics.median(c.times))
            passes = passes or p
        else:
            c.split = split_casadi(c.solver, statistics.median(c.times))  # type: ignore
    nlp = info["nlp"]
    xp = poe_x(nlp, poe_result)
    cost, g = info["cost_f"](xp)
    g = np.array(g).ravel()
    viol = max([0.0] + list(nlp.lbx - xp) + list(xp - nlp.ubx) + list(nlp.lbg - g) +
               list(g - nlp.ubg))
    return {"name": name, "contenders": cs, "nlp": nlp, "poe": poe_result, "passes": passes,
            "cross_cost": float(cost), "cross_viol": viol}


def describe(b: Dict[str, Any]) -> str:
    nlp, spec = b["nlp"], b["contenders"] and b["nlp"]
    s = []
    s.append(f"{nlp.n} joints, degree {nlp.p}, {nlp.m} control points")
    extras = []
    if nlp.free_T:
        extras.append("free T")
    if nlp.nx > (nlp.m - 2 * nlp.r) * nlp.n + nlp.free_T:
        extras.append("payload mass")
    locked = int(np.sum(nlp.lbx[:(nlp.m - 2 * nlp.r) * nlp.n] ==
                        nlp.ubx[:(nlp.m - 2 * nlp.r) * nlp.n])) // max(1, nlp.m - 2 * nlp.r)
    if locked:
        extras.append(f"{locked} locked joints")
    s.append(f"{nlp.nx} variables" + (f" ({', '.join(extras)})" if extras else ""))
    if not len(nlp.lbg):
        s.append("bounds only")
        return "; ".join(s)
    r = b["poe"]
    first = r.rows - len(r.added_rows)
    s.append(f"poe: {first} rows (the hull's and the check times'), {r.rows} after "
             f"{r.refine_passes} refinement passes (+{len(r.added_rows)} at the dense grid's "
             f"violated maxima); CasADi: those {len(nlp.lbg)} rows from the start")
    if len(b["passes"]) > 1:
        s.append("poe's iterations, the first solve + each pass: " +
                 " + ".join(map(str, b["passes"])))
    return "; ".join(s)


def ipopt_versions() -> Tuple[str, str]:
    try:
        deb = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", "coinor-libipopt1v5"],
                             capture_output=True, text=True).stdout.strip()
    except OSError:
        deb = ""
    import casadi as ca
    lib = glob.glob(str(Path(ca.__file__).parent / "libipopt.so.*.*.*"))
    ver = re.sub(r".*libipopt\.so\.", "", lib[0]) if lib else "?"
    return (f"Debian coinor-libipopt {deb}" if deb else "the system's"), \
        f"{ver} (bundled with CasADi {ca.__version__})"


def system_blas() -> str:
    """The BLAS this process (poe's Ipopt and MUMPS) loaded: the file behind libblas.so.3."""
    try:
        maps = open("/proc/self/maps").read()
    except OSError:
        return "?"
    libs = sorted({line.split()[-1] for line in maps.splitlines() if "libblas.so" in line})
    if not libs:
        return "?"
    kind = "OpenBLAS" if any("openblas" in p for p in libs) else "reference BLAS"
    return f"{kind} ({', '.join(libs)})"


def report(results: List[Dict[str, Any]], runs: int, elapsed: float) -> str:
    poe_ipopt, ca_ipopt = ipopt_versions()
    aff = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else set()
    pinned = f"pinned to core {','.join(map(str, sorted(aff)))}" if len(aff) == 1 else \
        "not pinned"
    lines = ["poe against CasADi + Ipopt on the problem files, the same B-spline NLP "
             "(variables, bounds, cost, quadrature, constraint rows, initial guess) for every "
             "solver; `bench/solve.py` has the method, `tools/compare_casadi.py` the CasADi "
             "formulation (its own URDF reader and RNEA in CasADi symbols). Wall and CPU time: "
             "medians of the timed runs (solver built and run once before), one core; the "
             "machine is shared, so the ratios, ms / iter and the targets are by CPU time "
             "(this process's, poe's solve and CasADi's solver call), which other jobs' load "
             "on the core inflates less than the wall time. poe's first row "
             "is [solver] hessian = \"auto\": Newton's where it is the whole Hessian of the "
             "Lagrangian, else L-BFGS (docs/problems.md, The "
             "Hessian); the poe L-BFGS row beside a Newton one is poe's default (the paper's "
             "method), the Gauss-Newton row Newton's without the residual curvature (not "
             "with torque limits, where it does not converge). The problem: the file's, "
             "velocity (and acceleration) limits by the hull at every instant, torque limits "
             "and path constraints holding on the dense grid (20 points per knot span, 2 kHz; "
             "1e-4 of the limit, 1e-5 m or rad). poe reaches it by refinement: it solves with "
             "the rows at the file's check times, adds rows where the dense grid exceeds a "
             "limit and solves again, warm, until it holds. CasADi solves the NLP poe ended "
             "with, every row (check times and added ones) there from its first iteration: "
             "it is handed the rows poe found, which it would need a refinement of its own to "
             "find. Spread: the fastest and slowest timed runs' CPU time; the ratio's range is "
             "over the pairs of runs timed one after the other.", ""]
    for b in results:
        lines.append(f"- `{b['name']}.toml`: {describe(b)}")
    lines += ["", "| problem | solver | Hessian | wall [s] | CPU [s] | spread [s] | runs "
              "| iterations | ms / iter | final cost | (cost - poe's) / abs(poe's) "
              "| poe faster by |",
              "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    verdicts = []
    for b in results:
        cs = b["contenders"]
        poe_t = statistics.median(cs[0].cpus)
        poe_cost = cs[0].last.cost
        for c in cs:
            wall, t = statistics.median(c.times), statistics.median(c.cpus)
            rel = (c.last.cost - poe_cost) / abs(poe_cost) if poe_cost else 0.0
            same = abs(rel) <= EQUAL
            flag = "" if same else f" (other local optimum, {'lower' if rel < 0 else 'higher'})"
            ok = c.last.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
            stat = "" if c.last.status == "Solve_Succeeded" else f" ({c.last.status})"
            ratio = "" if c is cs[0] else f"{t / poe_t:.2f}x"
            pairs = [a / b for a, b in zip(c.cpus, cs[0].cpus)]
            if c is not cs[0] and len(pairs) > 1:
                ratio += f" ({min(pairs):.2f}-{max(pairs):.2f})"
            spread = f"{min(c.cpus):.3f}-{max(c.cpus):.3f}"
            lines.append(f"| {b['name']} | {c.name} | {c.hessian} | {wall:.3f} | {t:.3f} | "
                         f"{spread} | "
                         f"{len(c.times)} | "
                         f"{c.last.iterations}{stat} | {1000 * t / max(1, c.last.iterations):.2f}"
                         f" | {c.last.cost:.10g} | {rel:+.1e}{flag} | {ratio} |")
            if c.name == "CasADi":
                verdicts.append((b["name"], c.hessian, t / poe_t, same and ok, rel))
    lines += ["", "Where the time goes: the function evaluations (cost, gradient, constraints, "
              "Jacobian, Hessian) of one run, wall clock, by Ipopt's timing statistics for poe "
              "(print_timing_statistics, one more run, the first solve's and every refinement "
              "pass's summed) and CasADi's own counters; the rest of the median wall time is "
              "Ipopt itself (linear algebra, MUMPS, bookkeeping), poe's dense-grid checks "
              "between passes and the callers' overhead:", "",
              "| problem | solver | Hessian | function evaluations [s] | the rest [s] | "
              "evaluations share |", "|---|---|---|---:|---:|---:|"]
    for b in results:
        for c in b["contenders"]:
            f, i = c.split
            lines.append(f"| {b['name']} | {c.name} | {c.hessian} | {f:.3f} | {i:.3f} | "
                         f"{100 * f / (f + i):.0f}% |")
    per_iter = []
    for b in results:
        cs = b["contenders"]
        ca_lb = next(c for c in cs if c.name == "CasADi" and c.hessian == "L-BFGS")
        po_lb = next(c for c in cs if c.name == "poe" and c.hessian == "L-BFGS")
        pf, pi = (v / max(1, po_lb.last.iterations) for v in po_lb.split)
        cf, ci = (v / max(1, ca_lb.last.iterations) for v in ca_lb.split)
        per_iter.append(f"{b['name']}: evaluations {1e3 * pf:.2f} vs {1e3 * cf:.2f} ms "
                        f"({cf / pf:.1f}x), the rest {1e3 * pi:.2f} vs {1e3 * ci:.2f} ms "
                        f"({pi / ci:.2f}x)")
    lines += ["", "Per iteration, poe vs CasADi with the same L-BFGS options (poe's function "
              "evaluations against CasADi's; the rest: Debian's Ipopt against CasADi's): " +
              "; ".join(per_iter) + "."]
    lines += ["", "CasADi's one-off build (symbols, derivatives, nlpsol), not in the wall times: "
              + "; ".join(f"{b['name']} {c.hessian} {c.build:.2f} s" for b in results
                          for c in b["contenders"] if c.name == "CasADi") + ".", ""]
    lines.append("Same problem, two implementations: CasADi's cost at poe's solution minus "
                 "poe's reported cost, and CasADi's constraint violation there vs poe's: " +
                 "; ".join(f"{b['name']} {b['cross_cost'] / b['poe'].cost - 1:+.1e} relative, "
                           f"violation {b['cross_viol']:.1e} vs {b['poe'].violation:.1e}"
                           for b in results) + ".")
    lines.append("")
    wl = next((b for b in results if b["name"] == "weightlifter"), None)
    if wl:
        t = statistics.median(wl["contenders"][0].cpus)
        lines.append(f"Target: weightlifter with poe under {TARGET_TIME} s: "
                     f"{t:.3f} s CPU, {'met' if t < TARGET_TIME else 'NOT met'}.")
    for name, h, ratio, same, rel in verdicts:
        word = "met" if same and ratio >= TARGET_RATIO else "NOT met"
        why = "" if same else (f" (not at equal cost: CasADi ends at another local optimum, "
                               f"{abs(rel):.1e} {'lower' if rel < 0 else 'higher'} relative)")
        lines.append(f"Target: poe {TARGET_RATIO:g}x faster than CasADi ({h} Hessian) on "
                     f"{name}: {ratio:.2f}x, {word}{why}.")
    lines += ["", "Setup:",
              f"- machine: {cpu_name()}, {os.cpu_count()} cores, "
              f"{platform.platform()}; "
              f"{pinned}",
              f"- poe's Ipopt: {poe_ipopt}, BLAS and LAPACK: {system_blas()}; "
              f"CasADi's Ipopt: {ca_ipopt}",
              f"- Python {platform.python_version()}, numpy {np.__version__}; "
              f"{runs} timed runs per contender (fewer where the table says); "
              f"the whole bench took {elapsed:.0f} s",
              "", "Reproduce: `pip install casadi`, then `make -C bench solve` (or "
              "`PYTHONPATH=<poe package> python3 -m bench.solve`). The comparison against a "
              "known optimum (2R arm: poe = CasADi on the same spline space, converging to "
              "the direct-collocation optimum) is `python3 -m tools.compare_casadi`."]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=11, help="timed runs (weightlifter)")
    ap.add_argument("--puma-runs", type=int, default=3, help="timed runs (Puma)")
    ap.add_argument("--out", type=Path, help="write the RESULTS.md section body here")
    ap.add_argument("--quick", action="store_true", help="weightlifter only, 3 runs")
    ap.add_argument("--no-exact-puma", action="store_true",
                    help="skip CasADi's exact Hessian on the Puma problems (the slowest part)")
    args = ap.parse_args()
    try:
        import casadi  # noqa: F401
    except ImportError:
        print("bench: solve skipped, missing: casadi (pip install casadi)")
        return 0
    try:
        import poe  # noqa: F401
    except ImportError:
        print("bench: solve: the poe package is not importable (make -C bench solve builds it)",
              file=sys.stderr)
        return 1
    t0 = time.perf_counter()
    plan = [("weightlifter", args.runs, args.runs, True)]
    if not args.quick:
        exact = 0 if args.no_exact_puma else 1
        # the Panda: no exact Hessian (CasADi builds it in over half a minute with the
        # Cartesian rows) nor finite differences (73 variables, 384 rows: 30 s a solve)
        plan += [("puma_6dof", args.puma_runs, exact, True),
                 ("puma_1dof", args.puma_runs, exact, True),
                 ("ur5_move", args.puma_runs, exact, True), ("panda_cup", args.puma_runs, 0, False)]
    else:
        plan = [("weightlifter", 3, 3, True)]
    results = []
    for name, runs, exact_runs, fd in plan:
        print(f"bench: solve {name} ...", file=sys.stderr, flush=True)
        results.append(bench(name, runs, exact_runs, fd))
    body = report(results, plan[0][1], time.perf_counter() - t0)
    print(body)
    if args.out:
        args.out.write_text(body + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
