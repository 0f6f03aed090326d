#!/usr/bin/env python3
"""Regenerate data/golden/motions/*.json: the paper's examples solved by poe,
with their torques and effort recomputed by an independent route.

For each problem of data/problems/ listed below: poe solves it; the golden
keeps the optimum (control points, duration, payload, cost) and, at 201
uniform samples, q from the B-spline and tau computed by Pinocchio (PyPI
`pin`) from the URDF, the payload added to its link as a Pinocchio inertia
built from the problem's shape, and the drive terms (armature, viscous,
tanh-smoothed Coulomb) added in numpy; the effort is the trapezoid of
1/2 |W tau|^2 over 20001 samples of that torque. tests/python/test_motions.py
re-solves each problem and compares (tolerances stated there), so a change
that moves an optimum shows.

Goldens change only through this command (`make golden`), with the reason
in the commit message:

    make golden        (builds the package, then runs tools/make_golden*.py)
"""
from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin

import poe

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ["weightlifter", "weightlifter_free_start", "puma_1dof", "puma_3dof", "puma_6dof"]
SAMPLES = 201


def pinocchio_model(problem: Path, spec: dict, payload: float) -> pin.Model:
    """Pinocchio's model of the problem's URDF, the payload on its link."""
    model = pin.buildModelFromUrdf(str((problem.parent / spec["model"]["urdf"]).resolve()))
    p = spec.get("payload")
    if p and payload > 0:
        frame = model.frames[model.getFrameId(p["link"])]
        a, b, c = p.get("size", [0, 0, 0]) if p.get("shape", "point") != "point" else (0, 0, 0)
        box = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * payload / 12
        local = pin.Inertia(payload, np.asarray(p.get("offset", [0, 0, 0]), float), box)
        model.inertias[frame.parentJoint] += frame.placement.act(local)
    return model


def joint_vector(spec: dict, names: tuple[str, ...], table: str, key: str) -> np.ndarray:
    v = spec.get(table, {}).get(key, 0.0)
    if isinstance(v, dict):
        return np.array([float(v.get(n, 0.0)) for n in names])
    return np.broadcast_to(np.asarray(v, dtype=float), (len(names),)).copy()


def pinocchio_torque(model: pin.Model, spec: dict, names: tuple[str, ...], q: np.ndarray,
                     qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """RNEA by Pinocchio (joints mapped by name) plus the problem's drives."""
    idx = [model.getJointId(n) - 1 for n in names]
    data = model.createData()
    tau = np.empty_like(q)
    for k in range(q.shape[0]):
        qp, vp, ap = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
        qp[idx], vp[idx], ap[idx] = q[k], qd[k], qdd[k]
        tau[k] = pin.rnea(model, data, qp, vp, ap)[idx]
    if "drives" in spec:
        eps = float(spec["drives"].get("coulomb_speed", 0.05))
        tau += (joint_vector(spec, names, "drives", "armature") * qdd
                + joint_vector(spec, names, "drives", "viscous") * qd
                + joint_vector(spec, names, "drives", "coulomb") * np.tanh(qd / eps))
    return tau


def golden(name: str) -> dict:
    path = ROOT / "data" / "problems" / f"{name}.toml"
    spec = tomllib.loads(path.read_text())
    problem = poe.Problem.from_toml(path)
    r = problem.solve()
    if not r.success:
        raise SystemExit(f"{name}: {r.status}: not regenerating a golden from a failed solve")
    names = problem.model.joint_names
    model = pinocchio_model(path, spec, r.payload)
    spline = r.spline()
    t = np.linspace(0, r.duration, SAMPLES)
    q, qd, qdd = spline.sample(t)
    tau = pinocchio_torque(model, spec, names, q, qd, qdd)
    tf = np.linspace(0, r.duration, 20001)
    qf, qdf, qddf = spline.sample(tf)
    w = joint_vector(spec, names, "cost", "weights") if "weights" in spec.get("cost", {}) \
        else np.ones(len(names))
    tauf = pinocchio_torque(model, spec, names, qf, qdf, qddf)
    effort = float(np.trapezoid(0.5 * ((w * tauf) ** 2).sum(axis=1), tf))
    print(f"{name}: {r.status}, cost {r.initial_cost:.6g} -> {r.cost:.6g}, effort "
          f"{r.effort:.10g} (Pinocchio trapezoid {effort:.10g}), T {r.duration:.4g} s, "
          f"payload {r.payload:.4g} kg")
    return {"problem": f"data/problems/{name}.toml", "joint_names": list(names),
            "status": r.status, "iterations": r.iterations, "degree": r.degree,
            "control_points": r.control_points.tolist(), "duration": r.duration,
            "payload": r.payload, "cost": r.cost, "initial_cost": r.initial_cost,
            "effort_poe": r.effort, "effort_pinocchio": effort,
            "t": t.tolist(), "q": q.tolist(), "tau_pinocchio": tau.tolist(),
            "generator": f"tools/make_golden_motions.py, poe {poe.__version__}, "
                         f"pinocchio {pin.__version__}"}


def main() -> None:
    out = ROOT / "data" / "golden" / "motions"
    out.mkdir(parents=True, exist_ok=True)
    for name in sys.argv[1:] or PROBLEMS:
        (out / f"{name}.json").write_text(json.dumps(golden(name), indent=1) + "\n")


if __name__ == "__main__":
    main()
