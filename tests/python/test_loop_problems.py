"""Problem files with [[loop]] (docs/closed_chains.md): the five-bar pick and
place (data/problems/fivebar_pick_place.toml) solved and checked against
Pinocchio: the loop closed on the 2 kHz grid, the passive torques zero, the
torques those of Pinocchio's RNEA plus the cut wrenches through Pinocchio's
frame Jacobians, the torque limits, the planned torques played back through
the constrained forward dynamics (verify); the refinement of the loop rows;
the problem file's errors; the CLI."""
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
FIVEBAR = ROOT / "data" / "problems" / "fivebar_pick_place.toml"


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


def test_fivebar_closes_and_its_torques_are_pinocchios(solved: tuple) -> None:
    p, r = solved
    pin = import_pinocchio()
    assert r.success, r.status
    assert r.loop_gap <= 1e-6, f"the loop opens by {r.loop_gap:.3g} on the 2 kHz grid"
    passive = np.array(p.passive)
    assert np.abs(r.tau[:, passive]).max() <= 1e-9 * np.abs(r.tau).max()
    assert r.loop_wrench.shape == (r.t.size, 1, 6)
    # tau = RNEA_pin(q, qd, qdd) + (J_B - J_A)^T w, Pinocchio's frame Jacobians (v, w rows)
    pm = pin.buildModelFromUrdf(str(ROOT / "data" / "models" / "fivebar.urdf"))
    ref, data = PinRef(p.model, pm), pm.createData()
    ia, ib = (pm.getFrameId(f) for f in ("tool", "b_tip"))
    for k in range(0, r.t.size, 7):
        q = ref.q(r.q[k])
        tau = ref.back(pin.rnea(pm, data, q, ref.v(r.qd[k]), ref.v(r.qdd[k])))
        pin.computeJointJacobians(pm, data, q)
        pin.framesForwardKinematics(pm, data, q)
        J = [pin.getFrameJacobian(pm, data, i, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
             for i in (ia, ib)]
        tau = tau + ((J[1] - J[0]).T @ r.loop_wrench[k, 0])[ref.iv]
        assert_close(r.tau[k], tau, f"torques at t = {r.t[k]:.3f} vs RNEA_pin + J_c^T w")
    motors = ~passive
    limit = p.model.effort_limit[motors]
    assert (np.abs(r.tau[:, motors]) <= limit * (1 + 1e-3)).all()
    assert np.abs(r.tau[:, motors]).max() > 0.99 * limit.min(), "the torque limits bind"


def test_fivebar_verify_plays_the_plan_back(solved: tuple) -> None:
    p, r = solved
    v = p.playback.verify(r, 1e-3)
    assert v["max_deviation"].max() < 1e-3, v["max_deviation"]
    assert v["loop_gap"] < 1e-6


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
    with pytest.raises(poe.ProblemError, match="tolerance .* must be positive"):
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
