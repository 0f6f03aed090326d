"""The paper's examples: each problem of data/problems is solved
again and compared with its golden (data/golden/motions, regenerated only by
`make golden`), and the solution is re-checked outside the optimizer: the
boundary conditions, the joint limits, the velocity and torque limits on a
2 kHz grid with Pinocchio's torques (and Result.dense_violation against
them), the Cartesian constraint, and the effort recomputed with
Pinocchio's torques and the trapezoid rule.

Tolerances: control points to 1e-3 rad and costs to 1e-5 relative against
the golden (a converged optimum to tol 1e-8 is reproducible to far better
on one machine; the margin is for other compilers and CPUs); velocity
limits (by the hull: at every instant) to 1e-6 and torque limits (refined on
a dense grid) to 1e-4 of the limit at 2 kHz; the
effort to 1e-4 relative (Gauss-Legendre against a 20001-sample trapezoid of
an independent torque, smoothed Coulomb friction included).
"""
from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

import poe
from conftest import import_pinocchio

ROOT = Path(__file__).resolve().parents[2]

PROBLEMS = ["weightlifter", "weightlifter_free_start", "puma_1dof", "puma_3dof", "puma_6dof"]
#: The shipped problems with velocity or torque limits.
LIMITED = ["puma_1dof", "puma_3dof", "puma_6dof", "humanoid_dumbbell", "ur5_move"]
_solved: Dict[str, poe.Result] = {}


def solve(name: str) -> poe.Result:
    if name not in _solved:
        _solved[name] = poe.Problem.from_toml(ROOT / "data" / "problems" / f"{name}.toml").solve()
    return _solved[name]


def golden(name: str) -> dict:
    return json.loads((ROOT / "data" / "golden" / "motions" / f"{name}.json").read_text())


@pytest.mark.parametrize("name", PROBLEMS)
def test_reproduces_golden(name: str) -> None:
    r, g = solve(name), golden(name)
    assert r.success, f"{name}: {r.status}"
    assert abs(r.cost - g["cost"]) <= 1e-5 * abs(g["cost"]), (name, r.cost, g["cost"])
    err = np.abs(r.control_points - np.array(g["control_points"])).max()
    assert err <= 1e-3, f"{name}: control points differ from the golden by {err:.2e}"
    assert abs(r.duration - g["duration"]) <= 1e-3 * g["duration"]
    assert abs(r.payload - g["payload"]) <= 1e-3 * max(1.0, g["payload"])


@pytest.mark.parametrize("name", PROBLEMS)
def test_solution_rechecked(name: str) -> None:
    """Boundary conditions, limits on a dense grid, the effort by Pinocchio."""
    path = ROOT / "data" / "problems" / f"{name}.toml"
    recheck(name, path, tomllib.loads(path.read_text()), poe.Problem.from_toml(path), solve(name))


def recheck(name: str, path: Path, spec: dict, problem: poe.Problem, r: poe.Result) -> None:
    """test_solution_rechecked's checks of the solution r of problem (spec,
    read from path)."""
    from tools import make_golden_motions as mgm  # Pinocchio at import
    import_pinocchio()
    model, names = problem.model, problem.model.joint_names
    spline = r.spline()
    # rest at both ends, fixed ends where they are fixed
    q0, qd0, qdd0 = spline.sample(0.0)
    q1, qd1, qdd1 = spline.sample(r.duration)
    assert np.abs(qd0).max() < 1e-9 and np.abs(qd1).max() < 1e-9
    if r.degree == 5:
        assert np.abs(qdd0).max() < 1e-9 and np.abs(qdd1).max() < 1e-9
    if not spec["trajectory"].get("free_start"):
        np.testing.assert_allclose(q0, problem.q_start, atol=1e-12)
    if not spec["trajectory"].get("free_end"):
        np.testing.assert_allclose(q1, problem.q_end, atol=1e-12)
    # the limits on a 2 kHz grid
    pin_model = mgm.pinocchio_model(path, spec, r.payload)
    check_limits_at_2khz(name, problem, spec, r, pin_model)
    t = np.linspace(0.0, r.duration, 2001)
    q = spline.sample(t)[0]
    assert (q >= model.lower - 1e-9).all() and (q <= model.upper + 1e-9).all()
    # locked joints do not move
    for j in spec["trajectory"].get("locked", []):
        k = names.index(j)
        assert np.ptp(q[:, k]) < 1e-12, f"{name}: locked joint {j} moves"
    # the effort again: Pinocchio's torques, the trapezoid rule
    tf = np.linspace(0.0, r.duration, 20001)
    tauf = mgm.pinocchio_torque(pin_model, spec, names, *spline.sample(tf))
    effort = float(np.trapezoid(0.5 * (tauf ** 2).sum(axis=1), tf))
    assert abs(effort - r.effort) <= 1e-4 * effort, (name, r.effort, effort)
    # the sampled torques of the result are these torques
    tr = mgm.pinocchio_torque(pin_model, spec, names, r.q, r.qd, r.qdd)
    np.testing.assert_allclose(r.tau, tr, rtol=1e-9, atol=1e-9 * np.abs(tr).max())


def excess(values: np.ndarray, limit: np.ndarray) -> float:
    """The largest |value_j| / limit_j - 1 over the joints with a limit (0
    when within), as Result.dense_violation states it."""
    on = limit > 0
    return max(0.0, float((np.abs(values[:, on]) / limit[on]).max() - 1)) if on.any() else 0.0


def check_limits_at_2khz(name: str, problem: poe.Problem, spec: dict, r: poe.Result,
                         pin_model: object) -> None:
    """The velocity and torque limits of the problem on the 2 kHz samples,
    the torques by Pinocchio's RNEA (and the drive terms), and poe's
    dense_violation the same."""
    from tools import make_golden_motions as mgm
    s = problem.c.settings
    t = np.linspace(0.0, r.duration, int(np.ceil(2000 * r.duration)) + 1)
    q, qd, qdd = r.spline().sample(t)
    tau = mgm.pinocchio_torque(pin_model, spec, problem.model.joint_names, q, qd, qdd)
    velocity, torque = excess(qd, s.velocity_limit), excess(tau, s.torque_limit)
    assert velocity <= 1e-6, f"{name}: |qd| beyond its limit by {velocity:.3g} at 2 kHz"
    assert torque <= 1e-4, f"{name}: |tau| beyond its limit by {torque:.3g} at 2 kHz"
    if s.velocity_limit.any():
        assert abs(r.dense_violation["velocity"] - velocity) <= 1e-7, (name, r.dense_violation)
    if s.torque_limit.any():
        assert abs(r.dense_violation["torque"] - torque) <= 1e-7, (name, r.dense_violation)


@pytest.mark.parametrize("name", LIMITED)
def test_limits_hold_at_2khz(name: str) -> None:
    """Every shipped problem with limits: its 2 kHz samples within them
    (Pinocchio's torques, not poe's)."""
    from tools import make_golden_motions as mgm
    import_pinocchio()
    path = ROOT / "data" / "problems" / f"{name}.toml"
    spec = tomllib.loads(path.read_text())
    r = solve(name)
    assert r.success and r.refined, (name, r.status, r.refined)
    check_limits_at_2khz(name, poe.Problem.from_toml(path), spec, r,
                         mgm.pinocchio_model(path, spec, r.payload))


def test_weightlifter_cuts_the_effort_and_unloads_the_back() -> None:
    """The paper's claim: an order of magnitude less effort than the improper
    lift, the back (hip) torque at the start much reduced."""
    r = solve("weightlifter")
    assert r.initial_effort >= 10 * r.effort, (r.initial_effort, r.effort)
    problem = poe.Problem.from_toml(ROOT / "data" / "problems" / "weightlifter.toml")
    hip = problem.model.joint_names.index("hip")
    m = r.control_points.shape[0]
    s, e = problem.q_start, problem.q_end
    rows = [s, s] + [s + (e - s) * k / (m - 3) for k in range(1, m - 3)] + [e, e]
    guess = poe.BSpline(3, np.array(rows), r.duration)
    tau0 = problem.playback.torque(*guess.sample(0.0))
    assert abs(r.tau[0, hip]) < 0.2 * abs(tau0[hip]), (r.tau[0, hip], tau0[hip])


def test_weightlifter_free_start_keeps_the_hands_on_the_bar() -> None:
    pin = import_pinocchio()
    spec = tomllib.loads((ROOT / "data" / "problems" / "weightlifter_free_start.toml").read_text())
    r = solve("weightlifter_free_start")
    assert r.initial_effort >= 10 * r.effort
    model = pin.buildModelFromUrdf(str(ROOT / "data" / "models" / "weightlifter.urdf"))
    data = model.createData()
    pin.framesForwardKinematics(model, data, r.q[0])
    bar = data.oMf[model.getFrameId("barbell")].translation
    target = np.array(spec["cartesian"][0]["position"])
    assert np.abs(bar[[0, 2]] - target[[0, 2]]).max() < 1e-6, (bar, target)
    lo, hi = spec["trajectory"]["duration_bounds"]
    assert lo <= r.duration <= hi


def test_puma_payload_grows_as_joints_are_freed() -> None:
    """Table 1: more free joints lift more, all beyond the rated 20 kg."""
    p1, p3, p6 = (solve(f"puma_{c}").payload for c in ("1dof", "3dof", "6dof"))
    assert 20 < p1 < p3 < p6, (p1, p3, p6)
    for c in ("1dof", "3dof", "6dof"):
        r = solve(f"puma_{c}")
        assert r.cost < r.initial_cost and r.duration < 20.0


def test_finite_difference_gradients_reach_the_same_optimum() -> None:
    spec = tomllib.loads((ROOT / "data" / "problems" / "weightlifter.toml").read_text())
    spec["solver"]["gradient"] = "finite-difference"
    r = poe.Problem.from_dict(spec, ROOT / "data" / "problems").solve()
    exact = solve("weightlifter")
    assert r.success and abs(r.cost - exact.cost) <= 1e-4 * exact.cost, (r.cost, exact.cost)


def test_puma_lbfgs_reaches_the_golden_or_a_worse_optimum() -> None:
    """The paper's method, L-BFGS (the default), on the Puma files, which ask
    for Newton's Hessian: with all six joints free it reaches the golden's
    optimum, re-checked as test_solution_rechecked does; with joint 4 alone
    the same optimum to 1e-5 (the refinement's rows differ: each solve holds
    the torques to 1e-4 of their limits, not the same rows)."""
    for name in ("puma_6dof", "puma_1dof"):
        path = ROOT / "data" / "problems" / f"{name}.toml"
        spec = tomllib.loads(path.read_text())
        assert spec["solver"]["hessian"] == "auto"
        spec["solver"]["hessian"] = "limited-memory"
        problem = poe.Problem.from_dict(spec, path.parent, str(path))
        r, g, newton = problem.solve(), golden(name), solve(name)
        assert newton.hessian == "newton" and r.hessian == "limited-memory"
        assert r.status == "Solve_Succeeded", (name, r.status)
        if name == "puma_6dof":
            assert abs(r.cost - g["cost"]) <= 1e-7 * abs(g["cost"]), (r.cost, g["cost"])
            assert np.abs(r.control_points - np.array(g["control_points"])).max() <= 1e-3
            assert newton.iterations < r.iterations, (newton.iterations, r.iterations)
            recheck(f"{name}, L-BFGS", path, spec, problem, r)
        else:
            assert abs(r.cost - g["cost"]) <= 1e-5 * abs(g["cost"]), (r.cost, g["cost"])
