#!/usr/bin/env python3
"""Regenerate data/golden/*.txt: reference dynamics computed by Pinocchio.

Each golden file holds a model in poe's parameterization (parent, M_i, unit
screw S_i, ten inertial parameters) and, for a few random states, what
Pinocchio (PyPI `pin`, an independent implementation) computes for it: RNEA,
its derivatives, the mass matrix, ABA and its derivatives, link poses and
Jacobians. The C tests of each algorithm (tests/test_rnea.c,
test_rnea_derivatives.c, test_crba.c, test_aba.c, test_aba_derivatives.c,
test_kinematics.c, through golden_check_all of tests/golden.h)
load the model, recompute their part with poe and compare.

Models:
  planar5r  - a planar 5R chain (revolute about y, links along x)
  ur5       - the UR5 arm of example-robot-data (URDF loaded by Pinocchio)
  tree17    - a random branching tree of 17 joints, revolute and prismatic,
              axes in general directions, rotated frames and inertias

Usage: python3 tools/make_golden.py [OUTDIR]   (default data/golden)
Only regeneration needs Pinocchio; the tests read the committed files.

File format: a header line, then records `key count v1 ... vcount`, one per
line. Model records: n, gravity, parent, M (n x 12: R row-major, then p),
S (n x 6: w, v), inertia (n x 10: m, h, Ixx Ixy Ixz Iyy Iyz Izz about the
link origin). Then `states K` and K blocks of: q, qd, qdd, tau, dtau_dq,
dtau_dqd, mass (n x n row-major), aba_tau, aba_qdd, aba_dqdd_dq,
aba_dqdd_dqd, aba_minv (n x n: computeABADerivatives at aba_tau), poses (n x 12),
jacobian_link (1), jac_spatial, jac_body, jac_world (6 x n, rows (w, v)).
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

SEED = 20261212
STATES = 4

AXES = {"X": np.array([1.0, 0, 0]), "Y": np.array([0, 1.0, 0]), "Z": np.array([0, 0, 1.0])}


def joint_screw(joint: pin.JointModel) -> np.ndarray:
    """poe's unit screw (w, v) for a Pinocchio 1-DOF joint."""
    name = joint.shortname()
    if name in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float)
        prismatic = "Prismatic" in name
    elif name[:-1] in ("JointModelR", "JointModelP"):
        axis = AXES[name[-1]]
        prismatic = name[-2] == "P"
    else:
        raise ValueError(f"joint type {name} has no poe equivalent")
    return np.concatenate([np.zeros(3), axis]) if prismatic else np.concatenate([axis, np.zeros(3)])


def inertia_params(Y: pin.Inertia) -> np.ndarray:
    """(m, h, Ixx Ixy Ixz Iyy Iyz Izz) about the frame origin."""
    m, c, Ic = Y.mass, np.asarray(Y.lever), np.asarray(Y.inertia)
    Io = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))
    return np.concatenate([[m], m * c, Io[[0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]])


def twist_rows(J: np.ndarray) -> np.ndarray:
    """Pinocchio's (v, w) rows to poe's (w, v)."""
    return np.vstack([J[3:], J[:3]])


def planar5r() -> pin.Model:
    rng = np.random.default_rng(SEED + 1)
    model = pin.Model()
    parent = 0
    for i in range(5):
        length = 0.3 + 0.2 * rng.random()
        placement = pin.SE3(np.eye(3), np.array([length if i else 0.0, 0, 0]))
        jid = model.addJoint(parent, pin.JointModelRY(), placement, f"j{i}")
        m = 1.0 + 4.0 * rng.random()
        com = np.array([0.4 * length, 0, 0.02 * rng.standard_normal()])
        Ic = np.diag([0.01, m * length**2 / 12, m * length**2 / 12 + 0.005])
        model.appendBodyToJoint(jid, pin.Inertia(m, com, Ic), pin.SE3.Identity())
        parent = jid
    return model


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    return pin.exp3(rng.standard_normal(3) * 1.5)


def random_inertia(rng: np.random.Generator) -> pin.Inertia:
    """Physical inertia: principal moments obeying the triangle inequality,
    in rotated axes, with an offset centre of mass."""
    m = 0.2 + 3.0 * rng.random()
    a, b, c = 0.02 + 0.2 * rng.random(3)  # semi-axes of a solid ellipsoid
    principal = m / 5 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = random_rotation(rng)
    return pin.Inertia(m, 0.15 * rng.standard_normal(3), R @ np.diag(principal) @ R.T)


def tree17() -> pin.Model:
    rng = np.random.default_rng(SEED + 2)
    model = pin.Model()
    # Depth-first order: Pinocchio's CRBA and derivatives assume that every
    # subtree occupies a contiguous index range (poe does not).
    parents = [0, 1, 2, 3, 3, 5, 2, 7, 1, 9, 10, 10, 12, 1, 14, 15, 15]
    for i, p in enumerate(parents):
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        joint = (pin.JointModelPrismaticUnaligned(axis) if i % 4 == 2
                 else pin.JointModelRevoluteUnaligned(axis))
        placement = pin.SE3(random_rotation(rng), 0.3 * rng.standard_normal(3))
        jid = model.addJoint(p, joint, placement, f"j{i}")
        model.appendBodyToJoint(jid, random_inertia(rng), pin.SE3.Identity())
    return model


def ur5() -> pin.Model:
    root = subprocess.run([sys.executable, "-m", "cmeel", "cmake"], capture_output=True,
                          text=True, check=True).stdout.strip()
    urdf = Path(root) / "share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    return pin.buildModelFromUrdf(str(urdf))


def record(out: list[str], key: str, values) -> None:
    v = np.asarray(values, dtype=float).ravel()
    out.append(f"{key} {v.size} " + " ".join(f"{x:.17g}" for x in v))


def pose12(M: pin.SE3) -> np.ndarray:
    return np.concatenate([np.asarray(M.rotation).ravel(), np.asarray(M.translation)])


def golden(name: str, model: pin.Model) -> str:
    n = model.nv
    assert model.nq == n, "poe models have one coordinate per joint"
    out = [f"poe-golden 1 {name} pinocchio {pin.__version__} tools/make_golden.py"]
    record(out, "n", [n])
    record(out, "gravity", model.gravity.linear)
    record(out, "parent", [model.parents[i] - 1 for i in range(1, n + 1)])
    record(out, "M", [pose12(model.jointPlacements[i]) for i in range(1, n + 1)])
    record(out, "S", [joint_screw(model.joints[i]) for i in range(1, n + 1)])
    record(out, "inertia", [inertia_params(model.inertias[i]) for i in range(1, n + 1)])
    rng = np.random.default_rng(SEED + n)
    data = model.createData()
    record(out, "states", [STATES])
    for _ in range(STATES):
        q, qd, qdd, tau = (rng.uniform(-1.5, 1.5, n) for _ in range(4))
        record(out, "q", q)
        record(out, "qd", qd)
        record(out, "qdd", qdd)
        record(out, "tau", pin.rnea(model, data, q, qd, qdd))
        pin.computeRNEADerivatives(model, data, q, qd, qdd)
        record(out, "dtau_dq", data.dtau_dq)
        record(out, "dtau_dqd", data.dtau_dv)
        M = pin.crba(model, data, q)
        record(out, "mass", np.triu(M) + np.triu(M, 1).T)
        record(out, "aba_tau", tau)
        record(out, "aba_qdd", pin.aba(model, data, q, qd, tau))
        dqdd_dq, dqdd_dqd, Minv = pin.computeABADerivatives(model, data, q, qd, tau)
        record(out, "aba_dqdd_dq", dqdd_dq)
        record(out, "aba_dqdd_dqd", dqdd_dqd)
        record(out, "aba_minv", np.triu(Minv) + np.triu(Minv, 1).T)
        pin.forwardKinematics(model, data, q)
        record(out, "poses", [pose12(data.oMi[i]) for i in range(1, n + 1)])
        link = n  # the last joint, the deepest of each model
        pin.computeJointJacobians(model, data, q)
        record(out, "jacobian_link", [link - 1])
        record(out, "jac_spatial", twist_rows(pin.getJointJacobian(model, data, link, pin.WORLD)))
        record(out, "jac_body", twist_rows(pin.getJointJacobian(model, data, link, pin.LOCAL)))
        record(out, "jac_world", twist_rows(
            pin.getJointJacobian(model, data, link, pin.LOCAL_WORLD_ALIGNED)))
    return "\n".join(out) + "\n"


def main() -> None:
    outdir = Path(sys.argv[1] if len(sys.argv) > 1 else "data/golden")
    outdir.mkdir(parents=True, exist_ok=True)
    for name, build in (("planar5r", planar5r), ("ur5", ur5), ("tree17", tree17)):
        (outdir / f"{name}.txt").write_text(golden(name, build()))
        print(f"wrote {outdir / name}.txt")


if __name__ == "__main__":
    main()
