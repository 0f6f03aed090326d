"""Bad problem files through `poe solve`: each is refused before the solve
with exit status 1 and one line naming the file, the key, the joint, the
value and the bound, and no traceback (a battery that covers every kind of
key of the schema); infeasible problems are named before Ipopt runs, and
a solve that fails names the constraints it left violated most."""
from __future__ import annotations

import copy
import math
import re
import warnings
from pathlib import Path
from typing import Callable, List, Tuple

import numpy as np
import pytest

import poe
from conftest import run_cli
from poe import _cproblem, _dotted, _schema
from test_problem import PROBLEMS, TWO_LINK, _toml

pytestmark = pytest.mark.skipif(not _cproblem.HAVE_OPTIMIZER, reason="built without Ipopt")


def arm() -> dict:
    return {"model": {"urdf": "two.urdf"},
            "trajectory": {"degree": 3, "control_points": 7, "duration": 1.2},
            "start": {"q": [0.0, 0.0]}, "goal": {"q": {"j1": -1.0, "j2": 1.2}},
            "limits": {"velocity": True, "torque": True, "check_points": 30}}


def free_end(s: dict, cartesian: dict) -> None:
    s["trajectory"]["free_end"] = True
    s["cartesian"] = [{"link": "tip", "at": "end", **cartesian}]


def quintic(s: dict, payload: dict) -> None:
    """A quintic rests with qdd = 0 at its ends: the drives hold gravity there
    (a cubic's acceleration is free: it may start by falling)."""
    s["trajectory"].update(degree=5, control_points=8)
    s["payload"] = payload


Edit = Callable[[dict], None]
# (the key broken, as a dotted path; the edit; what the one line must say)
BATTERY: List[Tuple[str, Edit, str]] = [
    ("limits.torque", lambda s: s["limits"].update(torque="false"),
     '[limits] torque = "false" is not a boolean'),
    ("trajectory.free_start", lambda s: s["trajectory"].update(free_start=1),
     "[trajectory] free_start = 1 is not a boolean"),
    ("trajectory.control_points", lambda s: s["trajectory"].update(control_points=10.7),
     "[trajectory] control_points = 10.7 is not an integer"),
    ("trajectory.degree", lambda s: s["trajectory"].update(degree="5"),
     '[trajectory] degree = "5" is not an integer (3 or 5)'),
    ("trajectory.degree", lambda s: s["trajectory"].update(degree=4),
     "[trajectory] degree = 4 is not 3 or 5"),
    ("solver.quadrature_points", lambda s: s.update(solver={"quadrature_points": "eight"}),
     '[solver] quadrature_points = "eight" is not an integer'),
    ("solver.quadrature_points", lambda s: s.update(solver={"quadrature_points": 11}),
     "[solver] quadrature_points = 11 is above the maximum 10"),
    ("limits.check_points", lambda s: s["limits"].update(check_points=1),
     "[limits] check_points = 1 is below the minimum 2"),
    ("trajectory.control_points", lambda s: s["trajectory"].update(degree=5, control_points=6),
     "[trajectory] control_points = 6 is below the minimum 7 of degree 5"),
    ("trajectory.control_points", lambda s: s["trajectory"].update(control_points="many"),
     '[trajectory] control_points = "many" is not an integer or "auto"'),
    ("trajectory.refine", lambda s: s["trajectory"].update(refine={"tol": -0.1}),
     "[trajectory] refine.tol = -0.1 is below the minimum 0"),
    ("trajectory.refine", lambda s: s["trajectory"].update(refine={"levels": 3}),
     "[trajectory] refine.levels: unknown key (known: tol, max_points)"),
    ("trajectory.refine", lambda s: s["trajectory"].update(control_points=20,
                                                           refine={"max_points": 12}),
     "[trajectory] refine.max_points = 12 is below control_points = 20"),
    ("trajectory.refine", lambda s: s["trajectory"].update(refine={"max_points": 300}),
     "[trajectory] refine.max_points = 300 is above the maximum 256"),
    ("solver.starts", lambda s: s.update(solver={"starts": 0}),
     "[solver] starts = 0 is below the minimum 1"),
    ("trajectory.duration", lambda s: s["trajectory"].update(duration=math.nan),
     "[trajectory] duration = nan is not a finite number"),
    ("trajectory.duration", lambda s: s["trajectory"].update(duration=0.0),
     "[trajectory] duration = 0.0 is not above 0"),
    ("trajectory.duration_bounds", lambda s: s["trajectory"].update(duration_bounds=[3.0, 1.0]),
     "[trajectory] duration_bounds = [3.0, 1.0] is not [min, max]: its min 3.0 is above its "
     "max 1.0"),
    ("trajectory.duration_bounds", lambda s: s["trajectory"].update(duration_bounds=[2.0, 3.0]),
     "[trajectory] duration = 1.2 is outside duration_bounds [2.0, 3.0]"),
    ("trajectory.duration_bounds", lambda s: s["trajectory"].update(duration_bounds=[0, 3.0]),
     "[trajectory] duration_bounds.0 = 0.0 is not above 0"),
    ("trajectory.passive", lambda s: s["trajectory"].update(passive=3),
     "[trajectory] passive = 3 is not a string"),
    ("solver.hessian", lambda s: s.update(solver={"hessian": "exact"}),
     '[solver] hessian = "exact" is not "auto", "limited-memory", "gauss-newton" or "newton"'),
    ("model.urdf", lambda s: s["model"].update(urdf=42), "[model] urdf = 42 is not a file path"),
    ("model.urdf", lambda s: s["model"].update(urdf="missing.urdf"),
     "[model] urdf: "),
    ("initial.primitives", lambda s: s.update(initial={"primitives": 5}),
     "[initial] primitives = 5 is not a file path"),
    ("goal.q", lambda s: s.pop("goal"), "[goal] q is required"),
    ("goal.q", lambda s: s["goal"].update(q={"j1": -1.0, "j2": 2.6}),
     "[goal] q.j2 = 2.6 is above the joint's upper limit 2.5"),
    ("start.q", lambda s: s["start"].update(q=[-2.1, 0.0]),
     "[start] q.j1 = -2.1 is below the joint's lower limit -2.0"),
    ("start.q", lambda s: s["start"].update(q=[0.0, "a"]), '[start] q.j2 = "a" is not a number'),
    ("cost.weights", lambda s: s.update(cost={"weights": [1, 2, 3]}),
     "[cost] weights = [1, 2, 3] has 3 values, the model has 2 joints (j1, j2)"),
    ("cost.weights", lambda s: s.update(cost={"weights": {"j9": 1.0}}),
     "[cost] weights.j9: no joint named 'j9' (joints: j1, j2)"),
    ("drives.armature", lambda s: s.update(drives={"armature": {"j1": -1}}),
     "[drives] armature.j1 = -1.0 is below the minimum 0"),
    ("trajectory.locked", lambda s: s["trajectory"].update(locked="j1"),
     '[trajectory] locked = "j1" is not a list of joint names'),
    ("model.passive", lambda s: s["model"].update(passive=["j1", "j1"]),
     '[model] passive = ["j1", "j1"] names a joint twice'),
    ("trajectory.locked", lambda s: s["trajectory"].update(locked=["j1"]),
     "[trajectory] locked: joint 'j1' is locked at [start] q.j1 = 0.0 but [goal] q.j1 = -1.0"),
    ("model.gravity", lambda s: s["model"].update(gravity=[0, 0]),
     "[model] gravity = [0, 0] is not [gx, gy, gz], a list of 3 numbers"),
    ("payload.bounds", lambda s: s.update(payload={"link": "tip", "bounds": [-1.0, 2.0]}),
     "[payload] bounds.0 = -1.0 is below the minimum 0"),
    ("payload.mass", lambda s: s.update(payload={"link": "tip", "mass": 3.0,
                                                 "bounds": [0.0, 2.0]}),
     "[payload] mass = 3.0 is outside the payload bounds [0.0, 2.0]"),
    ("payload.link", lambda s: s.update(payload={"link": "nowhere"}),
     "[payload] link: no link named 'nowhere'"),
    ("initial.control_points", lambda s: s.update(initial={"control_points": [[0, 0], [1]]}),
     "[initial] control_points = [[0, 0], [1]] is not a list of rows of equal length"),
    ("initial.control_points", lambda s: s.update(initial={"control_points": [[0, "a"]]}),
     '[initial] control_points.0.1 = "a" is not a number'),
    ("solver.ipopt", lambda s: s.update(solver={"ipopt": {"mu_strategy": [1]}}),
     "[solver] ipopt.mu_strategy = [1] is not a string, a finite number or a boolean"),
    ("solver.ipopt", lambda s: s.update(solver={"ipopt": 3}), "[solver] ipopt = 3 is not a table"),
    ("cartesian.position", lambda s: free_end(s, {"position": [1.0, 2.0]}),
     "[[cartesian]] 1 position = [1.0, 2.0] is not [x, y, z], a list of 3 numbers"),
    ("cartesian.axes", lambda s: free_end(s, {"position": [0.5, 0, 0.5], "axes": "xw"}),
     '[[cartesian]] 1 axes = "xw" is not letters of \'xyz\''),
    ("cartesian.at", lambda s: s.update(cartesian=[{"link": "tip", "position": [0.5, 0, 0.5],
                                                    "at": 5.0}]),
     "[[cartesian]] 1 at = 5.0 is after the motion's end, 1.2 s"),
    ("cartesian.at", lambda s: s.update(cartesian=[{"link": "tip", "position": [0.5, 0, 0.5],
                                                    "at": "end"}]),
     "[[cartesian]] 1 (link 'tip') is 0.162178 m from its target at the end, which is fixed: "
     "the [goal] q there must meet it, or set [trajectory] free_end = true"),
    ("cartesian.during", lambda s: s.update(cartesian=[{"link": "tip", "during": [1.0, 0.5],
                                                        "lower": {"z": 0.1}}]),
     "[[cartesian]] 1 during = [1.0, 0.5] is not [t0, t1] with t0 < t1"),
    ("cartesian.lower", lambda s: s.update(cartesian=[{"link": "tip", "lower": {"w": 0.1}}]),
     "[[cartesian]] 1 lower.w: is not an axis x, y or z"),
    ("loop.frames", lambda s: s.update(loop=[{"frames": "tip"}]),
     '[[loop]] 1 frames = "tip" is not a list of URDF link names'),
    ("loop.tolerance", lambda s: s.update(loop=[{"frames": ["tip", "base"], "tolerance": 0.0}]),
     "[[loop]] 1 tolerance = 0.0 is not above 0"),
    ("trajectory.duration", lambda s: s["trajectory"].update(duration=0.2),
     "joint 'j1' travels 1 rad from [start] q to [goal] q, which takes at least 0.25 s at its "
     "velocity limit 4 rad/s, but [trajectory] duration is 0.2 s"),
    ("limits.acceleration", lambda s: s["limits"].update(acceleration=10.0)
     or s["trajectory"].update(duration=0.5),
     "joint 'j1' travels 1 rad from [start] q to [goal] q, which takes at least 0.6325 s at its "
     "acceleration limit 10 rad/s², but [trajectory] duration is 0.5 s"),
    ("limits.acceleration", lambda s: s["limits"].update(acceleration=20.0)
     or s["trajectory"].update(duration=0.4),
     "joint 'j1' travels 1 rad from [start] q to [goal] q, which takes at least 0.45 s at its "
     "velocity limit 4 rad/s and acceleration limit 20 rad/s², but [trajectory] duration is "
     "0.4 s"),
    ("payload.mass", lambda s: quintic(s, {"link": "tip", "mass": 10.0}),
     "[start] q: joint 'j1' needs 100.1 N m to hold the start at rest (gravity and the payload "
     "of 10 kg), above its effort limit 40 N m"),
    ("cartesian.position", lambda s: free_end(s, {"position": [2.0, 0.0, 0.0]}),
     "[[cartesian]] 1 position = [2.0, 0.0, 0.0] is 2 m from a point on the axis of joint 'j1', "
     "out of the reach of link 'tip': its point stays within 0.9 m of it"),
    ("cartesian.position", lambda s: free_end(s, {"position": [0.0, 9.0, 0.95], "axes": "xz"}),
     "is 0.95 m from a point on the axis of joint 'j1' (in x, z), out of the reach"),
]


def solve_file(tmp_path: Path, text: str, *extra: str) -> Tuple[int, str, str]:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    (tmp_path / "bad.toml").write_text(text)
    r = run_cli("solve", tmp_path / "bad.toml", "-o", tmp_path / "r.npz", "--quiet", *extra)
    return r.code, r.out, r.err


@pytest.mark.parametrize("path,edit,message", BATTERY, ids=[m[:60] for _, _, m in BATTERY])
def test_bad_file_is_one_line_naming_its_cause(tmp_path: Path, path: str, edit: Edit,
                                                message: str) -> None:
    spec = copy.deepcopy(arm())
    edit(spec)
    code, out, err = solve_file(tmp_path, _toml(spec))
    assert code == 1 and out == "", (code, out, err)
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"poe solve: error: {tmp_path / 'bad.toml'}: "), err
    assert message in err, err
    assert "Traceback" not in err and "poe_status" not in err
    assert not (tmp_path / "r.npz").exists()  # refused before the solve


def test_the_battery_covers_every_kind() -> None:
    kinds = {k.kind for keys in _schema.TABLES.values() for k in keys.values()}
    arrays = tuple(f"{table}." for table in _schema.ARRAY_TABLES)
    tried = {_schema.key(*_dotted.split_key(p if not p.startswith(arrays) else
                                            p.replace(".", ".0.", 1))[:2]).kind
             for p, _, _ in BATTERY}
    assert kinds <= tried, f"kinds no bad file tries: {sorted(kinds - tried)}"
    assert len(BATTERY) >= 30


@pytest.mark.parametrize("text,message", [
    ("[trajectory\n", "not valid TOML"),
    ('[model]\nurdf = "two.urdf"\n[goal]\nq = 0.0\n[junk]\n', "unknown table [junk]"),
    ('[model]\nurdf = "two.urdf"\n[goal]\nq = 0.0\n[trajectory]\ndegre = 3\n',
     "unknown key 'degre' in [trajectory]"),
    ('[model]\nurdf = "two.urdf"\ngoal = 3\n', "unknown key 'goal' in [model]"),
    ('[model]\nurdf = "two.urdf"\n[[goal]]\nq = 0.0\n', "[goal] is one table, not an array"),
    ('model = 3\n', "[model] must be a table"),
    ('[model]\nurdf = "two.urdf"\n[trajectory]\nfree_start = true\n[goal]\nq = 0.0\n'
     '[[cartesian]]\nlink = "tip"\nposition = [0.5, 0, 0.5]\n[[cartesian]]\nlink = "tip"\n',
     "[[cartesian]] 2 position is required"),
])
def test_bad_toml_is_one_line(tmp_path: Path, text: str, message: str) -> None:
    code, _, err = solve_file(tmp_path, text)
    assert code == 1 and len(err.splitlines()) == 1 and message in err, err


def test_a_free_end_needs_no_goal(tmp_path: Path) -> None:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    spec = arm()
    spec.pop("goal")
    spec["trajectory"]["free_end"] = True
    spec["cost"] = {"terminal_weight": 10.0, "terminal_target": [0.3, 0.3]}
    assert poe.Problem.from_dict(spec, tmp_path).q_end.tolist() == [0.0, 0.0]


def test_shipped_problems_pass_the_checks() -> None:
    """No false alarm: the shipped problems solve, so nothing rules them out."""
    for path in sorted(PROBLEMS.glob("*.toml")):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert poe.Problem.from_toml(path).check() == [], path


def test_a_reachable_target_is_not_refused(tmp_path: Path) -> None:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    spec = arm()
    free_end(spec, {"position": [0.6, 0.0, 0.6]})
    assert poe.Problem.from_dict(spec, tmp_path).check() == []


def test_a_target_beyond_every_sampled_reach_warns(tmp_path: Path) -> None:
    """j2 within [0.5, 2.5] rad: the tip reaches 0.872 m from j1's axis at
    most, below the triangle bound 0.9 m; a target 0.885 m away may be out
    of reach (a warning, the solve goes on), and 0.95 m surely is."""
    (tmp_path / "two.urdf").write_text(TWO_LINK.replace('lower="-2.5"', 'lower="0.5"'))
    spec = arm()
    spec["start"]["q"] = [0.0, 1.0]
    free_end(spec, {"position": [0.885, 0.0, 0.0]})
    problem = poe.Problem.from_dict(spec, tmp_path, "w.toml")
    w = problem.check()
    assert len(w) == 1 and "w.toml: [[cartesian]] 1 position = [0.885, 0.0, 0.0] is 0.885 m" in w[0]
    reach = float(re.search(r"the joint limits \(([0-9.]+) m", w[0]).group(1))
    assert reach <= math.sqrt(0.41 + 0.4 * math.cos(0.5)) < 0.885, w[0]
    with pytest.warns(poe.ProblemWarning, match="may be out of reach"):
        problem.solve(max_iter=1)


def test_the_torque_check_takes_the_best_payload_mass(tmp_path: Path) -> None:
    """A free payload mass: refused only when no mass within its bounds can
    be held; the message gives the mass that needs the least torque."""
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    spec = arm()
    quintic(spec, {"link": "tip", "mass": 1.0, "bounds": [0.0, 20.0]})
    assert poe.Problem.from_dict(spec, tmp_path).check() == []
    spec["payload"] = {"link": "tip", "mass": 10.0, "bounds": [8.0, 20.0]}
    cubic = {**spec, "trajectory": {**spec["trajectory"], "degree": 3}}
    assert poe.Problem.from_dict(cubic, tmp_path).check() == []  # it may fall
    with pytest.raises(poe.ProblemError) as e:
        poe.Problem.from_dict(spec, tmp_path).check()
    model = poe.Model.from_urdf(tmp_path / "two.urdf")
    arm_only = model.gravity_torque(np.zeros(2))[0]
    need = abs(arm_only) + 8.0 * 9.81 * 0.9  # the 8 kg point 0.9 m out on a level arm
    assert f"needs {need:.4g} N m to hold the start at rest" in str(e.value), str(e.value)
    assert "best mass within [8, 20] kg, 8 kg" in str(e.value)


def test_a_failed_solve_names_the_rows_violated_most(tmp_path: Path) -> None:
    """A swing too fast for j1's effort limit: not ruled out by the ends,
    Ipopt stops unconverged, and the rows named first are those whose
    torque, recomputed from the result's B-spline by RNEA, is farthest
    outside the limit."""
    spec = arm()
    spec["trajectory"]["duration"] = 0.3
    spec["start"]["q"], spec["goal"]["q"] = [-1.5, 0.0], [1.5, 0.0]
    spec["limits"] = {"torque": True, "check_points": 20}
    code, out, err = solve_file(tmp_path, _toml(spec), "--max-iter", "20")
    assert code == 3 and err == "", err
    r = poe.Result.load(tmp_path / "r.npz")
    assert not r.success and len(r.violations) == 5
    assert "the constraints violated most at the last iterate:" in out
    assert all(v in out for v in r.violations)
    model = poe.Model.from_urdf(tmp_path / "two.urdf")
    t = np.linspace(0, r.duration, 20)
    tau = model.inverse_dynamics(*r.spline().sample(t))
    excess = np.abs(tau) - model.effort_limit
    k, j = np.unravel_index(np.argmax(excess), excess.shape)
    m = re.match(r"torque of joint '(\w+)' at t = ([0-9.e-]+) s: ([0-9.e-]+) N m, limit "
                 r"\[-40, 40\] N m", r.violations[0])
    assert m, r.violations[0]
    assert m.group(1) == model.joint_names[j] and float(m.group(2)) == pytest.approx(t[k], 1e-3)
    assert float(m.group(3)) == pytest.approx(tau[k, j], 1e-3)


def test_a_converged_solve_names_no_rows(tmp_path: Path) -> None:
    code, out, _ = solve_file(tmp_path, _toml(arm()))
    assert code == 0 and "violated" not in out
    assert poe.Result.load(tmp_path / "r.npz").violations == ()


WRONG = ["x", True, 1.5, -3, 0, math.nan, math.inf, [1.0], [[1.0, "a"]], {"j1": "a"}, {}]


def test_no_value_of_any_key_escapes_as_another_error(tmp_path: Path) -> None:
    """Every key of the schema set to each of a set of wrong values: the
    problem is built and checked, or refused with ProblemError or
    ModelError, never another exception (which the CLI would show as a
    traceback)."""
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    refused = 0
    for table, keys in _schema.TABLES.items():
        for name in keys:
            for value in WRONG:
                spec = arm()
                if table in _schema.ARRAY_TABLES:
                    free_end(spec, {"position": [0.5, 0.0, 0.5], name: value})
                else:
                    spec.setdefault(table, {})[name] = value
                try:
                    poe.Problem.from_dict(spec, tmp_path, "w.toml").check()
                except (poe.ProblemError, poe.ModelError) as e:
                    assert "\n" not in str(e) and str(e).startswith("w.toml: "), str(e)
                    refused += 1
    assert refused > 0.8 * sum(len(k) for k in _schema.TABLES.values()) * len(WRONG)
