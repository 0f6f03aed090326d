"""Motion problems on models with mimic joints: the problem plans the
independent joints; the optimizer holds each mimic's control points the
affine image of its master's (libpoe/opt/term_mimic_rows.c) and puts the
mimic's torque on its master (libpoe/opt/mimic.c). Against references: the
tree's B-splines (the optimizer's own control points, by scipy) obey the
relation on a 2 kHz grid; the torques are G^T of Pinocchio's RNEA on the
whole tree and Pinocchio's mimic model's; a torque limit holds on G^T tau.
The derivatives of the coupling are checked against central differences
in tests/opt/test_nlp.c (mimic_features). Then the errors for a mimic
joint named where a planned joint is expected."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Dict, Tuple

import numpy as np
import pytest
from scipy.interpolate import BSpline

import poe
from poe._poe_cffi import ffi, lib
from conftest import assert_close, import_pinocchio, run_cli

RATE = 2000.0


def _link(name: str) -> str:
    return (f'<link name="{name}"><inertial><origin xyz="0.02 0 0.15"/><mass value="1.5"/>'
            '<inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.01"/>'
            '</inertial></link>\n')


def _joint(name: str, parent: str, child: str, extra: str = "") -> str:
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>'
            f'<limit lower="-2" upper="2" velocity="4" effort="60"/>{extra}</joint>\n')


MIMIC = '<mimic joint="b" multiplier="0.5" offset="0.1"/>'
# A planar arm whose last joint "c" follows the elbow "b": q_c = 0.5 q_b + 0.1.
ARM = ('<?xml version="1.0"?>\n<robot name="arm">\n' + "".join(map(_link, ("base", "l1", "l2",
       "l3"))) + _joint("a", "base", "l1") + _joint("b", "l1", "l2") +
       _joint("c", "l2", "l3", MIMIC) + "</robot>\n")


def arm_spec(tmp_path: Path, **limits: Any) -> Dict[str, Any]:
    (tmp_path / "arm.urdf").write_text(ARM)
    return {"model": {"urdf": "arm.urdf"}, "start": {"q": {"a": 0.0, "b": 0.0}},
            "goal": {"q": {"a": 0.8, "b": -0.6}}, "limits": limits,
            "trajectory": {"duration": 1.0, "control_points": 8}}


def tree_motion(problem: poe.Problem) -> Tuple[BSpline, float]:
    """The optimizer's own B-splines of every tree joint (mimics included)
    at its solution, by scipy."""
    x, out = problem.c.solve(lambda *_: True)
    assert out.status == "Solve_Succeeded"
    n, m = len(problem.model.tree_joint_names), problem.control_points
    P, T, mass = np.zeros((m, n)), ffi.new("double *"), ffi.new("double *")
    assert lib.poe_opt_decode(problem.c.pb, ffi.from_buffer("double[]", x),
                              ffi.from_buffer("double[]", P), T, mass) == lib.POE_OK
    p = problem.degree
    knots = np.r_[np.zeros(p), np.linspace(0, 1, m - p + 1), np.ones(p)]
    return BSpline(knots, P, p), float(T[0])


def check_tree_follows(problem: poe.Problem) -> None:
    """q, qd, qdd of each mimic against its master's on the 2 kHz grid."""
    spline, T = tree_motion(problem)
    names = problem.model.tree_joint_names
    s = np.linspace(0, 1, int(RATE * T) + 1)
    for mimic, (master, a, b) in problem.model.mimic_joints.items():
        i, k = names.index(mimic), names.index(master)
        for order, offset in ((0, b), (1, 0.0), (2, 0.0)):
            y = spline.derivative(order)(s) if order else spline(s)
            gap = np.abs(y[:, i] - a * y[:, k] - offset).max()
            assert gap <= 1e-9 * (1 + np.abs(y[:, k]).max()), \
                f"{mimic} = {a:g} {master} + {offset:g}, derivative {order}: off by {gap:.3g}"


def tree_torques(model: poe.Model, pin_tree: Any, q: np.ndarray, qd: np.ndarray,
                 qdd: np.ndarray) -> np.ndarray:
    """G^T RNEA_tree(G q + b, G qd, G qdd) by Pinocchio on the whole tree
    (its joints, without the mimic elements, in the tree's order)."""
    pin = import_pinocchio()
    G, b = model.coupling
    data = pin_tree.createData()
    order = [pin_tree.joints[pin_tree.getJointId(name)].idx_v
             for name in model.tree_joint_names]
    out = []
    for qi, vi, ai in zip(q @ G.T + b, qd @ G.T, qdd @ G.T):
        y = [np.zeros(pin_tree.nv) for _ in range(3)]
        for dst, src in zip(y, (qi, vi, ai)):
            dst[order] = src
        out.append(pin.rnea(pin_tree, data, *y)[order])
    return np.array(out) @ G


def test_a_planar_arm_with_a_mimic_joint(tmp_path: Path) -> None:
    pin = import_pinocchio()
    free = poe.Problem.from_dict(arm_spec(tmp_path), tmp_path, "arm.toml")
    r = free.solve()
    assert r.status == "Solve_Succeeded" and r.joint_names == ("a", "b")
    tau_b = np.abs(r.tau[:, 1]).max()
    # the elbow's torque (the mimic's on it) limited below what it needs freely
    limit = round(0.8 * tau_b, 3)
    p = poe.Problem.from_dict(arm_spec(tmp_path, torque={"a": 60.0, "b": limit}), tmp_path,
                              "arm.toml")
    r = p.solve(rate=RATE)
    assert r.status == "Solve_Succeeded"
    check_tree_follows(p)
    model = p.model
    tree = pin.buildModelFromXML(ARM.replace(MIMIC, ""))
    every = slice(None, None, 25)
    q, qd, qdd = r.q[every], r.qd[every], r.qdd[every]
    assert_close(r.tau[every], tree_torques(model, tree, q, qd, qdd),
                 "the plan's torques vs G^T Pinocchio's RNEA on the tree", 1e-9)
    pm = pin.buildModelFromXML(ARM, mimic=True)
    pd = pm.createData()
    iv = [pm.joints[pm.getJointId(name)].idx_v for name in model.joint_names]
    for k in range(q.shape[0]):
        y = [np.zeros(pm.nv) for _ in range(3)]
        for dst, src in zip(y, (q[k], qd[k], qdd[k])):
            dst[iv] = src
        qp = np.zeros(pm.nq)
        qp[iv] = q[k]
        assert_close(r.tau[every][k], pin.rnea(pm, pd, qp, y[1], y[2])[iv],
                     f"the plan's torques vs Pinocchio's mimic model at sample {k}", 1e-9)
    # the limit holds on the 2 kHz grid (by Pinocchio), and binds
    dense = np.abs(tree_torques(model, tree, r.q, r.qd, r.qdd)[:, 1]).max()
    assert limit * (1 - 1e-3) <= dense <= limit * (1 + 1e-3), (dense, limit)
    assert r.dense_violation.get("torque", 0.0) <= 1e-3


def test_panda_fingers(robots: Path) -> None:
    """example-robot-data's Panda: panda_finger_joint2 mimics
    panda_finger_joint1; the fingers open while the arm moves."""
    pin = import_pinocchio()
    urdf = robots / "panda_description" / "urdf" / "panda.urdf"
    spec = {"model": {"urdf": str(urdf)},
            "start": {"q": {"panda_joint4": -1.5, "panda_joint6": 1.5,
                            "panda_finger_joint1": 0.01}},
            "goal": {"q": {"panda_joint1": 0.5, "panda_joint2": 0.3, "panda_joint4": -1.2,
                           "panda_joint6": 1.5, "panda_finger_joint1": 0.035}},
            "trajectory": {"duration": 1.0, "control_points": 6}}
    p = poe.Problem.from_dict(spec, ".", "panda.toml")
    assert "panda_finger_joint2" not in p.model.joint_names
    r = p.solve()
    assert r.status == "Solve_Succeeded"
    check_tree_follows(p)
    tree = pin.buildModelFromUrdf(str(urdf))
    every = slice(None, None, 20)
    assert_close(r.tau[every], tree_torques(p.model, tree, r.q[every], r.qd[every],
                                            r.qdd[every]),
                 "Panda's plan torques vs G^T Pinocchio's RNEA on the tree", 1e-8)


def test_poe_solve_plans_the_independent_joints(tmp_path: Path) -> None:
    """`poe solve --verify` on a problem file of the arm: the result has the
    independent joints, and the forward simulation follows the plan."""
    spec = arm_spec(tmp_path)
    (tmp_path / "arm.toml").write_text(
        '[model]\nurdf = "arm.urdf"\n[start]\nq = { a = 0.0, b = 0.0 }\n'
        '[goal]\nq = { a = 0.8, b = -0.6 }\n[trajectory]\nduration = 1.0\n'
        f'control_points = {spec["trajectory"]["control_points"]}\n')
    run = run_cli("solve", tmp_path / "arm.toml", "-o", tmp_path / "arm.npz", "--verify")
    assert run.code == 0, run.err
    saved = np.load(tmp_path / "arm.npz")
    assert [str(s) for s in saved["joint_names"]] == ["a", "b"]
    assert saved["q"].shape[1] == 2
    # the planned torques replayed open loop through the coupled forward dynamics
    drift = re.findall(r"^ +([ab]) +max ([0-9.e+-]+)", run.out, re.M)
    assert [j for j, _ in drift] == ["a", "b"] and max(float(d) for _, d in drift) < 1e-6, run.out


FOLLOWS = r"'c' is a mimic joint: it follows 'b' \(q = 0.5 q_b \+ 0.1\), so a problem does " \
          r"not plan it; plan 'b' instead"


@pytest.mark.parametrize("table,key,value,where", [
    ("start", "q", {"a": 0.0, "c": 0.1}, r"\[start\] q\.c"),
    ("goal", "q", {"a": 0.8, "b": -0.6, "c": 0.2}, r"\[goal\] q\.c"),
    ("limits", "torque", {"c": 5.0}, r"\[limits\] torque\.c"),
    ("cost", "weights", {"c": 2.0}, r"\[cost\] weights\.c"),
    ("model", "passive", ["c"], r"\[model\] passive"),
])
def test_a_mimic_joint_named_as_a_planned_one(tmp_path: Path, table: str, key: str, value: Any,
                                              where: str) -> None:
    spec = arm_spec(tmp_path)
    spec.setdefault(table, {})[key] = value
    with pytest.raises(poe.ProblemError, match=f"^arm.toml: {where}: {FOLLOWS}$"):
        poe.Problem.from_dict(spec, tmp_path, "arm.toml")


def test_a_list_per_joint_counts_the_planned_joints(tmp_path: Path) -> None:
    spec = arm_spec(tmp_path)
    spec["goal"]["q"] = [0.8, -0.6, 0.2]
    with pytest.raises(poe.ProblemError, match=r"\[goal\] q = \[0.8, -0.6, 0.2\] has 3 values, "
                                               r"the model has 2 joints \(a, b\)"):
        poe.Problem.from_dict(spec, tmp_path, "arm.toml")


def test_what_does_not_take_mimic_joints(tmp_path: Path) -> None:
    spec = arm_spec(tmp_path)
    spec["model"]["passive"] = ["a"]
    with pytest.raises(poe.ProblemError, match=r'^arm.toml: \[trajectory\] passive = "integrate" '
                                               r'\(the default with passive joints; "constrain" '
                                               r'takes them\) does not take mimic joints \(c\)$'):
        poe.Problem.from_dict(spec, tmp_path, "arm.toml")
