"""The problem file's schema (poe._schema): the defaults are the C
optimizer's (a problem file that gives no key fills poe_opt_problem and
poe_opt_options exactly as poe_opt_problem_defaults and
poe_opt_options_defaults do), the Hessian names are poe/opt.h's, and every
reader of a problem file fails with the one exception type."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import poe
from poe import _cproblem, _dotted, _motion, _schema
from poe._poe_cffi import ffi, lib
from poe.sweep import Sweep, SweepError
from test_problem import TWO_LINK

pytestmark = pytest.mark.skipif(not _cproblem.HAVE_OPTIMIZER, reason="built without Ipopt")


def minimal(tmp_path: Path) -> poe.Problem:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    return poe.Problem.from_dict({"model": {"urdf": "two.urdf"}, "goal": {"q": [0.5, -0.5]}},
                                 tmp_path, "minimal.toml")


def test_the_keys_with_c_defaults_are_those_the_c_sets() -> None:
    c_keys = {(k.table, k.name) for keys in _schema.TABLES.values() for k in keys.values()
              if k.c}
    assert c_keys == set(_cproblem.defaults())
    for table, name in c_keys:
        k = _schema.key(table, name)
        if k.choices:
            assert k.default in k.choices, (table, name, k.default)


def test_a_file_without_keys_gets_the_c_defaults(tmp_path: Path) -> None:
    problem = minimal(tmp_path)
    pb, want = problem.c.pb, ffi.new("poe_opt_problem *")
    assert lib.poe_opt_problem_defaults(want, problem.model._m) == lib.POE_OK
    n = problem.model.nq

    def get(s: object, field: str) -> object:  # "cost.effort" -> s.cost.effort
        for name in field.split("."):
            s = getattr(s, name)
        return s

    for field in ("trajectory.degree", "trajectory.control_points", "trajectory.free_start",
                  "trajectory.free_end", "trajectory.rest_start", "trajectory.rest_end",
                  "trajectory.duration", "trajectory.duration_min", "trajectory.duration_max",
                  "cost.effort", "cost.quadrature_points", "cost.passive", "path",
                  "integrated.steps", "limits.position", "limits.method", "limits.refine",
                  "limits.check_points", "payload.link", "cost.payload", "drives.enabled",
                  "drives.coulomb_speed", "ncartesian"):
        assert get(pb, field) == get(want, field), field
    for field in ("cost.weights", "cost.terminal_weight", "limits.velocity",
                  "limits.acceleration", "limits.jerk", "limits.torque", "drives.armature",
                  "drives.viscous",
                  "drives.coulomb", "trajectory.locked", "trajectory.start_velocity_set",
                  "trajectory.end_velocity_set"):
        assert list(get(pb, field))[:n] == list(get(want, field))[:n], field
    assert list(pb.cost.terminal_target)[:n] == [0.5, -0.5]  # the goal
    o, want_o = problem.c._options(), ffi.new("poe_opt_options *")
    lib.poe_opt_options_defaults(want_o)
    for field in ("tol", "max_iter", "max_cpu_time", "print_level", "finite_differences",
                  "derivative_test", "lbfgs_history", "hessian"):
        assert getattr(o, field) == getattr(want_o, field), field


def test_hessian_names_are_the_c_constants() -> None:
    assert _cproblem.HESSIANS == {"auto": lib.POE_HESSIAN_AUTO,
                                  "limited-memory": lib.POE_HESSIAN_LIMITED_MEMORY,
                                  "gauss-newton": lib.POE_HESSIAN_GAUSS_NEWTON,
                                  "newton": lib.POE_HESSIAN_NEWTON}
    assert _schema.key("solver", "hessian").choices == tuple(_cproblem.HESSIANS)


def test_types_of_keys() -> None:
    joints = ("j1", "j2")
    assert _dotted.type_error("solver.hessian", 3, joints, True) == "3 is not a string"
    assert _dotted.type_error("limits.position", 1, joints, True).startswith("1 is not a boolean")
    assert _dotted.type_error("limits.torque", True, joints, True) is None
    assert _dotted.type_error("limits.torque.j1", 40.0, joints, True) is None
    assert _dotted.type_error("limits.torque.j1", -4.0, joints, True) == "-4.0 is not above 0"
    assert _dotted.type_error("limits.torque", "on", joints, True).startswith(
        '"on" is not a boolean')
    assert _dotted.type_error("trajectory.degree", 3.0, joints, True) == \
        "3.0 is not an integer (3 or 5)"
    assert _dotted.type_error("start.q", [0, 1], joints, True).endswith("e.g. start.q.j1")
    assert _dotted.type_error("start.q.j2", "1", joints, True) == '"1" is not a number'
    assert _dotted.type_error("drives.armature.j1", -1, joints, True) == \
        "-1.0 is below the minimum 0"
    assert _dotted.type_error("start.q", [0, 1], joints, False) is None
    assert _dotted.type_error("cartesian.0.position.1", 0.5, joints, True) is None
    assert _schema.FILE_KEYS == ("model.urdf", "initial.primitives")
    assert [k.name for k in _schema.TABLES["start"].values() if k.per_joint] == ["q", "qd"]


@pytest.mark.parametrize("text,message", [(None, "cannot read it"),
                                          ("[model\n", "not valid TOML")])
def test_one_reader_one_exception(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "p.toml"
    if text is not None:
        path.write_text(text)
    with pytest.raises(poe.ProblemError, match=message):
        poe.Problem.from_toml(path)
    with pytest.raises(poe.ProblemError, match=message):
        _motion.problem_spec(path)
    (tmp_path / "s.toml").write_text('[sweep]\nproblem = "p.toml"\n')
    with pytest.raises(SweepError, match=f"s.toml: \\[sweep\\] problem: .*p.toml: {message}"):
        Sweep.from_toml(tmp_path / "s.toml")


def test_playback_adds_the_drive_terms(tmp_path: Path) -> None:
    """Playback.torque against numpy's formula of poe/actuator.h."""
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    drives = {"armature": [0.2, 0.1], "viscous": {"j2": 0.5}, "coulomb": 1.5,
              "coulomb_speed": 0.1}
    problem = poe.Problem.from_dict({"model": {"urdf": "two.urdf"}, "goal": {"q": 0.0},
                                     "drives": drives}, tmp_path)
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-1, 1, (5, 2)) for _ in range(3))
    want = problem.model.inverse_dynamics(q, qd, qdd) + np.array([0.2, 0.1]) * qdd + \
        np.array([0.0, 0.5]) * qd + 1.5 * np.tanh(qd / 0.1)
    np.testing.assert_allclose(problem.playback.torque(q, qd, qdd), want, rtol=1e-14,
                               atol=1e-14)
    np.testing.assert_allclose(problem.playback.torque(q[1], qd[1], qdd[1]), want[1],
                               rtol=1e-14, atol=1e-14)
