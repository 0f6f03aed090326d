"""[limits]: the per-joint limits, their scales and methods as the C problem
gets them, the refusals, and the limits along the whole motion (the hull,
the torque refinement) on a 2 kHz grid."""
from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import poe
from poe._poe_cffi import lib

from test_problem import TWO_LINK


@pytest.fixture()
def spec(tmp_path: Path) -> Dict[str, Any]:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    return {"model": {"urdf": "two.urdf"},
            "trajectory": {"degree": 3, "control_points": 7, "duration": 1.2},
            "start": {"q": [0.0, 0.0]}, "goal": {"q": {"j1": -1.0, "j2": 1.2}},
            "limits": {"velocity": True, "torque": True, "check_points": 15}}


def problem(spec: Dict[str, Any], tmp_path: Path, **limits: Any) -> poe.Problem:
    s = copy.deepcopy(spec)
    s["limits"].update(limits)
    return poe.Problem.from_dict(s, tmp_path, "limits.toml")


def c_limits(p: poe.Problem, name: str) -> list:
    return [float(v) for v in getattr(p.c.pb.limits, name)[0:p.model.nq]]


def test_the_c_problem_gets_the_limits_per_joint(spec: Dict[str, Any], tmp_path: Path) -> None:
    p = problem(spec, tmp_path)
    assert c_limits(p, "velocity") == [4.0, 4.0] and c_limits(p, "torque") == [40.0, 30.0]
    assert c_limits(p, "acceleration") == [0.0, 0.0] and c_limits(p, "jerk") == [0.0, 0.0]
    assert p.c.pb.limits.method == lib.POE_LIMITS_HULL and p.c.pb.limits.refine > 0
    p = problem(spec, tmp_path, velocity=[2.0, 3.0], acceleration=15.0, jerk={"j2": 500.0},
                torque=False, velocity_scale=0.5, acceleration_scale=2.0, method="sampled",
                refine=False)
    assert c_limits(p, "velocity") == [1.0, 1.5] and c_limits(p, "acceleration") == [30.0, 30.0]
    assert c_limits(p, "jerk") == [0.0, 500.0] and c_limits(p, "torque") == [0.0, 0.0]
    assert p.c.pb.limits.method == lib.POE_LIMITS_SAMPLED and p.c.pb.limits.refine == 0
    p = problem(spec, tmp_path, torque_scale=0.25, velocity=False)
    assert c_limits(p, "torque") == [10.0, 7.5] and c_limits(p, "velocity") == [0.0, 0.0]


@pytest.mark.parametrize("limits, message", [
    ({"acceleration": True}, "[limits] acceleration = true: a URDF has no acceleration limits"),
    ({"jerk": True}, "[limits] jerk = true: a URDF has no jerk limits"),
    ({"velocity": [2.0, -1.0]}, "[limits] velocity.j2 = -1.0 is not above 0"),
    ({"torque": {"j1": 0.0}}, "[limits] torque.j1 = 0.0 is not above 0"),
    ({"torque": {"elbow": 3.0}}, "[limits] torque.elbow: no joint named 'elbow'"),
    ({"velocity": [1.0]}, "[limits] velocity = [1.0] has 1 values, the model has 2 joints"),
    ({"velocity": "yes"}, '[limits] velocity = "yes" is not a boolean (true or false, without '
                          'quotes) or limits per joint'),
    ({"velocity_scale": 0.0}, "[limits] velocity_scale = 0.0 is not above 0"),
    ({"torque_scale": -2}, "[limits] torque_scale = -2.0 is not above 0"),
    ({"method": "convex"}, '[limits] method = "convex" is not "hull" or "sampled"'),
    ({"jerk_scale": 2.0}, "unknown key 'jerk_scale' in [limits]"),
])
def test_bad_limits_are_refused(spec: Dict[str, Any], tmp_path: Path, limits: Dict[str, Any],
                                message: str) -> None:
    with pytest.raises(poe.ProblemError) as e:
        problem(spec, tmp_path, **limits)
    assert message in str(e.value)


def excess(result: poe.Result, limit: np.ndarray, values: np.ndarray) -> float:
    """The largest |value| / limit - 1 over the joints with a limit."""
    on = limit > 0
    return float(np.max(np.abs(values[:, on]) / limit[on]) - 1)


def test_hull_holds_between_check_times_and_sampled_does_not(spec: Dict[str, Any],
                                                             tmp_path: Path) -> None:
    out = {}
    for method in ("sampled", "hull"):
        p = problem(spec, tmp_path, velocity=1.8, acceleration=9.0, torque=False,
                    check_points=8, method=method)
        r = p.solve(rate=2000.0)
        assert r.success, method
        out[method] = (r, excess(r, np.full(2, 1.8), r.qd), excess(r, np.full(2, 9.0), r.qdd))
    (rs, vs, as_), (rh, vh, ah) = out["sampled"], out["hull"]
    assert max(vs, as_) > 1e-3, (vs, as_)  # between the 8 check times
    assert vh <= 1e-7 and ah <= 1e-7, (vh, ah)
    assert rh.cost >= rs.cost
    assert rh.dense_violation["velocity"] == pytest.approx(max(vh, 0.0), abs=1e-9)
    assert rh.dense_violation["acceleration"] == pytest.approx(max(ah, 0.0), abs=1e-9)
    assert rs.dense_violation["velocity"] == pytest.approx(max(vs, 0.0), rel=1e-6)


def test_torques_hold_on_the_dense_grid_after_refinement(spec: Dict[str, Any],
                                                         tmp_path: Path) -> None:
    limit = np.array([40.0, 30.0]) * 0.3
    once = problem(spec, tmp_path, torque_scale=0.3, velocity=False, refine=False,
                   check_points=6).solve(rate=2000.0)
    r = problem(spec, tmp_path, torque_scale=0.3, velocity=False,
                check_points=6).solve(rate=2000.0)
    assert once.success and r.success
    assert excess(once, limit, once.tau) > 1e-3 and not once.refined
    assert excess(r, limit, r.tau) <= 1e-4 and r.refined and r.refine_passes >= 1
    assert r.rows > once.rows
    assert r.dense_violation["torque"] == pytest.approx(max(excess(r, limit, r.tau), 0.0),
                                                        abs=1e-9)


def test_solve_prints_and_saves_the_dense_violation(spec: Dict[str, Any],
                                                    tmp_path: Path) -> None:
    from test_problem import _toml
    (tmp_path / "p.toml").write_text(_toml(spec))
    out = subprocess.run([sys.executable, "-m", "poe", "solve", str(tmp_path / "p.toml"), "-o",
                          str(tmp_path / "r.npz"), "--quiet"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    line = next(x for x in out.stdout.splitlines() if "2 kHz grid" in x)
    assert "velocity" in line and "torque" in line
    r = poe.Result.load(tmp_path / "r.npz")
    assert set(r.dense_violation) == {"velocity", "torque"}
    assert f"velocity {r.dense_violation['velocity']:.2e}" in line
    assert r.rows > 0 and r.refined
    with np.load(tmp_path / "r.npz") as z:
        assert z["dense_violation"].dtype.names == ("kind", "violation")


@pytest.mark.casadi
@pytest.mark.parametrize("free_duration", [False, True])
def test_casadi_builds_the_nlp_poe_ended_with(spec: Dict[str, Any], tmp_path: Path,
                                              free_duration: bool) -> None:
    """tools/compare_casadi.py's formulation with the hull's rows and the
    refinement's torque rows: as many rows as poe's last NLP, all holding at
    poe's solution, and the same cost there."""
    ca = pytest.importorskip("casadi")
    from tools import compare_casadi as cc
    s = copy.deepcopy(spec)
    s["limits"].update(torque_scale=0.3, velocity=2.0, check_points=6)
    if free_duration:
        s["trajectory"]["duration_bounds"] = [0.8, 3.0]
    r = poe.Problem.from_dict(s, tmp_path, "limits.toml").solve()
    assert r.success and r.refine_passes >= 1
    rows = [(j, si) for kind, j, si in r.added_rows if kind == "torque"]
    assert len(rows) == len(r.added_rows) > 0
    nlp = cc.SplineNLP(s, tmp_path, torque_rows=rows)
    assert nlp.g.shape[0] == r.rows
    x = np.concatenate([r.control_points[nlp.r:nlp.m - nlp.r].ravel()] +
                       ([[r.duration]] if free_duration else []))
    cost, g = ca.Function("f", [nlp.x], [nlp.cost, nlp.g])(x)
    g = np.array(g).ravel()
    assert abs(float(cost) - r.cost) <= 1e-6 * abs(r.cost)
    assert (g >= nlp.lbg - 1e-6).all() and (g <= nlp.ubg + 1e-6).all()
