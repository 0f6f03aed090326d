"""poe's optima against the reference optima of data/anchors.json (found
without poe by bench/anchors/), and that machinery at a small
size: the new problem files solve in poe and read the same in the anchors;
the collocation's cost is the effort of the motion it returns, as Pinocchio
recomputes it on a dense grid; tightened limits hold at the rows' times;
the initial guesses are reproducible and start and end where the problem does; the shooting
check reproduces a held posture. Crocoddyl is not needed (its venv is the
bench's). Skipped if casadi is not installed.

Against the anchors: poe's solve of each problem file, its effort recomputed
by Pinocchio on the 2 kHz grid, keeps the limits, is no worse than the run
that wrote data/anchors.json recorded (1e-3 relative: other compilers'
rounding), and is not below the anchor by more than 2 % (else the anchor is
no longer the best known optimum: regenerate it, `make -C bench anchors`).

Tolerances: the effort to 2e-3 relative (4-point Gauss-Legendre on 16
intervals against a 2 kHz trapezoid of an independent RNEA); ends to 1e-7
(bounds, and the defects carry them); tightened limits to 1e-6 relative
at the rows' times (Ipopt's tolerance; between them the motion may
overshoot, which the bench's dense check measures)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import casadi  # noqa: F401
except ImportError as e:
    pytest.skip(f"casadi is not importable ({e}; pip install casadi, as tools/setup.sh "
                "does): no anchors", allow_module_level=True)

import json  # noqa: E402

import poe  # noqa: E402
from conftest import import_pinocchio  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench" / "anchors"))
from task import Task  # noqa: E402
import collocation as co  # noqa: E402

PROBLEMS = ROOT / "data" / "problems"
NEW = ["planar2r_swing", "planar3r_swing", "planar5r_swing", "panda_move"]
ANCHORS = json.loads((ROOT / "data" / "anchors.json").read_text())["problems"]

pytestmark = [pytest.mark.casadi,
              pytest.mark.skipif(not hasattr(poe._poe_cffi.lib, "poe_opt_solve"),
                                 reason="poe was built without Ipopt (no poe.Problem.solve)")]


@pytest.mark.parametrize("name", NEW)
def test_problem_file_solves_and_reads_alike(name: str) -> None:
    path = PROBLEMS / f"{name}.toml"
    problem = poe.Problem.from_toml(path)
    r = problem.solve()
    assert r.success, f"{name}: {r.status}"
    task = Task.from_toml(path)
    assert tuple(task.names) == tuple(problem.model.joint_names)
    np.testing.assert_allclose(r.q[0], task.q0, atol=1e-12)
    np.testing.assert_allclose(r.q[-1], task.q1, atol=1e-12)
    assert np.all(np.isfinite(task.vmax[task.free])) and np.all(np.isfinite(task.tmax))


@pytest.mark.parametrize("anchored", ANCHORS, ids=[p["problem"] for p in ANCHORS])
def test_poe_is_no_worse_than_recorded_beside_the_anchor(anchored: dict) -> None:
    import_pinocchio()
    import verify
    path = ROOT / anchored["file"]
    task = Task.from_toml(path)
    recorded = next(e for e in anchored["entries"]
                    if e["method"] == "poe" and e["settings"]["file"])
    assert recorded["settings"]["control_points"] == task.spec["trajectory"]["control_points"]
    anchor = anchored["best"]
    assert anchor is not None and anchor["method"] != "poe", anchored["problem"]
    r = poe.Problem.from_toml(path).solve()
    assert r.success, f"{anchored['problem']}: {r.status}"
    tg = verify.grid(task)
    check = verify.Checker(task).check([(tg, *r.spline().sample(tg))])
    assert not verify.violates(check), check
    assert check["effort"] <= recorded["effort"] * (1 + 1e-3), (
        f"{anchored['problem']}: poe's effort {check['effort']:.6g} is above the "
        f"{recorded['effort']:.6g} recorded beside the anchor {anchor['effort']:.6g}")
    assert check["effort"] >= anchor["effort"] * (1 - 2e-2), (
        f"{anchored['problem']}: poe's effort {check['effort']:.6g} is below the anchor "
        f"{anchor['effort']:.6g} ({anchor['method']}): regenerate data/anchors.json")


@pytest.fixture(scope="module")
def swing() -> tuple:
    import_pinocchio()
    import verify
    task = Task.from_toml(PROBLEMS / "planar2r_swing.toml")
    return task, co.Collocation(task, 16), verify


def test_collocation_cost_is_its_motions_effort(swing: tuple) -> None:
    task, c, verify = swing
    c.tighten(np.ones(task.n), np.ones(task.n))
    s = c.solve(c.guess(co.initial_path(task, None)))
    assert s["success"], s["status"]
    tg = verify.grid(task)
    check = verify.Checker(task).check([(tg, *c.motion(s)(tg))])
    assert abs(check["effort"] / s["J"] - 1) < 2e-3, (check["effort"], s["J"])
    assert check["ends"] < 1e-7 and check["end_speed"] < 1e-7, check


def test_tightened_limits_hold(swing: tuple) -> None:
    """At the rows' times (eighths of each interval for the velocity, the
    Gauss points for the torque), by Pinocchio's RNEA on the motion."""
    task, c, verify = swing
    factor = 0.9
    c.tighten(np.full(task.n, factor), np.full(task.n, factor))
    s = c.solve(c.guess(co.initial_path(task, None)))
    c.tighten(np.ones(task.n), np.ones(task.n))
    assert s["success"], s["status"]
    start = c.h * np.arange(c.N)
    gauss = (np.polynomial.legendre.leggauss(co.GAUSS)[0] + 1) / 2
    eighths = np.arange(9) / 8
    q, qd, qdd = c.motion(s)(np.concatenate([start + f * c.h for f in gauss]))
    import make_golden_motions as mgm
    tau = mgm.pinocchio_torque(verify.Checker(task).model, task.spec, tuple(task.names),
                               q, qd, qdd)
    assert np.all(np.abs(tau).max(axis=0) <= factor * task.tmax * (1 + 1e-6))
    # a torque limit binds on this swing: tightened, it is met
    assert np.max(np.abs(tau).max(axis=0) / (factor * task.tmax)) > 0.999
    qd = c.motion(s)(np.concatenate([start + f * c.h for f in eighths]))[1]
    assert np.all(np.abs(qd).max(axis=0) <= factor * task.vmax * (1 + 1e-6))


@pytest.mark.parametrize("seed", [None, 0, 1, 2, 3])
def test_initial_paths(seed: object) -> None:
    task = Task.from_toml(PROBLEMS / "panda_move.toml")
    t = np.linspace(0.0, task.T, 201)
    q = co.initial_path(task, seed)(t)
    np.testing.assert_array_equal(q, co.initial_path(task, seed)(t))
    np.testing.assert_allclose(q[0], task.q0, atol=1e-12)
    np.testing.assert_allclose(q[-1], task.q1, atol=1e-12)
    assert np.all(q[:, task.locked] == task.q0[task.locked])
    if seed is not None:
        assert np.abs(q - co.initial_path(task, None)(t)).max() > 0.05


def test_shooting_check_holds_a_posture(swing: tuple) -> None:
    """Gravity's torques held from rest keep the arm still: no gaps, and the
    effort is T 1/2 |tau|^2."""
    task, _, verify = swing
    checker = verify.Checker(task)
    import make_golden_motions as mgm
    z = np.zeros((1, task.n))
    tau = mgm.pinocchio_torque(checker.model, task.spec, tuple(task.names), task.q0[None], z, z)
    knots = 10
    xs = np.tile(np.concatenate([task.q0, np.zeros(task.n)]), (knots + 1, 1))
    segments, gap = checker.simulate(xs, np.tile(tau, (knots, 1)), task.T / knots)
    assert gap < 1e-10
    check = checker.check(segments)
    assert abs(check["effort"] - task.T * 0.5 * float(np.sum(tau ** 2))) < 1e-9 * check["effort"]
