"""Problem files with [[loop]] (docs/closed_chains.md), solved and checked
against Pinocchio: the loops closed on a 2 kHz resampling, the torques
those of Pinocchio's RNEA plus the cut wrenches through Pinocchio's frame
Jacobians (to 1e-9 x scale), the planned torques played back through the
constrained forward dynamics (verify, drift under 1e-3 rad). The five-bar
pick and place (data/problems/fivebar_pick_place.toml): passive torques
zero, torque limits, the replay open loop; the rising camel
(rising_camel.toml): the optimum of the paper's example; two arms carrying
a box (dual_arm_box.toml, a 6-D loop), and the heaviest box they can lift
(dual_arm_payload.toml); these unstable open loop, the replay restarted
from the plan every e-folding time. Then the refinement
of the loop rows, the problem file's errors and the CLI."""
from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import poe
from conftest import PinRef, assert_close, import_pinocchio

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "data" / "problems"
FIVEBAR = PROBLEMS / "fivebar_pick_place.toml"


@pytest.fixture(scope="module")
def spec() -> Dict[str, Any]:
    return tomllib.loads(FIVEBAR.read_text())


@pytest.fixture(scope="module")
def solved() -> tuple:
    p = poe.Problem.from_toml(FIVEBAR)
    return p, p.solve()


def problem(spec: Dict[str, Any], **changes: Any) -> poe.Problem:
    """The five-bar with the keys of `changes` (a table's keys updated; a
    list, the [[loop]] array, replaced)."""
    s = copy.deepcopy(spec)
    for table, body in changes.items():
        if isinstance(body, dict):
            s.setdefault(table, {}).update(body)
        else:
            s[table] = body
    return poe.Problem.from_dict(s, FIVEBAR.parent, "fivebar-test")


def pinocchio_check(p: poe.Problem, r: poe.Result, path: Path, rate: float = 2000.0) -> None:
    """The solution against Pinocchio: the loops closed on a dense
    resampling of the B-splines (Pinocchio's frame placements, the held
    components within each loop's tolerance), and the torques those of
    Pinocchio's RNEA (the payload on its link) plus the cut wrenches
    through its frame Jacobians, tau = RNEA_pin(q, qd, qdd) + sum
    (J_B - J_A)^T w (v, w rows, base axes)."""
    pin = import_pinocchio()
    from tools import make_golden_motions as mgm  # Pinocchio's model, the payload on its link
    pm = mgm.pinocchio_model(path, dict(p.spec), r.payload)
    ref, data = PinRef(p.model, pm), pm.createData()
    loops = p.settings.loops
    ids = [tuple(pm.getFrameId(f) for f in loop.frames) for loop in loops]
    q_dense = r.spline().sample(np.linspace(0.0, r.duration, int(rate * r.duration) + 1))[0]
    for i, loop in enumerate(loops):
        held, worst = loop.held(), 0.0
        for q in q_dense:
            pin.framesForwardKinematics(pm, data, ref.q(q))
            A, B = data.oMf[ids[i][0]], data.oMf[ids[i][1]]
            e = np.concatenate([B.translation - A.translation,
                                pin.log3(B.rotation @ A.rotation.T)])
            worst = max(worst, float(np.abs(e[held]).max()))
        assert worst <= p.settings.loop_tolerance[i], (
            f"{loop.label()} opens by {worst:.3g} on the {rate:g} Hz grid (Pinocchio)")
    for k in range(0, r.t.size, 7):
        q = ref.q(r.q[k])
        tau = ref.back(pin.rnea(pm, data, q, ref.v(r.qd[k]), ref.v(r.qdd[k])))
        pin.computeJointJacobians(pm, data, q)
        pin.framesForwardKinematics(pm, data, q)
        for i, (ia, ib) in enumerate(ids):
            J = [pin.getFrameJacobian(pm, data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                 for f in (ia, ib)]
            tau = tau + ((J[1] - J[0]).T @ r.loop_wrench[k, i])[ref.iv]
        assert_close(r.tau[k], tau, f"torques at t = {r.t[k]:.3f} vs RNEA_pin + J_c^T w")


def test_fivebar_closes_and_its_torques_are_pinocchios(solved: tuple) -> None:
    p, r = solved
    assert r.success, r.status
    assert r.loop_gap <= 1e-6, f"the loop opens by {r.loop_gap:.3g} on the 2 kHz grid"
    passive = np.array(p.passive)
    assert np.abs(r.tau[:, passive]).max() <= 1e-9 * np.abs(r.tau).max()
    assert r.loop_wrench.shape == (r.t.size, 1, 6)
    pinocchio_check(p, r, FIVEBAR)
    motors = ~passive
    limit = p.model.effort_limit[motors]
    assert (np.abs(r.tau[:, motors]) <= limit * (1 + 1e-3)).all()
    assert np.abs(r.tau[:, motors]).max() > 0.99 * limit.min(), "the torque limits bind"


def test_fivebar_verify_plays_the_plan_back(solved: tuple) -> None:
    p, r = solved
    v = p.playback.verify(r, 1e-3)
    assert v["max_deviation"].max() < 1e-3, v["max_deviation"]
    assert v["loop_gap"] < 1e-6
    # restarted from the plan every 0.1 s: within the open loop drift's order
    v = p.playback.verify(r, 1e-3, interval=0.1)
    assert v["interval"] == pytest.approx(0.1) and v["interval_deviation"].max() < 1e-3
    with pytest.raises(ValueError, match="interval = -1"):
        p.playback.verify(r, 1e-3, interval=-1.0)


def unstable_replay(p: poe.Problem, r: poe.Result) -> None:
    """An over-actuated plan is dynamically consistent (restarted from the
    plan every e-folding time, the replay stays within 1e-3 rad), but
    unstable open loop: the linearized dynamics' growth rate is that of the
    open loop replay's drift, which reaches radians over T."""
    v = p.playback.verify(r, 1e-3)
    assert v["interval_deviation"].max() < 1e-3, v["interval_deviation"]
    assert v["loop_gap"] < 1e-6
    rate = v["growth_rate"]
    assert rate * r.duration > 10 and v["interval"] <= 1 / rate
    # the open loop drift from 40 % to 60 % of T: grows at most at the rate, and at half of it
    drift = np.abs(v["q"] - r.spline().sample(v["t"])[0]).max(axis=1)
    a, b = (int(f * (v["t"].size - 1)) for f in (0.4, 0.6))
    slope = np.log(drift[b] / drift[a]) / (v["t"][b] - v["t"][a])
    assert 0.5 * rate < slope < 1.05 * rate, (slope, rate)
    assert v["max_deviation"].max() > 0.1


#: The rising camel's optimum through [closed_chain] (the object's path as
#: a cubic B-spline, closed-form inverse kinematics; bench/RESULTS.md),
#: which the general loop path must reach within 0.1 %.
CAMEL_EFFORT = 1.827e4


@pytest.mark.slow
def test_the_rising_camel_reaches_its_optimum() -> None:
    p = poe.Problem.from_toml(PROBLEMS / "rising_camel.toml")
    r = p.solve()
    assert r.success, r.status
    assert r.effort <= CAMEL_EFFORT * 1.001, f"effort {r.effort:.6g}"
    assert r.effort < 0.6 * r.initial_effort, "the object's straight line is improved on"
    assert r.loop_gap <= 1e-6, f"the loop opens by {r.loop_gap:.3g} on the 2 kHz grid"
    pinocchio_check(p, r, PROBLEMS / "rising_camel.toml")
    unstable_replay(p, r)


@pytest.mark.slow
def test_two_arms_carry_the_box() -> None:
    path = PROBLEMS / "dual_arm_box.toml"
    p = poe.Problem.from_toml(path)
    r = p.solve()
    assert r.success, r.status
    assert r.effort < r.initial_effort
    assert r.loop_gap <= 1e-6, f"the loop opens by {r.loop_gap:.3g} on the 2 kHz grid"
    assert r.loop_wrench.shape == (r.t.size, 1, 6)
    pinocchio_check(p, r, path)
    assert (np.abs(r.tau) <= p.model.effort_limit * (1 + 1e-3)).all()
    unstable_replay(p, r)


def test_two_arms_lift_the_heaviest_box() -> None:
    """The payload problem: the box's mass maximized under the wrists' torque
    limits, which bind during the motion (the payload is below the 18.05 kg
    the wrists hold at rest at the start), on the 2 kHz grid too."""
    path = PROBLEMS / "dual_arm_payload.toml"
    p = poe.Problem.from_toml(path)
    r = p.solve()
    assert r.success, r.status
    assert 10.0 < r.payload < 18.0, f"payload {r.payload:.4g} kg"
    assert r.loop_gap <= 1e-6, f"the loop opens by {r.loop_gap:.3g} on the 2 kHz grid"
    pinocchio_check(p, r, path)
    ratio = np.abs(r.tau) / p.model.effort_limit
    assert ratio.max() <= 1 + 1e-3 and r.dense_violation["torque"] <= 1e-3
    bound = ratio.max(axis=1) > 0.999
    assert bound[(r.t > 0.05) & (r.t < r.duration - 0.05)].any(), "no limit binds in the motion"
    assert not bound[0] and not bound[-1], "a limit binds at rest: the motion does not matter"
    v = p.playback.verify(r, 1e-3)  # restarted from the plan every e-folding time
    assert v["interval_deviation"].max() < 1e-3, v["interval_deviation"]
    assert v["interval"] < r.duration


def test_the_result_keeps_the_loops(solved: tuple, tmp_path: Path) -> None:
    _, r = solved
    r.save(tmp_path / "r.npz")
    back = poe.Result.load(tmp_path / "r.npz")
    assert back.loop_gap == r.loop_gap
    assert np.array_equal(back.loop_wrench, r.loop_wrench)


def test_sparse_rows_are_refined(spec: Dict[str, Any]) -> None:
    p = problem(spec, solver={"quadrature_points": 1, "tol": 1e-6},
                limits={"check_points": 4, "torque": False})
    r = p.solve()
    assert p.settings.loop_times, "the dense check added rows"
    assert r.loop_gap <= 1e-6, f"gap {r.loop_gap:.3g} after the refinement"


def test_loop_errors_name_the_loop(spec: Dict[str, Any]) -> None:
    q = list(spec["start"]["q"])
    q[1] += 0.01
    with pytest.raises(poe.ProblemError, match=r"\[start\] q does not close \[\[loop\]\] 1 "
                                                r"\(tool - b_tip\): 0.01 rad in ry \(tolerance 1e-06\)"):
        problem(spec, start={"q": q})
    with pytest.raises(poe.ProblemError, match="no link named 'nowhere'"):
        problem(spec, loop=[{"frames": ["tool", "nowhere"]}])
    with pytest.raises(poe.ProblemError, match="axes: 'xq'"):
        problem(spec, loop=[{"frames": ["tool", "b_tip"], "axes": "xq"}])
    with pytest.raises(poe.ProblemError, match=r"\[\[loop\]\] 1 tolerance = 0.0 is not above 0"):
        problem(spec, loop=[{"frames": ["tool", "b_tip"], "axes": "xz", "rotation_axes": "y",
                             "tolerance": 0.0}])
    # refused when the NLP is built, before Ipopt runs
    with pytest.raises(poe.ProblemError, match="redundant"):
        problem(spec, loop=[{"frames": ["tool", "b_tip"], "axes": "xyz",
                             "rotation_axes": "y"}]).initial_effort()
    with pytest.raises(poe.ProblemError, match="passive joints' torques at zero"):
        problem(spec, model={"passive": ["elbow_a", "wrist", "elbow_b", "motor_b"]}
                ).initial_effort()
    with pytest.raises(poe.ProblemError, match=r"\[trajectory\] passive"):
        problem(spec, trajectory={"passive": "constrain"})
    with pytest.raises(poe.ProblemError, match="Newton's and Gauss-Newton's Hessians"):
        problem(spec, solver={"hessian": "newton", "max_iter": 1}).solve()


def test_a_free_start_is_moved_onto_the_loop(spec: Dict[str, Any]) -> None:
    q = list(spec["start"]["q"])
    q[1] += 0.05
    p = problem(spec, start={"q": q}, trajectory={"free_start": True})
    assert np.abs(p.model.loop_error(p.settings.q_start, p.settings.loops)).max() < 1e-12
    assert p.settings.q_start[0] == q[0] or np.abs(p.settings.q_start - q).max() < 0.1


def test_cli_verify_prints_the_loops(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "poe", "solve", str(FIVEBAR), "-o",
                          str(tmp_path / "r.npz"), "--quiet", "--verify"],
                         capture_output=True, text=True, check=True).stdout
    assert "loops closed to" in out and "on a 2 kHz grid" in out
    assert "the loops (constrained dynamics, Baumgarte" in out
    assert "restarted from the plan every" in out and "errors grow up to e^(" in out
