"""The Python API beyond the Pinocchio comparison: batch forms equal loops
of single calls, identities between the algorithms, copies and threads,
the gravity setter, and the docstring examples (run as doctests)."""
from __future__ import annotations

import doctest
import importlib
import threading
from typing import Any, Callable, List

import numpy as np
import pytest

import poe
from conftest import assert_close, central_differences
from urdfgen import random_urdf


@pytest.fixture(scope="module")
def tree() -> poe.Model:
    return poe.Model.from_urdf_string(random_urdf(30, 25))


def states(model: poe.Model, count: int, seed: int = 0) -> List[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-2, 2, (count, model.nq)) for _ in range(3)]


BATCHED: List[Callable[..., Any]] = [
    lambda m, q, qd, qdd: m.inverse_dynamics(q, qd, qdd),
    lambda m, q, qd, qdd: m.inverse_dynamics_derivatives(q, qd, qdd),
    lambda m, q, qd, qdd: m.forward_dynamics(q, qd, qdd),
    lambda m, q, qd, qdd: m.forward_dynamics_derivatives(q, qd, qdd),
    lambda m, q, qd, qdd: m.gravity_torque(q),
    lambda m, q, qd, qdd: m.mass_matrix(q),
    lambda m, q, qd, qdd: m.frame_pose(q, m.link_names[-1]),
    lambda m, q, qd, qdd: m.jacobian(q, m.link_names[-1], point=[0.1, 0.2, 0.3], frame="body"),
]


@pytest.mark.parametrize("k", range(len(BATCHED)))
def test_batch_equals_loop(tree: poe.Model, k: int) -> None:
    f = BATCHED[k]
    q, qd, qdd = states(tree, 7, k)
    batch = f(tree, q, qd, qdd)
    single = [f(tree, q[i], qd[i], qdd[i]) for i in range(7)]
    if isinstance(batch, tuple):
        for j, part in enumerate(batch):
            np.testing.assert_array_equal(part, np.stack([s[j] for s in single]))
    elif k == 0:
        # inverse_dynamics' batch form runs the data-parallel RNEA (poe_rnea_lanes, with its
        # own sine and cosine and, on AVX2, fused multiply-adds): equal to rounding
        # (test_batch.py has more); the others run the single call's C on every row.
        assert_close(batch, np.stack(single), "inverse_dynamics: batch vs loop", tol=1e-13)
    else:
        np.testing.assert_array_equal(batch, np.stack(single))


def test_single_state_paths_agree(tree: poe.Model) -> None:
    """One float64 state takes the fast path (poe._fastcall), anything else
    the general one: the same numbers either way, bit for bit."""
    import array
    q, qd, qdd = (s[0] for s in states(tree, 1, 9))
    one = [x.reshape(1, -1) for x in (q, qd, qdd)]  # (1, n): the general path
    for f in (lambda m, a, b, c: m.inverse_dynamics(a, b, c),
              lambda m, a, b, c: m.forward_dynamics(a, b, c),
              lambda m, a, b, c: m.mass_matrix(a)):
        fast = f(tree, q, qd, qdd)
        np.testing.assert_array_equal(fast, f(tree, *one)[0])
        np.testing.assert_array_equal(fast, f(tree, *(list(x) for x in (q, qd, qdd))))
        np.testing.assert_array_equal(fast, f(tree, *(array.array("d", x) for x in (q, qd, qdd))))
        ro = [x.copy() for x in (q, qd, qdd)]
        for x in ro:
            x.flags.writeable = False
        np.testing.assert_array_equal(fast, f(tree, *ro))
        assert fast.flags.writeable and fast.flags.c_contiguous
        assert f(tree, q, qd, qdd) is not fast  # a new array each call
    wide = np.stack([q, q], axis=1)  # a strided view and float32: converted, then computed
    np.testing.assert_array_equal(tree.inverse_dynamics(wide[:, 0], qd, qdd),
                                  tree.inverse_dynamics(q, qd, qdd))
    q32 = q.astype(np.float32)
    np.testing.assert_array_equal(tree.mass_matrix(q32), tree.mass_matrix(q32.astype(np.float64)))


def test_empty_batch(tree: poe.Model) -> None:
    z = np.zeros((0, tree.nq))
    assert tree.inverse_dynamics(z, z, z).shape == (0, tree.nq)
    assert tree.mass_matrix(z).shape == (0, tree.nq, tree.nq)
    assert tree.jacobian(z, tree.link_names[1]).shape == (0, 6, tree.nq)


def test_shapes(tree: poe.Model) -> None:
    n = tree.nq
    q = np.zeros(n)
    assert tree.inverse_dynamics(q, q, q).shape == (n,)
    assert all(x.shape == (n, n) for x in tree.inverse_dynamics_derivatives(q, q, q))
    assert tree.frame_pose(q, "base").shape == (4, 4)
    assert tree.jacobian(q, "base").shape == (6, n)
    Q = np.zeros((3, n))
    assert all(x.shape == (3, n, n) for x in tree.inverse_dynamics_derivatives(Q, Q, Q))
    assert all(x.shape == (n, n) for x in tree.forward_dynamics_derivatives(q, q, q))
    assert all(x.shape == (3, n, n) for x in tree.forward_dynamics_derivatives(Q, Q, Q))
    assert tree.frame_pose(Q, "base").shape == (3, 4, 4)


def test_identities(tree: poe.Model) -> None:
    """ABA undoes RNEA, dtau/dqdd is the mass matrix, g(q) = RNEA(q, 0, 0),
    and tau = M qdd + RNEA(q, qd, 0)."""
    q, qd, qdd = (s[0] for s in states(tree, 1, 5))
    tau = tree.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(tree.forward_dynamics(q, qd, tau), qdd, rtol=1e-9, atol=1e-9)
    M = tree.mass_matrix(q)
    np.testing.assert_allclose(tree.inverse_dynamics_derivatives(q, qd, qdd)[2], M, atol=1e-12)
    z = np.zeros(tree.nq)
    np.testing.assert_allclose(tree.gravity_torque(q), tree.inverse_dynamics(q, z, z), atol=1e-12)
    np.testing.assert_allclose(tau, M @ qdd + tree.inverse_dynamics(q, qd, z), atol=1e-10)


def test_derivatives_by_central_differences(tree: poe.Model) -> None:
    q, qd, qdd = (s[0] for s in states(tree, 1, 6))
    dq, dqd, _ = tree.inverse_dynamics_derivatives(q, qd, qdd)
    for k, d in ((0, dq), (1, dqd)):
        fd = central_differences(tree.inverse_dynamics, (q, qd, qdd), k)
        np.testing.assert_allclose(d, fd, atol=1e-6 * max(1, np.abs(d).max()))


def test_forward_dynamics_derivatives(tree: poe.Model) -> None:
    """dqdd/dq, dqdd/dqd by central differences of forward_dynamics,
    Minv the inverse of mass_matrix, and dqdd/dq = -Minv dtau/dq at the
    accelerations forward_dynamics gives."""
    q, qd, tau = (s[0] for s in states(tree, 1, 8))
    dq, dqd, Minv = tree.forward_dynamics_derivatives(q, qd, tau)
    for k, d in ((0, dq), (1, dqd)):
        fd = central_differences(tree.forward_dynamics, (q, qd, tau), k)
        np.testing.assert_allclose(d, fd, atol=1e-6 * max(1, np.abs(d).max()))
    np.testing.assert_allclose(Minv @ tree.mass_matrix(q), np.eye(tree.nq), atol=1e-9)
    qdd = tree.forward_dynamics(q, qd, tau)
    np.testing.assert_allclose(dq, -Minv @ tree.inverse_dynamics_derivatives(q, qd, qdd)[0],
                               atol=1e-9 * max(1, np.abs(dq).max()))


def test_jacobian_frames_agree(tree: poe.Model) -> None:
    """body = Ad-free rotation of world; spatial = world shifted to the origin."""
    q = states(tree, 1, 7)[0][0]
    name = tree.link_names[-1]
    p = np.array([0.05, -0.1, 0.2])
    H = tree.frame_pose(q, name)
    R, o = H[:3, :3], H[:3, 3]
    Jw = tree.jacobian(q, name, point=p)
    Jb = tree.jacobian(q, name, point=p, frame="body")
    Js = tree.jacobian(q, name, frame="spatial")
    np.testing.assert_allclose(Jb, np.vstack([R.T @ Jw[:3], R.T @ Jw[3:]]), atol=1e-12)
    pw = o + R @ p  # v_point = v_spatial + w x p_world
    np.testing.assert_allclose(Jw[3:], Js[3:] + np.cross(Jw[:3].T, pw).T, atol=1e-12)
    np.testing.assert_allclose(Jw[:3], Js[:3], atol=1e-15)


def test_gravity_setter_writes_the_model(arm: poe.Model) -> None:
    q = np.zeros(2)
    before = arm.gravity_torque(q)
    g = arm.gravity
    arm.gravity = [0.0, 0.0, -2 * 9.81]
    np.testing.assert_array_equal(g, [0, 0, -9.81])  # a value read keeps its value
    np.testing.assert_array_equal(arm.gravity, [0, 0, -19.62])
    np.testing.assert_allclose(arm.gravity_torque(q), 2 * before)
    arm.gravity = np.zeros(3)
    np.testing.assert_array_equal(arm.gravity_torque(q), [0, 0])
    assert arm._m.gravity[2] == 0.0


def test_copy_is_independent(arm: poe.Model) -> None:
    other = arm.copy()
    other.gravity = [0.0, 0.0, 0.0]
    assert arm.gravity[2] == -9.81
    assert other.joint_names == arm.joint_names
    np.testing.assert_array_equal(other.gravity_torque(np.zeros(2)), [0, 0])
    np.testing.assert_array_equal(other.upper, arm.upper)


def test_threads_share_a_model_safely(tree: poe.Model) -> None:
    """cffi releases the GIL in C calls: without the Model's lock, threads
    calling one Model would overwrite each other's scratch space (batches of
    256 states make such overlaps certain)."""
    work = [states(tree, 256, 10 + k) for k in range(4)]
    expected = [tree.inverse_dynamics(*w) for w in work]
    errors: List[str] = []

    def run(k: int) -> None:
        for rep in range(20):
            if not np.array_equal(tree.inverse_dynamics(*work[k]), expected[k]):
                errors.append(f"thread {k}, repetition {rep}")

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, f"wrong results in {len(errors)} calls: {errors[:3]}"


def test_repr_and_names(arm: poe.Model) -> None:
    assert repr(arm) == "<poe.Model 'two_link' from <string>: 2 joints, 4 links>"
    assert arm.joint_types == ("revolute", "revolute")
    assert isinstance(poe.ModelError("x"), ValueError)
    assert poe.status_string(0) == "ok"


@pytest.mark.parametrize("module", ["poe", "poe._model", "poe._loops", "poe._geometry",
                                    "poe.examples", "poe._urdf", "poe._export", "poe._cmodel",
                                    "poe._args", "poe.cli"])
def test_docstring_examples(module: str) -> None:
    mod = importlib.import_module(module)
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} doctest failures in {module}"


def test_public_api_is_typed_and_documented() -> None:
    import inspect
    from pathlib import Path

    assert (Path(poe.__file__).parent / "py.typed").is_file()
    for name, member in inspect.getmembers(poe.Model):
        if name.startswith("_"):
            continue
        assert member.__doc__, f"Model.{name} has no docstring"
        if inspect.isfunction(member):
            hints = member.__annotations__
            assert "return" in hints, f"Model.{name} has no return annotation"
