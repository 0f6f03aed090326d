#!/usr/bin/env python3
"""make float-accuracy: the float build's error against the double build.

bench/float_accuracy.c, built in double and in float, computes RNEA, its
derivatives, CRBA and ABA for the same random states of each model, and the
B-spline evaluation of the servo loop's motion at the same times; this
script makes the inputs and compares the outputs.

Models: the bench's (the UR5, the Panda with its fingers locked, TALOS), as
Pinocchio loads them from example-robot-data, the servo loop's Puma 762,
and the C tests' (tests/test_golden.c: the planar 5R and the 17-joint tree
of tools/make_golden.py), written in the golden format by
tools/make_golden.py's functions. States: q, qd, qdd uniform in
[-1.5, 1.5], tau = RNEA(q, qd, qdd) by Pinocchio (ABA's input), each
rounded to float, so that both builds read the same numbers; the float
build rounds the model's parameters to float, as a float firmware does.

Error of one result x (a vector or a matrix) against the double build's X:
max |x - X| / max |X| over its entries; the table gives the maximum and the
median over the states. The B-spline's: max |x - X| over the joints,
divided by max |X| over the whole motion (qd and qdd are zero at its
ends).

Usage: python3 -m bench.float_accuracy DOUBLE_PROGRAM FLOAT_PROGRAM OUTDIR
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np
import pinocchio as pin

from tools import make_golden  # the Pinocchio -> poe model conversion

SEED = 20270101
STATES = 10000
STATES_LARGE = 2000  # TALOS: 44 joints, 6000 numbers a state
SPLINE_TIMES = 20001


def robots() -> Path:
    root = subprocess.run([sys.executable, "-m", "cmeel", "cmake"], capture_output=True,
                          text=True, check=True).stdout.strip()
    return Path(root) / "share/example-robot-data/robots"


def panda() -> pin.Model:
    full = pin.buildModelFromUrdf(str(robots() / "panda_description/urdf/panda.urdf"))
    lock = [full.getJointId(j) for j in ("panda_finger_joint1", "panda_finger_joint2")]
    return pin.buildReducedModel(full, lock, np.zeros(full.nq))


def talos() -> pin.Model:
    return pin.buildModelFromUrdf(str(robots() / "talos_data/robots/talos_full_v2.urdf"))


def puma762() -> pin.Model:
    return pin.buildModelFromUrdf(str(Path(__file__).resolve().parents[1]
                                      / "data/models/puma762.urdf"))


MODELS: List[Tuple[str, str, Callable[[], pin.Model]]] = [
    ("ur5", "UR5", make_golden.ur5),
    ("panda", "Panda", panda),
    ("talos", "TALOS", talos),
    ("puma762", "Puma 762", puma762),
    ("planar5r", "planar 5R", make_golden.planar5r),
    ("tree17", "tree17", make_golden.tree17),
]
QUANTITIES = [("tau", "RNEA tau"), ("dtau_dq", "RNEA dtau/dq"), ("dtau_dqd", "RNEA dtau/dqd"),
              ("M", "CRBA M"), ("qdd", "ABA qdd")]


def f32(x: np.ndarray) -> np.ndarray:
    return x.astype(np.float32).astype(np.float64)


def states(model: pin.Model, count: int) -> np.ndarray:
    rng = np.random.default_rng(SEED + model.nv)
    data = model.createData()
    n = model.nv
    out = np.empty((count, 4, n))
    for k in range(count):
        q, qd, qdd = (f32(rng.uniform(-1.5, 1.5, n)) for _ in range(3))
        out[k] = q, qd, qdd, f32(pin.rnea(model, data, q, qd, qdd))
    return out


def run(program: str, args: List[str]) -> np.ndarray:
    out = subprocess.run([program] + args, capture_output=True, check=False)
    if out.returncode != 0:
        sys.exit(f"float_accuracy: {program} {' '.join(args)} failed: "
                 f"{out.stderr.decode(errors='replace').strip()}")
    return np.frombuffer(out.stdout, dtype=np.float64)


def rel_errors(f: np.ndarray, d: np.ndarray) -> np.ndarray:
    """max |f - d| / max |d| per row"""
    return np.abs(f - d).max(axis=1) / np.abs(d).max(axis=1)


def model_errors(name: str, model: pin.Model, progs: Tuple[str, str],
                 outdir: Path) -> Dict[str, np.ndarray]:
    n = model.nv
    path = outdir / f"{name}.txt"
    path.write_text(make_golden.golden(name, model))
    x = states(model, STATES_LARGE if n > 20 else STATES)
    states_path = outdir / f"{name}-states.bin"
    x.tofile(states_path)
    sizes = [n, n * n, n * n, n * n, n]
    d, f = (run(p, [str(path), str(states_path)]) for p in progs)
    if d.size != x.shape[0] * sum(sizes) or f.size != d.size:
        sys.exit(f"float_accuracy: {name}: {d.size} and {f.size} numbers for {x.shape[0]} "
                 f"states of {sum(sizes)}")
    d, f = d.reshape(x.shape[0], -1), f.reshape(x.shape[0], -1)
    cuts = np.cumsum([0] + sizes)
    return {key: rel_errors(f[:, a:b], d[:, a:b])
            for (key, _), a, b in zip(QUANTITIES, cuts[:-1], cuts[1:])}


def spline_errors(progs: Tuple[str, str]) -> Dict[str, float]:
    d, f = (run(p, ["--spline", str(SPLINE_TIMES)]).reshape(SPLINE_TIMES, 3, -1) for p in progs)
    err = np.abs(f - d).max(axis=2) / np.abs(d).max(axis=(0, 2))
    return {key: float(err[:, i].max()) for i, key in enumerate(("q", "qd", "qdd"))}


def table(errors: Dict[str, Dict[str, np.ndarray]], counts: Dict[str, int]) -> str:
    names = [(key, label) for key, label, _ in MODELS if key in errors]
    head = "| | " + " | ".join(f"{label} ({counts[key]} states)" for key, label in names) + " |"
    lines = [head, "|---" * (len(names) + 1) + "|"]
    for key, label in QUANTITIES:
        cells = [f"{errors[m][key].max():.1e} / {np.median(errors[m][key]):.1e}"
                 for m, _ in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    if len(sys.argv) != 4:
        sys.exit(__doc__.split("\n\n")[-1].strip())
    progs = (sys.argv[1], sys.argv[2])
    outdir = Path(sys.argv[3])
    outdir.mkdir(parents=True, exist_ok=True)
    errors: Dict[str, Dict[str, np.ndarray]] = {}
    counts: Dict[str, int] = {}
    for name, _, build in MODELS:
        model = build()
        errors[name] = model_errors(name, model, progs, outdir)
        counts[name] = STATES_LARGE if model.nv > 20 else STATES
    spline = spline_errors(progs)
    text = ("Float build against double build, max / median over the states of "
            "max |float - double| / max |double| per result:\n\n" + table(errors, counts)
            + f"\nB-spline (the servo loop's motion, {SPLINE_TIMES} times), max over the times "
            "of max |float - double| / (max |double| over the motion): "
            + ", ".join(f"{k} {v:.1e}" for k, v in spline.items()) + "\n")
    (outdir / "table.md").write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
