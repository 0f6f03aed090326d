"""The batch form of inverse_dynamics: (N, n) states run through the
data-parallel RNEA (poe_rnea_lanes, 8 states per pass, in the best of its
builds the CPU runs: the core's, AVX2 + FMA, AVX-512; shared with a helper
thread from 512 states on when the process may use two CPUs). In every
build this CPU has: against Pinocchio state by state, against single calls
for every N around the pass size and the helper's chunks, with angles
beyond the range of its vectorized sine, and the failure reports (the
first bad row, as the row-by-row loop gives it); one thread against two,
concurrent batches, and a batch after fork."""
from __future__ import annotations

import os
import signal
import threading
from pathlib import Path

import numpy as np
import pytest

import poe
from poe._poe_cffi import ffi, lib
from conftest import PinRef, assert_close, pin_from_urdf, pin_from_urdf_string
from urdfgen import for_pinocchio, random_urdf

# Single calls and the batch differ by rounding only.
TOL_LOOP = 1e-13


@pytest.fixture(scope="module")
def tree() -> poe.Model:
    return poe.Model.from_urdf_string(random_urdf(31, 23))


ISA = ["baseline", "avx2", "avx512"]


@pytest.fixture(params=range(len(ISA)), ids=ISA)
def isa(request: pytest.FixtureRequest):
    """Batches of the test in one build of poe_rnea_lanes (skipped if the CPU
    cannot run it); the best again afterwards."""
    got = lib.poepy_set_batch_isa(request.param)
    try:
        if got != request.param:
            pytest.skip(f"this CPU does not run the {ISA[request.param]} build")
        yield request.param
    finally:
        lib.poepy_set_batch_isa(2)


def states(n: int, N: int, seed: int, scale: float = 3.0):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-scale, scale, (N, n)) for _ in range(3)]


def loop(model: poe.Model, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    return np.array([model.inverse_dynamics(q[i], qd[i], qdd[i]) for i in range(len(q))])


@pytest.mark.parametrize("path", ["ur_description/urdf/ur5_robot.urdf",
                                  "panda_description/urdf/panda.urdf",
                                  "talos_data/robots/talos_reduced.urdf"])
def test_batch_matches_pinocchio(robots: Path, path: str, isa: int) -> None:
    urdf = robots / path
    model = poe.Model.from_urdf(urdf)
    ref = PinRef(model, pin_from_urdf(urdf))
    q, qd, qdd = states(model.nq, 4099, 1)
    tau = model.inverse_dynamics(q, qd, qdd)
    want = np.array([ref.back(ref.pin.rnea(ref.model, ref.data, ref.q(q[i]), ref.v(qd[i]),
                                           ref.v(qdd[i]))) for i in range(len(q))])
    assert_close(tau, want, f"{model.name}: batch of {len(q)} vs pin.rnea")


def test_random_tree_batch_matches_pinocchio(isa: int) -> None:
    text = random_urdf(32, 30)  # prismatic joints, general axes
    model = poe.Model.from_urdf_string(text)
    ref = PinRef(model, pin_from_urdf_string(for_pinocchio(text)))
    q, qd, qdd = states(model.nq, 301, 2)
    want = np.array([ref.back(ref.pin.rnea(ref.model, ref.data, ref.q(q[i]), ref.v(qd[i]),
                                           ref.v(qdd[i]))) for i in range(len(q))])
    assert_close(model.inverse_dynamics(q, qd, qdd), want, "random tree: batch vs pin.rnea")


@pytest.mark.parametrize("N", [1, 2, 7, 8, 9, 16, 17, 127, 129, 511, 512, 513, 4099])
def test_batch_equals_single_calls(tree: poe.Model, N: int, isa: int) -> None:
    q, qd, qdd = states(tree.nq, N, N)
    assert_close(tree.inverse_dynamics(q, qd, qdd), loop(tree, q, qd, qdd),
                 f"batch of {N} vs single calls", tol=TOL_LOOP)


def test_large_angles(tree: poe.Model, isa: int) -> None:
    """|q| up to 1e5 (the vectorized sine's range reduction) and beyond 2^20
    (libm's sine, lane by lane), mixed in the passes."""
    rev = [i for i, t in enumerate(tree.joint_types) if t != "prismatic"]
    q, qd, qdd = states(tree.nq, 40, 3)
    q[::3, rev] *= 3e4
    q[1::5, rev[0]] = 3e6
    q[7, rev[2]] = -1e300
    assert_close(tree.inverse_dynamics(q, qd, qdd), loop(tree, q, qd, qdd),
                 "large angles: batch vs single calls", tol=TOL_LOOP)


def test_one_thread_equals_two(tree: poe.Model) -> None:
    q, qd, qdd = states(tree.nq, 5000, 4)
    lib.poepy_set_threads(2)
    try:
        two = tree.inverse_dynamics(q, qd, qdd)
        lib.poepy_set_threads(1)
        one = tree.inverse_dynamics(q, qd, qdd)
    finally:
        lib.poepy_set_threads(2)
    np.testing.assert_array_equal(one, two)


@pytest.mark.parametrize("threads", [1, 2])
def test_first_bad_row_is_reported(tree: poe.Model, threads: int, isa: int) -> None:
    N, n = 5000, tree.nq
    lib.poepy_set_threads(threads)
    try:
        q, qd, qdd = states(n, N, 5)
        qd[4001, 3] = np.nan  # in the second thread's half
        with pytest.raises(ValueError, match=r"inverse_dynamics: qd\[4001\]\[3\] is not finite"):
            tree.inverse_dynamics(q, qd, qdd)
        qdd[4003, 0] = np.inf  # the same pass, a later row: the first one is reported
        with pytest.raises(ValueError, match=r"qd\[4001\]\[3\] is not finite"):
            tree.inverse_dynamics(q, qd, qdd)
        q[2500, 1] = 1e200  # an overflow, in an earlier row
        qd[2500, 1] = 1e200
        with pytest.raises(ValueError, match=r"the result is not finite at row 2500"):
            tree.inverse_dynamics(q, qd, qdd)
        q[9, n - 1] = -np.inf  # the first thread's first passes
        with pytest.raises(ValueError, match=r"q\[9\]\[%d\] is not finite" % (n - 1)):
            tree.inverse_dynamics(q, qd, qdd)
    finally:
        lib.poepy_set_threads(2)


def test_row_by_row_equals_single_calls(tree: poe.Model) -> None:
    """poepy_set_batch_isa(-1): the loop of poe_rnea calls (no
    poe_rnea_lanes), for benchmarks: bit for bit the single calls."""
    q, qd, qdd = states(tree.nq, 50, 6)
    try:
        assert lib.poepy_set_batch_isa(-1) == -1
        rows = tree.inverse_dynamics(q, qd, qdd)
    finally:
        lib.poepy_set_batch_isa(2)
    np.testing.assert_array_equal(rows, loop(tree, q, qd, qdd))


def test_kernel_names() -> None:
    names = {lib.poepy_set_batch_isa(k): ffi.string(lib.poepy_batch_kernel()).decode()
             for k in range(-1, len(ISA))}
    lib.poepy_set_batch_isa(2)
    assert names[-1] == "row by row (poe_rnea)"
    assert names[0] == "baseline (the core's flags)"
    assert names.get(1, "AVX2 + FMA") == "AVX2 + FMA"
    assert names.get(2, "AVX-512") == "AVX-512"


def test_set_threads_clamps() -> None:
    assert lib.poepy_set_threads(-1) == 1
    assert lib.poepy_set_threads(99) == 2
    assert lib.poepy_set_threads(2) == 2  # the default


def test_concurrent_batches(tree: poe.Model) -> None:
    """Python threads running batches at once, on copies and on one shared
    Model: one batch at a time is shared with the helper thread, the others
    run alone; every result is the same, bit for bit."""
    q, qd, qdd = states(tree.nq, 3000, 7)
    want = tree.inverse_dynamics(q, qd, qdd)
    models = [tree.copy() for _ in range(3)] + [tree, tree]
    errors: list = []

    def work(model: poe.Model) -> None:
        try:
            for _ in range(15):
                if not np.array_equal(model.inverse_dynamics(q, qd, qdd), want):
                    errors.append("a different result")
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(m,)) for m in models]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert not any(t.is_alive() for t in threads), "a batch did not finish"
    assert not errors, errors


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork")
def test_batch_after_fork(tree: poe.Model) -> None:
    """A child forked after batches (the helper thread started) runs its own."""
    q, qd, qdd = states(tree.nq, 3000, 8)
    want = tree.inverse_dynamics(q, qd, qdd)
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: answer within 30 s, then leave without cleaning up
        try:
            signal.alarm(30)
            ok = all(np.array_equal(tree.inverse_dynamics(q, qd, qdd), want) for _ in range(5))
            os.write(w, b"1" if ok else b"0")
        finally:
            os._exit(0)
    os.close(w)
    got = os.read(r, 1)
    os.close(r)
    os.waitpid(pid, 0)
    assert got == b"1", "the child's batches failed or hung"
