"""The costs on the joints' derivatives and the duration, and the
[[cartesian]] entries (waypoints, path constraints) of problem files:
their keys reach the C problem, bad values name their key, and solves
keep them, checked with Pinocchio's forward kinematics."""
from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import poe
import test_problem
from conftest import import_pinocchio

ROOT = Path(__file__).resolve().parents[2]

# test_problem's arm, its tool frame pitched 0.3 rad on the last link
TWO_LINK = test_problem.TWO_LINK.replace('<origin xyz="0.4 0 0"/>',
                                         '<origin xyz="0.4 0 0" rpy="0 0.3 0"/>')
assert "0.3 0" in TWO_LINK


@pytest.fixture()
def arm(tmp_path: Path) -> dict:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    return {"model": {"urdf": "two.urdf"},
            "trajectory": {"degree": 3, "control_points": 9, "duration": 1.2},
            "start": {"q": [0.0, 0.0]}, "goal": {"q": {"j1": -1.0, "j2": 1.2}},
            "solver": {"tol": 1e-9, "hessian": "auto"}}


build = test_problem.build


def tip(pin, model, data, q: np.ndarray) -> tuple:
    """The tip's position and its x axis by Pinocchio."""
    pin.framesForwardKinematics(model, data, q)
    M = data.oMf[model.getFrameId("tip")]
    return M.translation.copy(), M.rotation[:, 0].copy()


def test_cost_keys_reach_the_c_problem(arm: dict, tmp_path: Path) -> None:
    arm["cost"] = {"velocity": {"j2": 0.5}, "acceleration": [0.1, 0.2], "jerk": 1e-3,
                   "duration": 2.0}
    arm["trajectory"]["duration_bounds"] = [0.5, 3.0]
    c = build(arm, tmp_path).c.pb.cost
    assert list(c.velocity)[:2] == [0.0, 0.5] and list(c.acceleration)[:2] == [0.1, 0.2]
    assert list(c.jerk)[:2] == [1e-3, 1e-3] and c.duration == 2.0


def test_minimum_time_trades_effort_for_duration(arm: dict, tmp_path: Path) -> None:
    """A weight on T shortens the motion, more with a larger weight, until
    the velocity limits (4 rad/s) bind."""
    arm["trajectory"]["duration_bounds"] = [0.2, 3.0]
    arm["limits"] = {"velocity": True}
    durations = []
    for w in (1.0, 100.0):
        arm["cost"] = {"duration": w, "acceleration": 1e-4}
        r = build(arm, tmp_path).solve()
        assert r.success and r.hessian == "newton", r.status
        durations.append(r.duration)
    assert durations[0] > durations[1] > 0.2, durations
    assert np.abs(r.qd).max() <= 4 * (1 + 1e-3)


def test_waypoint_and_plane_hold_by_pinocchio(arm: dict, tmp_path: Path) -> None:
    """The tip through a waypoint in the middle of the motion (both ends
    fixed), at a time in seconds and again at a fraction of a free T, then
    also kept above a height that the first motion dips under (started
    from that motion: from the straight line the optimum over the top, in
    another basin, is found): Pinocchio's forward kinematics finds the
    waypoint to 1e-6 m and the bound on a 2 kHz grid to 1e-5 m, active."""
    pin = import_pinocchio()
    model = pin.buildModelFromUrdf(str(tmp_path / "two.urdf"))
    data = model.createData()
    via = np.array([0.75, 0.0, 0.25])
    arm["limits"] = {"check_points": 40}
    for free in (False, True):
        spec = copy.deepcopy(arm)
        spec["cartesian"] = [{"link": "tip", "position": via.tolist(), "axes": "xz",
                              "at": 0.6}]
        if free:
            spec["trajectory"]["duration_bounds"] = [0.8, 2.0]
            spec["cartesian"][0] = {"link": "tip", "position": via.tolist(), "axes": "xz",
                                    "at_fraction": 0.5}
            spec["cost"] = {"duration": 10.0}
        for bound in (None, "above"):
            problem = build(spec, tmp_path)
            r = problem.solve()
            assert r.success and r.hessian == "newton", r.status
            t_via = problem.cartesian[0].times(r.duration)[0]
            assert t_via == pytest.approx(0.6 if not free else 0.5 * r.duration)
            p, _ = tip(pin, model, data, r.spline().sample(t_via)[0])
            assert np.abs(p[[0, 2]] - via[[0, 2]]).max() < 1e-6, (p, via)
            times = np.linspace(0, r.duration, int(np.ceil(2000 * r.duration)) + 1)
            heights = [tip(pin, model, data, r.spline().sample(t)[0])[0][2] for t in times]
            if bound is None:  # above the lowest, below the ends and the waypoint
                ends = min(heights[0], heights[-1], via[2])
                assert min(heights) < ends - 0.05, (heights, ends)
                low = (min(heights) + ends) / 2
                spec["cartesian"].append({"link": "tip", "during": "all", "lower": {"z": low}})
                spec["initial"] = {"control_points": r.control_points.tolist()}
                continue
            assert [e.waypoint for e in problem.cartesian] == [True, False]
            assert low - 1e-5 <= min(heights) < low + 1e-5, (min(heights), low)


def test_tilt_holds_on_a_dense_grid(arm: dict, tmp_path: Path) -> None:
    """The tip's x axis (its URDF frame is pitched 0.3 rad on the link)
    within 1 rad of the horizontal (1, 0, 0), which the free motion
    breaks: on a 2 kHz grid to 1e-5 rad, active."""
    pin = import_pinocchio()
    model = pin.buildModelFromUrdf(str(tmp_path / "two.urdf"))
    data = model.createData()
    arm["goal"]["q"] = {"j1": -0.3, "j2": 0.3}
    arm["cartesian"] = [{"link": "tip", "tilt": 1.0, "axis": [1, 0, 0], "up": [2, 0, 0]}]
    arm["limits"] = {"check_points": 30}
    problem = build(arm, tmp_path)
    r = problem.solve()
    assert r.success, r.status
    angles = [math.acos(np.clip(tip(pin, model, data, r.spline().sample(t)[0])[1][0], -1, 1))
              for t in np.linspace(0, r.duration, int(np.ceil(2000 * r.duration)) + 1)]
    assert 1.0 - 1e-5 < max(angles) <= 1.0 + 1e-5, max(angles)
    free = build({k: v for k, v in arm.items() if k != "cartesian"}, tmp_path).solve()
    free_angles = [math.acos(np.clip(tip(pin, model, data, q)[1][0], -1, 1)) for q in free.q]
    assert max(free_angles) > 1.05, max(free_angles)


Edit = Callable[[dict], None]
BAD: list = [
    (lambda s: s["cost"].update(jerk=-1.0), "[cost] jerk = -1.0 is below the minimum 0"),
    (lambda s: s["cost"].update(duration=1.0), "needs a free duration"),
    (lambda s: s["cartesian"][0].update(lower={"z": 0.1}), "make a waypoint and lower a path"),
    (lambda s: s["cartesian"][0].update(at=5.0), "at = 5.0 is after the motion's end, 1.2 s"),
    (lambda s: s["cartesian"][0].update(at="middle"),
     'at = "middle" is not "start", "end" or a time [s]'),
    (lambda s: (s["cartesian"][0].pop("at"), s["cartesian"][0].update(at_fraction=1.5)),
     "at_fraction = 1.5 is above the maximum 1"),
    (lambda s: s["cartesian"][0].update(at_fraction=0.5), "give at or at_fraction, not both"),
    (lambda s: (s["trajectory"].update(duration_bounds=[1.0, 2.0]),
                s["cartesian"][0].update(at=0.5)), "with duration_bounds give at_fraction"),
    (lambda s: s["cartesian"][0].update(at="end", axes="x"),
     "m from its target at the end, which is fixed: the [goal] q"),
    (lambda s: s["cartesian"][0].pop("position"),
     "position is required (or rpy): a waypoint needs one"),
    (lambda s: s["cartesian"][1].update(during=[1.0, 0.5]),
     "during = [1.0, 0.5] is not [t0, t1] with t0 < t1"),
    (lambda s: s["cartesian"][1].update(during="most"), 'during = "most" is not [t0, t1] or "all"'),
    (lambda s: s["cartesian"][1].update(upper={"w": 1.0}), "upper.w: is not an axis x, y or z"),
    (lambda s: s["cartesian"][1].update(lower={"z": 0.9}), "lower.z = 0.9 is above upper.z = 0.55"),
    (lambda s: s["cartesian"][1].update(tilt=4.0), "tilt = 4.0 is not below 3.14159"),
    (lambda s: s["cartesian"][1].update(up=[0, 0, 0], tilt=0.5),
     "up = [0, 0, 0] is not a direction"),
    (lambda s: s["cartesian"][1].update(axis=[1, 0, 0]), "needs tilt"),
    (lambda s: s["cartesian"][1].pop("upper"), "needs lower, upper or tilt"),
    (lambda s: s["cartesian"][1].update(upper={"z": -0.1}),
     "is 0.441268 m outside its bounds at the end, which is fixed"),
    (lambda s: s["cartesian"][1].update(during_fraction=[0, 1]),
     "give during or during_fraction, not both"),
    (lambda s: s["cartesian"][1].update(foo=1), "unknown key 'foo' in [cartesian]"),
]


@pytest.mark.parametrize("edit,message", BAD, ids=[m for _, m in BAD])
def test_bad_entry(arm: dict, tmp_path: Path, edit: Edit, message: str) -> None:
    spec = copy.deepcopy(arm)
    spec["cost"] = {}
    spec["cartesian"] = [{"link": "tip", "position": [0.6, 0.0, 0.4], "axes": "xz", "at": 0.6},
                         {"link": "tip", "during": [0.0, 1.2], "upper": {"z": 0.55}}]
    edit(spec)
    with pytest.raises(poe.ProblemError) as e:
        build(spec, tmp_path)
    assert message in str(e.value), str(e.value)


def test_panda_cup_holds_by_pinocchio() -> None:
    """data/problems/panda_cup.toml: solved, the waypoint held at its
    instant to 1e-6 m, and on a 2 kHz grid, by Pinocchio's forward
    kinematics and RNEA (the cup as an inertia on its link), the cup's
    bottom above the table to 1e-5 m, its axis within 5 degrees of up to
    1e-5 rad (as Result.dense_violation says), the speeds and
    accelerations within their limits (1e-6 of them) and the torques within
    the URDF's (1e-4)."""
    pin = import_pinocchio()
    from tools import make_golden_motions as mgm  # Pinocchio at import
    path = ROOT / "data" / "problems" / "panda_cup.toml"
    spec = tomllib.loads(path.read_text())
    problem = poe.Problem.from_toml(path)
    r = problem.solve()
    assert r.status == "Solve_Succeeded" and r.hessian == "newton", r.status
    names = problem.model.joint_names
    model = mgm.pinocchio_model(path, spec, r.payload)
    data = model.createData()
    idx = [model.getJointId(n) - 1 for n in names]
    frame = model.getFrameId("panda_hand_tcp")

    def tcp(q: np.ndarray) -> Any:
        qp = np.zeros(model.nq)
        qp[idx] = q
        pin.framesForwardKinematics(model, data, qp)
        return data.oMf[frame]

    via, plane, upright = spec["cartesian"]
    M = tcp(r.spline().sample(via["at"])[0])
    assert np.abs(M.translation - via["position"]).max() < 1e-6, M.translation
    t = np.linspace(0, r.duration, int(np.ceil(2000 * r.duration)) + 1)
    q, qd, qdd = r.spline().sample(t)
    bottom, tilt = np.empty(t.size), np.empty(t.size)
    for k in range(t.size):
        M = tcp(q[k])
        bottom[k] = (M.rotation @ plane["point"] + M.translation)[2]
        tilt[k] = math.acos(np.clip(M.rotation @ upright["axis"] @ upright["up"], -1, 1))
    assert bottom.min() >= plane["lower"]["z"] - 1e-5, bottom.min()
    assert tilt.max() <= upright["tilt"] + 1e-5, tilt.max()
    # what the result reports of the same grid: the path bounds, not the waypoint
    assert r.dense_violation["cartesian 2"] == pytest.approx(
        max(plane["lower"]["z"] - bottom.min(), 0.0), abs=1e-8), r.dense_violation
    assert r.dense_violation["cartesian 3"] == pytest.approx(
        max(tilt.max() - upright["tilt"], 0.0), abs=1e-8), r.dense_violation
    assert "cartesian 1" not in r.dense_violation
    arm = slice(0, 7)  # the fingers are locked
    acceleration = np.array([spec["limits"]["acceleration"][n] for n in names[arm]])
    assert (np.abs(qd[:, arm]) / problem.model.velocity_limit[arm]).max() <= 1 + 1e-6
    assert (np.abs(qdd[:, arm]) / acceleration).max() <= 1 + 1e-6
    tau = mgm.pinocchio_torque(model, spec, names, q, qd, qdd)
    assert (np.abs(tau[:, arm]) / problem.model.effort_limit[arm]).max() <= 1 + 1e-4


@pytest.mark.casadi
def test_casadi_builds_the_panda_cup_nlp_poe_ended_with() -> None:
    """tools/compare_casadi.py's formulation of panda_cup.toml (its own
    forward kinematics and RNEA: the waypoint, the path bounds, the tilt, the
    acceleration hull, the jerk cost) with the rows poe's refinement added:
    as many rows as poe's last NLP, all holding at poe's solution, the same
    cost there and at the initial guess."""
    ca = pytest.importorskip("casadi")
    from tools import compare_casadi as cc
    path = ROOT / "data" / "problems" / "panda_cup.toml"
    spec = tomllib.loads(path.read_text())
    r = poe.Problem.from_toml(path).solve()
    assert r.success and r.refine_passes >= 1
    added = r.added_rows
    assert {kind for kind, _, _ in added} <= {"torque", "cartesian"} and added
    nlp = cc.SplineNLP(spec, path.parent,
                       torque_rows=[(j, s) for kind, j, s in added if kind == "torque"],
                       cartesian_rows=[(c, s) for kind, c, s in added if kind == "cartesian"])
    assert nlp.g.shape[0] == r.rows
    x = np.concatenate([r.control_points[nlp.r:nlp.m - nlp.r].ravel(), [r.payload]])
    f = ca.Function("f", [nlp.x], [nlp.cost, nlp.g])
    cost, g = f(x)
    g = np.array(g).ravel()
    assert abs(float(cost) - r.cost) <= 1e-9 * abs(r.cost)
    assert (g >= nlp.lbg - 1e-6).all() and (g <= nlp.ubg + 1e-6).all()
    assert abs(float(f(nlp.x0)[0]) - r.initial_cost) <= 1e-9 * abs(r.initial_cost)


def test_a_free_end_at_a_pose_is_seeded_by_inverse_kinematics() -> None:
    """The Panda cup with its goal given as the tool point's pose at the
    end (free end, no [goal] q): the guess ends where inverse kinematics
    puts the tool point at that pose, by Pinocchio's forward kinematics to
    1e-8, the fingers still at their start; the solve ends at the pose."""
    pin = import_pinocchio()
    path = ROOT / "data" / "problems" / "panda_cup.toml"
    spec = tomllib.loads(path.read_text())
    model = pin.buildModelFromUrdf(str(path.parent / spec["model"]["urdf"]))
    data = model.createData()
    frame = model.getFrameId("panda_hand_tcp")
    problem = poe.Problem.from_toml(path)
    names = problem.model.joint_names
    idx = [model.getJointId(n) - 1 for n in names]

    def tcp(q: np.ndarray) -> Any:
        qp = np.zeros(model.nq)
        qp[idx] = q
        pin.framesForwardKinematics(model, data, qp)
        return data.oMf[frame]

    goal = tcp(problem.q_end)
    del spec["goal"]
    spec["trajectory"]["free_end"] = True
    spec["cartesian"] = [{"link": "panda_hand_tcp", "at": "end",
                          "position": goal.translation.tolist(),
                          "rpy": pin.rpy.matrixToRpy(goal.rotation).tolist()}]
    seeded = poe.Problem.from_dict(spec, path.parent, "cup_pose.toml")
    M = tcp(seeded.q_end)
    assert np.abs(M.translation - goal.translation).max() < 1e-8
    assert np.abs(M.rotation - goal.rotation).max() < 1e-8
    np.testing.assert_array_equal(seeded.q_end[7:], problem.q_start[7:])
    r = seeded.solve()
    assert r.success, r.status
    M = tcp(r.q[-1])
    assert np.abs(M.translation - goal.translation).max() < 1e-6
    assert np.abs(M.rotation - goal.rotation).max() < 1e-6
