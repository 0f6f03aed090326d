"""The rising camel: a closed chain of two planar 3R arms holding
one 55 kg object (data/problems/rising_camel.toml, docs/closed_chains.md),
solved and re-checked outside the optimizer against Pinocchio:

- the loop is closed on a dense grid: Pinocchio's forward kinematics puts
  arm B's hand on the object's grasp frame (position and orientation);
- the torques are those of the cut chain: Pinocchio's RNEA of the open tree
  plus the internal wrench through Pinocchio's frame Jacobians;
- the internal wrench is the best one for the path: an independent weighted
  least squares on the samples (trapezoid weights) finds nearly the same;
- energy: the torques' work equals the potential energy gained (rest to
  rest), Pinocchio's potential energy, and the effort recomputed by the
  trapezoid rule matches the optimizer's Gauss-Legendre effort;
- the effort of the paper's starting point (the object's straight line, arm A
  carrying it alone) falls by more than 10x.

Tolerances: closure 1e-9 m; torques 1e-9 x scale; the trapezoid on 2001
samples against Gauss-Legendre 1e-5 relative; the wrench's least squares on
the samples against poe's at the quadrature nodes 2e-3 x its scale.
"""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, Tuple

import numpy as np
import pytest

import poe
from conftest import assert_close, import_pinocchio

ROOT = Path(__file__).resolve().parents[2]
PROBLEM = ROOT / "data" / "problems" / "rising_camel.toml"
_solved: dict = {}

pytestmark = pytest.mark.skipif(not hasattr(poe._poe_cffi.lib, "poe_opt_solve"),
                                reason="poe built without Ipopt")


def solved() -> Tuple[poe.Problem, poe.Result]:
    if not _solved:
        p = poe.Problem.from_toml(PROBLEM)
        _solved["p"], _solved["r"] = p, p.solve(rate=1000.0)
    return _solved["p"], _solved["r"]


def pin_model() -> Tuple[Any, Any, Any]:
    pin = import_pinocchio()
    model = pin.buildModelFromUrdf(str(ROOT / "data" / "models" / "camel.urdf"))
    return pin, model, model.createData()


def test_solves_and_cuts_the_effort() -> None:
    p, r = solved()
    assert r.success, r.status
    none, best = p.initial_effort("none"), p.initial_effort()
    assert r.initial_effort == pytest.approx(best, rel=1e-12)
    assert best < none
    assert r.effort < 0.1 * none, (r.effort, none)
    assert r.effort < best  # the path itself improves on the straight line
    assert r.control_points.shape == (10, 3) and r.wrench.shape == (r.t.size, 3)
    start, goal = np.array([0.0, 0.3, 0.0]), np.array([0.0, 1.45, 0.0])
    assert_close(r.control_points[0], start, "object path start")
    assert_close(r.control_points[-1], goal, "object path goal")


def test_loop_closed_on_a_dense_grid() -> None:
    pin, model, data = pin_model()
    _, r = solved()
    order = [model.getJointId(n) - 1 for n in r.joint_names]
    grasp, hand = model.getFrameId("object_grasp_b"), model.getFrameId("b_hand")
    worst_p = worst_R = 0.0
    for q in r.q:
        qp = np.zeros(model.nq)
        qp[order] = q
        pin.framesForwardKinematics(model, data, qp)
        A, B = data.oMf[grasp], data.oMf[hand]
        worst_p = max(worst_p, float(np.abs(A.translation - B.translation).max()))
        worst_R = max(worst_R, float(np.abs(A.rotation - B.rotation).max()))
    assert worst_p < 1e-9 and worst_R < 1e-9, (worst_p, worst_R)


def wrench_jacobians(pin: Any, model: Any, data: Any, q: np.ndarray,
                     order: list) -> Tuple[np.ndarray, np.ndarray]:
    """The generalized forces of a unit planar wrench (fx, fz, my) at the cut,
    on the object (arm A's tree) and on arm B's hand: (n, 3) each."""
    qp = np.zeros(model.nq)
    qp[order] = q
    pin.computeJointJacobians(model, data, qp)
    pin.framesForwardKinematics(model, data, qp)
    out = []
    for frame in ("object_grasp_b", "b_hand"):
        J = pin.getFrameJacobian(model, data, model.getFrameId(frame),
                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:, order]
        out.append(np.stack([J[0], J[2], J[4]], axis=1))  # vx, vz, wy rows
    return out[0], out[1]


def test_torques_against_pinocchio() -> None:
    pin, model, data = pin_model()
    _, r = solved()
    order = [model.getJointId(n) - 1 for n in r.joint_names]
    for k in range(0, r.t.size, 50):
        qp, vp, ap = (np.zeros(model.nq) for _ in range(3))
        qp[order], vp[order], ap[order] = r.q[k], r.qd[k], r.qdd[k]
        tau = pin.rnea(model, data, qp, vp, ap)[order]
        DA, DB = wrench_jacobians(pin, model, data, r.q[k], order)
        expected = tau - DA @ r.wrench[k] + DB @ r.wrench[k]
        assert_close(r.tau[k], expected, f"closed-chain torque at t = {r.t[k]:.3f}")


def test_internal_wrench_is_the_least_squares_optimum() -> None:
    pin, model, data = pin_model()
    p, r = solved()
    order = [model.getJointId(n) - 1 for n in r.joint_names]
    m, T = p.control_points, r.duration
    basis = poe.BSpline(p.degree, np.eye(m), T).sample(r.t)[0]  # (N, m)
    w = np.full(r.t.size, r.t[1] - r.t[0])
    w[[0, -1]] /= 2
    rows, rhs = [], []
    for k in range(r.t.size):
        qp, vp, ap = (np.zeros(model.nq) for _ in range(3))
        qp[order], vp[order], ap[order] = r.q[k], r.qd[k], r.qdd[k]
        tau0 = pin.rnea(model, data, qp, vp, ap)[order]
        DA, DB = wrench_jacobians(pin, model, data, r.q[k], order)
        D = DB - DA  # tau = tau0 + D w(t)
        rows.append(np.sqrt(w[k]) * np.kron(basis[k], D))
        rhs.append(-np.sqrt(w[k]) * tau0)
    W = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0].reshape(m, 3)
    wrench_ls = basis @ W
    assert_close(r.wrench, wrench_ls, "internal wrench vs least squares", tol=2e-3)


def trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum((y[1:] + y[:-1]) * np.diff(t)) / 2)


def test_energy_and_effort() -> None:
    pin, model, data = pin_model()
    p, r = solved()
    order = [model.getJointId(n) - 1 for n in r.joint_names]

    def potential(q: np.ndarray) -> float:
        qp = np.zeros(model.nq)
        qp[order] = q
        return float(pin.computePotentialEnergy(model, data, qp))

    power = np.sum(r.tau * r.qd, axis=1)
    work = trapezoid(power, r.t)
    gain = potential(r.q[-1]) - potential(r.q[0])
    assert work == pytest.approx(gain, rel=1e-5), (work, gain)
    effort = trapezoid(0.5 * np.sum(r.tau**2, axis=1), r.t)
    assert effort == pytest.approx(r.effort, rel=1e-5)


def test_result_round_trip(tmp_path: Path) -> None:
    _, r = solved()
    r.save(tmp_path / "camel.npz")
    back = poe.Result.load(tmp_path / "camel.npz")
    np.testing.assert_array_equal(back.wrench, r.wrench)
    np.testing.assert_array_equal(back.control_points, r.control_points)


def test_no_replay_for_closed_chains() -> None:
    p, r = solved()
    with pytest.raises(poe.ProblemError, match="closed chain"):
        p.playback.verify(r)


@pytest.mark.parametrize("change, message", [
    ({"arm_a": ["a_shoulder", "a_elbow"]}, "expected 3"),
    ({"arm_b": ["b_shoulder", "b_elbow", "nope"]}, "no joint named 'nope'"),
    ({"elbow_a": 0}, "elbow_a = 0 is not 1 or -1"),
    ({"object": "b_hand"}, "not fixed to the link"),
    ({"start": [0.0, 0.3]}, r"start = \[0.0, 0.3\] is not \[x, z, angle\]"),
    ({"goal": [0.0, float("nan"), 0.0]}, "not a finite number"),
    ({"internal_wrench": "some"}, 'is not "best" or "none"'),
    ({"elbow_margin": 2.0}, "elbow_margin = 2.0 is not below 1.5708"),
    ({"arm_a": ["a_elbow", "a_shoulder", "a_wrist"]}, "must be a chain"),
])
def test_bad_closed_chain(change: dict, message: str) -> None:
    import tomllib
    spec = tomllib.loads(PROBLEM.read_text())
    spec["closed_chain"].update(change)
    with pytest.raises(poe.ProblemError, match=message):
        problem = poe.Problem.from_dict(spec, PROBLEM.parent)
        problem.solve()


def test_unreachable_goal() -> None:
    import tomllib
    spec = tomllib.loads(PROBLEM.read_text())
    spec["closed_chain"]["goal"] = [0.0, 3.0, 0.0]
    with pytest.raises(poe.ProblemError, match="reach"):
        poe.Problem.from_dict(spec, PROBLEM.parent).solve()


def test_limited_memory_hessian_and_newton_refused() -> None:
    """hessian.c's Hessians know the joint control points, not the object's
    path: a closed chain solves with L-BFGS, and asking for Newton's is an
    error with the reason, before any iteration."""
    _, r = solved()
    assert r.hessian == "limited-memory"
    spec = tomllib.loads(PROBLEM.read_text())
    spec.setdefault("solver", {})["hessian"] = "newton"
    p = poe.Problem.from_dict(spec, PROBLEM.parent, "camel-newton")
    with pytest.raises(poe.ProblemError, match="closed chains"):
        p.solve()
