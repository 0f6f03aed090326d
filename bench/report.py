#!/usr/bin/env python3
"""Turn the harness's records into the "Core dynamics vs Pinocchio"
section of bench/RESULTS.md, and print its table.

Inputs (written by bench/Makefile):
  --time FILE       stdout of `poe_vs_pinocchio time`: tab-separated records
                    info/model/check/time (see poe_vs_pinocchio.cpp)
  --callgrind DIR   the dumps of `valgrind --tool=callgrind ... poe_vs_pinocchio
                    count`, one per function, labelled "count MODEL ALGO LIB CALLS"
                    (missing or empty: no instruction counts)
  --results FILE    RESULTS.md; only this script's section is rewritten, from
                    its "## " heading to the next "## " heading (without it:
                    print the table only)
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import subprocess
import sys
from pathlib import Path

from bench.machine import cpu_name
from bench.results import rewrite

HEADING = "## Core dynamics vs Pinocchio"
ALGOS = {"rnea": "RNEA", "rnea_derivatives": "RNEA derivatives", "crba": "CRBA, LOCAL",
         "crba_world": "CRBA, WORLD", "aba": "ABA, LOCAL", "aba_world": "ABA, WORLD",
         "aba_derivatives": "ABA derivatives"}
PIN_CALL = {
    "rnea": "`pinocchio::rnea`",
    "rnea_derivatives": "`computeRNEADerivatives` (dtau_dq, dtau_dv, M)",
    "crba": "`crba(..., Convention::LOCAL)` (the default; upper triangle)",
    "crba_world": "`crba(..., Convention::WORLD)` (upper triangle)",
    "aba": "`aba(..., Convention::LOCAL)` (the default)",
    "aba_world": "`aba(..., Convention::WORLD)`",
    "aba_derivatives": "`computeABADerivatives` (ddq_dq, ddq_dv, Minv)",
}
POE_CALL = {
    "rnea": "`poe_rnea`",
    "rnea_derivatives": "`poe_rnea_derivatives` (dtau_dq, dtau_dqd, M)",
    "crba": "`poe_crba` (full matrix)",
    "crba_world": "`poe_crba`",
    "aba": "`poe_aba`",
    "aba_world": "`poe_aba`",
    "aba_derivatives": "`poe_aba_derivatives` (dqdd_dq, dqdd_dqd, Minv)",
}
def read_records(path: Path) -> dict:
    rec = {"info": {}, "model": [], "check": [], "time": []}
    for line in path.read_text().splitlines():
        f = line.split("\t")
        if f[0] == "info" and len(f) >= 3:
            rec["info"][f[1]] = f[2]
        elif f[0] in ("model", "check", "time"):
            rec[f[0]].append(f[1:])
    return rec


def read_callgrind(folder: Path | None) -> dict:
    """(model, algo, lib) -> instructions per call."""
    counts = {}
    if not folder or not folder.is_dir():
        return counts
    for f in folder.iterdir():
        if not f.name.startswith("cg.out"):
            continue
        label = summary = None
        with f.open(errors="replace") as fh:
            for line in fh:
                m = re.match(r"desc: Trigger: Client Request: count (\S+) (\S+) (\S+) (\d+)", line)
                if m:
                    label = m.groups()
                elif line.startswith("summary:"):
                    summary = int(line.split()[1])
                elif line.startswith("fn=") or (label and summary is not None):
                    break
        if label and summary is not None:
            model, algo, lib, calls = label
            counts[(model, algo, lib)] = summary / int(calls)
    return counts


def first_line(cmd: list[str]) -> str:
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=20).stdout
        return out.splitlines()[0].strip() if out else "?"
    except (OSError, subprocess.SubprocessError):
        return "?"


def os_name() -> str:
    try:
        for line in Path("/etc/os-release").read_text().splitlines():
            if line.startswith("PRETTY_NAME="):
                return line.split("=", 1)[1].strip('"')
    except OSError:
        pass
    return platform.system()


def fmt_ns(x: float) -> str:
    return f"{x:,.0f}" if x >= 100 else f"{x:.1f}"


def fmt_count(x: float | None) -> str:
    return f"{x:,.0f}" if x is not None else "n/a"


def fmt_ratio(a: float | None, b: float | None) -> str:
    return f"{a / b:.2f}" if a is not None and b else "n/a"


def section(rec: dict, counts: dict, args: argparse.Namespace) -> tuple[str, str]:
    info = rec["info"]
    models = {m[0]: m for m in rec["model"]}
    rows = ["| model | algorithm | poe ns | pinocchio ns | ratio | poe instr | pinocchio instr | ratio |",
            "|---|---|---:|---:|---:|---:|---:|---:|"]
    for t in rec["time"]:
        model, algo, poe_ns, pin_ns, ratio = t[0], t[1], float(t[2]), float(t[3]), float(t[4])
        ci, cp = counts.get((model, algo, "poe")), counts.get((model, algo, "pin"))
        n = models[model][1] if model in models else "?"
        rows.append(f"| {model} ({n}) | {ALGOS.get(algo, algo)} | {fmt_ns(poe_ns)} | {fmt_ns(pin_ns)} "
                    f"| {ratio:.2f} | {fmt_count(ci)} | {fmt_count(cp)} | {fmt_ratio(ci, cp)} |")
    table = "\n".join(rows)

    worst = {}
    for model, what, value in rec["check"]:
        worst.setdefault(model, []).append((float(value), what))
    model_lines = []
    for name, n, depth, desc in rec["model"]:
        w = max(worst.get(name, [(float("nan"), "?")]))
        model_lines.append(f"- **{name}**: {n} joints, depth {depth} — {desc} (example-robot-data). "
                           f"Largest poe/Pinocchio difference over the pool: {w[0]:.1e} relative ({w[1]}).")

    calls = "\n".join(f"  - {ALGOS[a]}: {POE_CALL[a]} vs {PIN_CALL[a]}" for a in ALGOS)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cc = args.poe_cc.split()[0] if args.poe_cc else "cc"
    cxx = args.harness_cxx.split()[0] if args.harness_cxx else "c++"
    valgrind = first_line(["valgrind", "--version"]) if counts else "not run"
    pool = info.get("pool", "?")
    text = f"""{HEADING}

Generated by `make bench` on {now}; rerun it to refresh this section (the
bench rewrites it, numbers and all — do not edit it by hand).

{table}

ns: median over {info.get('batches', '?')} batches (~{info.get('batch_ms', '?')} ms each) of the
mean time per call. poe and Pinocchio batches alternate, so that both see the
same machine noise, and the time ratio is the median of the ratios of
neighbouring batches. instr: instructions per call counted by callgrind
({args.calls} calls each). ratio: poe / Pinocchio (below 1: poe is faster). LOCAL and WORLD
are the two implementations Pinocchio selects by its `Convention` argument
(LOCAL is the default); poe has one, timed against each.

Models — loaded from URDF by Pinocchio; the harness builds the identical poe
model from Pinocchio's (`parent = parents[i] - 1`, `M_i = jointPlacements[i]`,
screws from the joint axes, inertias about the joint-frame origin) and checks,
before timing, that both libraries agree on tau, dtau/dq, dtau/dqd, M (CRBA and
the derivatives), ABA's qdd and its derivatives dqdd/dq, dqdd/dqd and M^-1 for
every state of the pool (abort above 1e-8):
{chr(10).join(model_lines)}

Calls, on the same pool of {pool} random states (q, qd, qdd uniform in
[-1.5, 1.5]; ABA's tau = RNEA of the state), cycled:
{calls}

Pinocchio's functions are the precompiled instantiations of the wheel's
`libpinocchio_default.so` (`Eigen::Ref` arguments; `bench/check_symbols.sh`
checks that the harness holds no copy of its own).

Setup:
- machine: {cpu_name()}, {os.cpu_count()} cores, {os_name()}, Linux {platform.release()};
  {'pinned with `' + args.taskset + '`' if args.taskset else 'not pinned (no taskset)'}
- poe: `{args.poe_cc}` ({first_line([cc, '--version'])}); -g does not change the code
- harness: `{args.harness_cxx}` ({first_line([cxx, '--version'])}), CMake `find_package(pinocchio)`
- Pinocchio {info.get('pinocchio', '?')}, PyPI wheel `pin` (SSE2 build), with example-robot-data
- instruction counts: {valgrind}

Reproduce: `pip install pin cmeel-eigen cmeel-urdfdom-headers` (cmake and
valgrind from apt), then `make bench` (about a minute). Method and options:
`bench/README.md`.

"""
    return text, table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--time", type=Path, required=True)
    ap.add_argument("--callgrind", type=Path)
    ap.add_argument("--results", type=Path, help="RESULTS.md to update (default: print only)")
    ap.add_argument("--poe-cc", default="")
    ap.add_argument("--harness-cxx", default="")
    ap.add_argument("--taskset", default="")
    ap.add_argument("--calls", type=int, default=0)
    args = ap.parse_args()
    rec = read_records(args.time)
    if not rec["time"]:
        print(f"report.py: no timing records in {args.time}", file=sys.stderr)
        return 1
    counts = read_callgrind(args.callgrind)
    text, table = section(rec, counts, args)
    print(table)
    if args.results:
        rewrite(args.results, HEADING, text)
        print(f"bench: wrote the section \"{HEADING[3:]}\" of {args.results}")
    else:
        print(f"bench: poe built with `{args.poe_cc}`; RESULTS.md left alone")
    return 0


if __name__ == "__main__":
    sys.exit(main())
