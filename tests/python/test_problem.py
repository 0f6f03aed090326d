"""Problem files, results and `poe solve`: every bad input names
its problem; the CLI writes the result format of docs/problems.md."""
from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import poe

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "data" / "problems"
TWO_LINK = """<robot name="two"><link name="base"/>
<link name="a"><inertial><origin xyz="0.25 0 0"/><mass value="2"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial></link>
<link name="b"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
  <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
<link name="tip"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
  <limit lower="-2" upper="2" velocity="4" effort="40"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.5 0 0"/>
  <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" velocity="4" effort="30"/></joint>
<joint name="tool" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.4 0 0"/>
</joint></robot>"""


@pytest.fixture()
def arm(tmp_path: Path) -> dict:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    return {"model": {"urdf": "two.urdf"},
            "trajectory": {"degree": 3, "control_points": 7, "duration": 1.2},
            "start": {"q": [0.0, 0.0]}, "goal": {"q": {"j1": -1.0, "j2": 1.2}},
            "limits": {"velocity": True, "torque": True, "check_points": 30},
            "solver": {"tol": 1e-8}}


def build(spec: dict, base: Path) -> poe.Problem:
    return poe.Problem.from_dict(spec, base, "test.toml")


def test_solves_and_meets_its_constraints(arm: dict, tmp_path: Path) -> None:
    r = build(arm, tmp_path).solve()
    assert r.success and r.cost < r.initial_cost
    assert r.q.shape == (r.t.size, 2) and r.t.size >= 200
    np.testing.assert_allclose(r.q[-1], [-1.0, 1.2], atol=1e-12)


def test_result_round_trip(arm: dict, tmp_path: Path) -> None:
    r = build(arm, tmp_path).solve()
    r.save(tmp_path / "r.npz")
    back = poe.Result.load(tmp_path / "r.npz")
    for k in ("t", "q", "qd", "qdd", "tau", "control_points", "history"):
        np.testing.assert_array_equal(getattr(back, k), getattr(r, k))
    assert back.joint_names == r.joint_names and back.status == r.status
    assert back.cost == r.cost and back.iterations == r.iterations


def test_progress_callback_and_stop(arm: dict, tmp_path: Path) -> None:
    seen: list = []
    r = build(arm, tmp_path).solve(progress=lambda it, c, v: seen.append(it) or len(seen) < 3)
    assert r.status == "User_Requested_Stop" and len(seen) == 3
    assert r.history.shape == (3, 3)


def _toml(d: dict) -> str:
    """A minimal TOML writer for the fixture dicts (tables, numbers, lists,
    strings, booleans, inline tables)."""
    def val(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)
    out = []
    for table, body in d.items():
        for item in body if isinstance(body, list) else [body]:
            out.append(f"[[{table}]]" if isinstance(body, list) else f"[{table}]")
            out += [f"{k} = {val(v)}" for k, v in item.items()]
    return "\n".join(out) + "\n"


def test_cli_solve(arm: dict, tmp_path: Path) -> None:
    (tmp_path / "p.toml").write_text(_toml(arm))
    assert tomllib.loads((tmp_path / "p.toml").read_text()) == arm
    out = subprocess.run([sys.executable, "-m", "poe", "solve", str(tmp_path / "p.toml"), "-o",
                          str(tmp_path / "r.npz"), "--rate", "300"], capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stderr
    assert "iter" in out.stdout and "Solve_Succeeded" in out.stdout
    with np.load(tmp_path / "r.npz") as z:
        for key in ("t", "q", "qd", "qdd", "tau", "joint_names", "cost", "initial_cost",
                    "status", "iterations", "solve_time"):
            assert key in z.files, key
        assert z["t"].size == int(np.ceil(300 * 1.2)) + 1
        assert list(z["joint_names"]) == ["j1", "j2"]


def test_cli_reports_a_bad_file(tmp_path: Path) -> None:
    (tmp_path / "bad.toml").write_text("[trajectory\n")
    out = subprocess.run([sys.executable, "-m", "poe", "solve", str(tmp_path / "bad.toml"),
                          "-o", str(tmp_path / "r.npz")], capture_output=True, text=True)
    assert out.returncode == 1 and "not valid TOML" in out.stderr


Edit = Callable[[dict], None]
BAD: list = [
    (lambda s: s.update(junk={}), "unknown table [junk]"),
    (lambda s: s["trajectory"].update(degre=3), "unknown key 'degre'"),
    (lambda s: s["model"].update(urdf="missing.urdf"), "missing.urdf"),
    (lambda s: s.pop("model"), "[model] urdf is required"),
    (lambda s: s["goal"].update(q={"elbow": 1.0}), "[goal] q.elbow: no joint named 'elbow'"),
    (lambda s: s["start"].update(q=[0.0, 0.0, 0.0]), "3 values, the model has 2 joints"),
    (lambda s: s["start"].update(q=[3.0, 0.0]),
     "test.toml: [start] q.j1 = 3.0 is above the joint's upper limit 2.0"),
    (lambda s: s["trajectory"].update(degree=4), "[trajectory] degree = 4 is not 3 or 5"),
    (lambda s: s["trajectory"].update(duration=-1.0), "duration = -1.0 is not above 0"),
    (lambda s: s["trajectory"].update(duration_bounds=[2.0, 3.0]),
     "duration = 1.2 is outside duration_bounds [2.0, 3.0]"),
    (lambda s: s.update(payload={"link": "tip", "mass": 5.0, "bounds": [6.0, 1.0]}),
     "[payload] bounds = [6.0, 1.0] is not [min, max]: its min 6.0 is above its max 1.0"),
    (lambda s: s.update(payload={"link": "nowhere"}), "no link named 'nowhere'"),
    (lambda s: s.update(payload={"link": "tip", "shape": "sphere"}),
     'shape = "sphere" is not "point", "plate" or "box"'),
    (lambda s: s.update(cartesian=[{"link": "tip", "position": [1, 0, 0]}]),
     "is 0.1 m from its target at the start, which is fixed"),
    (lambda s: s.update(cartesian=[{"link": "tip", "position": [1, 0, 0], "axes": "xw"}]),
     "letters of 'xyz'"),
    (lambda s: s["solver"].update(gradient="numeric"), '"exact" or "finite-difference"'),
    (lambda s: s["trajectory"].update(locked=["j1"]),
     "joint 'j1' is locked at [start] q.j1 = 0.0 but [goal] q.j1 = -1.0"),
    (lambda s: s.update(initial={"control_points": [[0.0, 0.0]] * 3}), "shape (3, 2)"),
    (lambda s: s["goal"].update(q=[float("nan"), 0.0]), "[goal] q.j1 = nan is not a finite number"),
]


@pytest.mark.parametrize("edit,message", BAD, ids=[m for _, m in BAD])
def test_bad_problem(arm: dict, tmp_path: Path, edit: Edit, message: str) -> None:
    spec = copy.deepcopy(arm)
    edit(spec)
    with pytest.raises((poe.ProblemError, poe.ModelError)) as e:
        build(spec, tmp_path)
    assert message in str(e.value), str(e.value)


def test_every_shipped_problem_loads() -> None:
    for path in sorted(PROBLEMS.glob("*.toml")):
        poe.Problem.from_toml(path)


def test_newton_at_active_joint_limits() -> None:
    """Newton's Hessian (hessian = "auto") where the optimum presses control
    points against joint limits: the weightlifter with a 2.1 kg point
    payload and T = 1 s (a corner of data/sweeps/weightlifter_payload.toml),
    warm started from the 0 kg optimum. The full Hessian is indefinite
    there, the reduced one (variables inside their bounds) positive
    definite; the safeguard once checked the full one, fell back to
    Gauss-Newton's matrix at every iterate and stalled at max_iter. It
    converges to L-BFGS's optimum, in fewer iterations."""
    spec = tomllib.loads((PROBLEMS / "weightlifter.toml").read_text())
    spec["payload"] = {"link": "barbell", "shape": "point", "mass": 0.0}
    spec["trajectory"]["duration"] = 1.0

    def solve(mass: float, hessian: str, start: Any = None) -> poe.Result:
        s = copy.deepcopy(spec)
        s["payload"]["mass"] = mass
        s["solver"].update(hessian=hessian, max_iter=200)
        if start is not None:
            s["initial"] = {"control_points": start.control_points.tolist()}
        return poe.Problem.from_dict(s, PROBLEMS, "weightlifter-T1").solve()

    newton = solve(2.1, "auto", solve(0.0, "auto"))
    lbfgs = solve(2.1, "limited-memory", solve(0.0, "limited-memory"))
    assert newton.hessian == "newton" and lbfgs.hessian == "limited-memory"
    assert newton.status == lbfgs.status == "Solve_Succeeded", (newton.status, lbfgs.status)
    assert newton.iterations < lbfgs.iterations, (newton.iterations, lbfgs.iterations)
    assert newton.cost == pytest.approx(lbfgs.cost, rel=1e-9)
    model = poe.Model.from_urdf(ROOT / "data" / "models" / "weightlifter.urdf")
    P = newton.control_points
    at_limits = np.isclose(P, model.lower, atol=1e-6) | np.isclose(P, model.upper, atol=1e-6)
    assert at_limits[1:-1].sum() >= 3, P  # the premise: interior control points at limits
