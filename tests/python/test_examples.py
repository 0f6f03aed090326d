"""The paper's further examples at reduced size: the diver (passive joints
integrated), the humanoid (a tree), and the forward-simulation check of the
diver and the weightlifter: the planned torques played back open loop by an
independent integration (ABA, RK4) reproduce the planned motion.

Tolerances: passive torques 1e-8 relative to the actuated ones (they are 0
by construction, up to rounding); the diver's simulated pitch at T within
0.05 rad of the plan and every joint within 0.1 rad; the weightlifter,
whose stance is unstable (errors grow about e^(24 t) at the end), replayed
with a 62.5 us step, within 0.01 rad.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

import poe
from conftest import import_pinocchio

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "data" / "problems"


def reduced(name: str, **changes: dict) -> poe.Problem:
    spec = tomllib.loads((PROBLEMS / f"{name}.toml").read_text())
    for table, values in changes.items():
        spec.setdefault(table, {}).update(values)
    return poe.Problem.from_dict(spec, PROBLEMS, f"{name} (reduced)")


def test_diver_somersaults_with_zero_passive_torque() -> None:
    import_pinocchio()
    from tools import make_golden_motions as mgm  # Pinocchio's RNEA, joints mapped by name
    problem = reduced("diver", trajectory={"control_points": 10})
    r = problem.solve()
    assert r.success, r.status
    assert r.cost < 1e-3 * r.initial_cost
    pitch = problem.model.joint_names.index("pitch")
    assert abs(r.q[-1, pitch] - 3 * np.pi) < 0.05, r.q[-1, pitch]
    # Pinocchio's RNEA on the plan: the passive joints take no torque
    spec = tomllib.loads((PROBLEMS / "diver.toml").read_text())
    model = mgm.pinocchio_model(PROBLEMS / "diver.toml", spec, 0.0)
    tau = mgm.pinocchio_torque(model, spec, problem.model.joint_names, r.q, r.qd, r.qdd)
    passive = np.array(problem.passive)
    assert np.abs(tau[:, passive]).max() < 1e-8 * np.abs(tau[:, ~passive]).max()
    np.testing.assert_allclose(tau[:, ~passive], r.tau[:, ~passive], atol=1e-8)
    # the start is the takeoff state of the file
    np.testing.assert_allclose(r.qd[0, passive], [1.0, 5.0, 4.0], atol=1e-12)
    v = problem.playback.verify(r)
    assert v["final_deviation"][pitch] < 0.05, v["final_deviation"]
    assert v["max_deviation"].max() < 0.1, v["max_deviation"]


def test_weightlifter_plan_replays() -> None:
    problem = poe.Problem.from_toml(PROBLEMS / "weightlifter.toml")
    r = problem.solve()
    v = problem.playback.verify(r, dt=6.25e-5)
    assert v["max_deviation"].max() < 0.01, v["max_deviation"]


def test_humanoid_tree_lifts_the_dumbbell() -> None:
    problem = reduced("humanoid_dumbbell", trajectory={"control_points": 6},
                      limits={"check_points": 20})
    r = problem.solve()
    assert r.success, r.status
    assert r.cost < r.initial_cost
    m, names = problem.model, problem.model.joint_names
    np.testing.assert_allclose(r.q[-1], problem.q_end, atol=1e-12)
    t = np.linspace(0.0, r.duration, 10 * 19 + 1)  # 10x the check times
    q, qd, qdd = r.spline().sample(t)
    tau = problem.playback.torque(q, qd, qdd, r.payload)
    assert (q >= m.lower - 1e-9).all() and (q <= m.upper + 1e-9).all()
    assert (np.abs(qd) <= 1.01 * m.velocity_limit).all()
    assert (np.abs(tau) <= 1.01 * m.effort_limit).all()
    # the left arm and the head move with the optimum, not by a script
    moved = [names[j] for j in range(m.nq) if names[j].startswith(("l_", "neck"))
             and np.ptp(q[:, j]) > 1e-3]
    assert moved, "the left arm and the head stayed still"
