"""Bad arguments: each raises ValueError (KeyError for unknown link names)
with a message that names the argument and what is wrong with it."""
from __future__ import annotations

from typing import Any, Callable, Dict

import numpy as np
import pytest

import poe

N = 2  # joints of poe.examples.TWO_LINK_URDF

# Every state method, called with its state arguments.
METHODS: Dict[str, Callable[..., Any]] = {
    "inverse_dynamics": lambda m, a, b, c: m.inverse_dynamics(a, b, c),
    "inverse_dynamics_derivatives": lambda m, a, b, c: m.inverse_dynamics_derivatives(a, b, c),
    "forward_dynamics": lambda m, a, b, c: m.forward_dynamics(a, b, c),
    "forward_dynamics_derivatives": lambda m, a, b, c: m.forward_dynamics_derivatives(a, b, c),
}
ONE_ARG: Dict[str, Callable[..., Any]] = {
    "gravity_torque": lambda m, q: m.gravity_torque(q),
    "mass_matrix": lambda m, q: m.mass_matrix(q),
    "frame_pose": lambda m, q: m.frame_pose(q, "tool"),
    "jacobian": lambda m, q: m.jacobian(q, "tool"),
}
NAMES = {"inverse_dynamics": ("q", "qd", "qdd"), "inverse_dynamics_derivatives": ("q", "qd", "qdd"),
         "forward_dynamics": ("q", "qd", "tau"), "forward_dynamics_derivatives": ("q", "qd", "tau")}


@pytest.mark.parametrize("method", list(METHODS))
@pytest.mark.parametrize("which", [0, 1, 2])
def test_nan_names_argument_and_index(arm: poe.Model, method: str, which: int) -> None:
    args = [np.zeros(N) for _ in range(3)]
    args[which][1] = np.nan
    name = NAMES[method][which]
    with pytest.raises(ValueError, match=rf"{method}: {name}\[1\] is not finite$"):
        METHODS[method](arm, *args)


@pytest.mark.parametrize("method", list(METHODS))
def test_inf_in_a_batch_names_row_and_column(arm: poe.Model, method: str) -> None:
    args = [np.zeros((4, N)) for _ in range(3)]
    args[2][3, 0] = np.inf
    name = NAMES[method][2]
    with pytest.raises(ValueError, match=rf"{method}: {name}\[3\]\[0\] is not finite"):
        METHODS[method](arm, *args)


@pytest.mark.parametrize("method", list(ONE_ARG))
def test_nan_q_one_argument_methods(arm: poe.Model, method: str) -> None:
    with pytest.raises(ValueError, match=r"q\[0\] is not finite"):
        ONE_ARG[method](arm, np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match=r"q\[1\]\[1\] is not finite"):
        ONE_ARG[method](arm, np.array([[0.0, 0.0], [0.0, -np.inf]]))


@pytest.mark.parametrize("method", list(METHODS))
def test_wrong_shapes(arm: poe.Model, method: str) -> None:
    f = METHODS[method]
    z = np.zeros(N)
    first = NAMES[method][0]
    with pytest.raises(ValueError, match=rf"{first}: shape \(3,\), expected \(2,\) or \(N, 2\)"):
        f(arm, np.zeros(3), z, z)
    with pytest.raises(ValueError, match=rf"{first}: shape \(\), expected"):
        f(arm, 0.0, z, z)
    with pytest.raises(ValueError, match=rf"{first}: shape \(4, 3\), expected"):
        f(arm, np.zeros((4, 3)), np.zeros((4, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match=rf"{first}: shape \(1, 2, 2\), expected"):
        f(arm, np.zeros((1, 2, 2)), z, z)
    second, third = NAMES[method][1:]
    with pytest.raises(ValueError, match=rf"{third}: 3 states, the arguments before it have 5"):
        f(arm, np.zeros((5, 2)), z, np.zeros((3, 2)))
    with pytest.raises(ValueError, match=rf"{second}: shape \(3, 3\), expected"):
        f(arm, z, np.zeros((3, 3)), z)


@pytest.mark.parametrize("method", list(METHODS))
def test_a_single_state_broadcasts_against_a_batch(arm: poe.Model, method: str) -> None:
    f = METHODS[method]
    rng = np.random.default_rng(3)
    one, batch = rng.uniform(-1, 1, N), rng.uniform(-1, 1, (4, N))
    for k in range(3):  # the single state in each place
        args = [batch, batch, batch]
        args[k] = one
        got = f(arm, *args)
        explicit = [np.tile(a, (4, 1)) if a.ndim == 1 else a for a in args]
        want = f(arm, *explicit)
        for g, w in zip(got if isinstance(got, tuple) else (got,),
                        want if isinstance(want, tuple) else (want,)):
            assert g.shape[0] == 4
            np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("method", list(ONE_ARG))
def test_wrong_shape_one_argument_methods(arm: poe.Model, method: str) -> None:
    with pytest.raises(ValueError, match=r"q: shape \(1,\), expected \(2,\) or \(N, 2\)"):
        ONE_ARG[method](arm, np.zeros(1))


@pytest.mark.parametrize("dtype", [np.float32, np.int64, np.int8, np.uint16, np.dtype(">f8")])
def test_any_real_dtype_is_converted(arm: poe.Model, dtype: Any) -> None:
    """Each as its value in float64: the same results as float64 arrays of it."""
    rng = np.random.default_rng(5)
    x = rng.integers(-2, 3, (3, N)).astype(np.uint16 if dtype == np.uint16 else np.int64) % 3
    q, qd, qdd = (np.asarray(r, dtype=dtype) for r in x)
    ref = [np.asarray(r, dtype=np.float64) for r in (q, qd, qdd)]
    for name, f in METHODS.items():
        got, want = f(arm, q, qd, qdd), f(arm, *ref)
        for g, w in zip(got if isinstance(got, tuple) else (got,),
                        want if isinstance(want, tuple) else (want,)):
            np.testing.assert_array_equal(g, w, err_msg=f"{name} with {np.dtype(dtype)}")
    for name, g in ONE_ARG.items():
        np.testing.assert_array_equal(g(arm, q), g(arm, ref[0]), err_msg=name)
    np.testing.assert_array_equal(arm.inverse_dynamics(np.zeros(N, int), [0, 0], (0.0, 0.0)),
                                  arm.gravity_torque(np.zeros(N)))


@pytest.mark.parametrize("dtype", [np.complex128, np.bool_, "U3"])
def test_values_that_are_not_real_numbers(arm: poe.Model, dtype: Any) -> None:
    z = np.zeros(N)
    bad = np.zeros(N, dtype=dtype)
    with pytest.raises(ValueError, match=rf"qd: dtype {np.dtype(dtype)}, expected real numbers"):
        arm.inverse_dynamics(z, bad, z)
    with pytest.raises(ValueError, match=r"q: dtype .*, expected real numbers"):
        arm.mass_matrix(bad)


def test_any_memory_layout_is_converted(arm: poe.Model) -> None:
    """Strided views and Fortran order: the same results as C-ordered copies."""
    rng = np.random.default_rng(6)
    big = rng.uniform(-1, 1, (6, 2 * N))
    strided = big[0, ::2]
    fortran = np.asfortranarray(big[:3, :N])
    for name, f in METHODS.items():
        for args in ((strided, strided, strided), (fortran, fortran, fortran),
                     (big[:3, ::2], fortran, big[3:, N:])):
            got = f(arm, *args)
            want = f(arm, *[np.ascontiguousarray(a) for a in args])
            for g, w in zip(got if isinstance(got, tuple) else (got,),
                            want if isinstance(want, tuple) else (want,)):
                np.testing.assert_array_equal(g, w, err_msg=name)
    for name, g in ONE_ARG.items():
        np.testing.assert_array_equal(g(arm, big[:, N:].T[:N].T), g(arm, big[:, N:].copy()),
                                      err_msg=name)
        np.testing.assert_array_equal(g(arm, strided), g(arm, strided.copy()), err_msg=name)


def test_not_numbers(arm: poe.Model) -> None:
    with pytest.raises(ValueError, match=r"q: cannot be read as an array of floats"):
        arm.inverse_dynamics(["a", "b"], [0, 0], [0, 0])
    with pytest.raises(ValueError, match=r"q: cannot be read as an array of floats"):
        arm.gravity_torque([[0.0], [0.0, 1.0]])


def test_sequences_and_read_only_arrays_are_accepted(arm: poe.Model) -> None:
    ro = np.array([0.1, 0.2])
    ro.flags.writeable = False
    expected = arm.inverse_dynamics(np.array([0.1, 0.2]), np.zeros(2), np.zeros(2))
    np.testing.assert_array_equal(arm.inverse_dynamics(ro, [0, 0], (0.0, 0.0)), expected)


def test_unknown_link_is_a_key_error(arm: poe.Model) -> None:
    with pytest.raises(KeyError, match=r"no link named 'hand'.*links: base, upper_arm"):
        arm.frame_pose(np.zeros(N), "hand")
    with pytest.raises(KeyError, match=r"no link named 'hand'"):
        arm.jacobian(np.zeros(N), "hand")
    with pytest.raises(KeyError, match=r"no link named 3"):
        arm.frame_pose(np.zeros(N), 3)  # type: ignore[arg-type]


def test_jacobian_arguments(arm: poe.Model) -> None:
    q = np.zeros(N)
    with pytest.raises(ValueError, match=r"jacobian: frame 'local', expected one of 'world', "
                                         r"'body', 'spatial'"):
        arm.jacobian(q, "tool", frame="local")
    with pytest.raises(ValueError, match=r"point: shape \(2,\), expected \(3,\)"):
        arm.jacobian(q, "tool", point=[0.0, 1.0])
    with pytest.raises(ValueError, match=r"point: not finite"):
        arm.jacobian(q, "tool", point=[0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r"point: dtype complex128, expected real numbers"):
        arm.jacobian(q, "tool", point=np.zeros(3, dtype=complex))
    np.testing.assert_array_equal(arm.jacobian(q, "tool", point=np.ones(3, dtype=np.float32)),
                                  arm.jacobian(q, "tool", point=[1.0, 1.0, 1.0]))


def test_gravity_setter_checks(arm: poe.Model) -> None:
    with pytest.raises(ValueError, match=r"gravity: shape \(2,\), expected \(3,\)"):
        arm.gravity = [0.0, 1.0]
    with pytest.raises(ValueError, match=r"gravity: not finite"):
        arm.gravity = [0.0, np.inf, 1.0]
    np.testing.assert_array_equal(arm.gravity, [0, 0, -9.81])


def test_model_arrays_are_read_only(arm: poe.Model) -> None:
    for name in ("gravity", "lower", "upper", "velocity_limit", "effort_limit", "damping",
                 "friction"):
        a = getattr(arm, name)
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0


def test_overflow_is_reported(arm: poe.Model) -> None:
    with pytest.raises(ValueError, match=r"inverse_dynamics: the result is not finite"):
        arm.inverse_dynamics(np.zeros(N), np.full(N, 1e200), np.zeros(N))
    with pytest.raises(ValueError, match=r"the result is not finite at row 1"):
        arm.inverse_dynamics(np.zeros((2, N)), np.array([[0.0, 0.0], [1e200, 0.0]]),
                             np.zeros((2, N)))


def test_export_c_name_must_be_a_c_identifier(arm: poe.Model) -> None:
    for bad in ("2arm", "my-arm", "static", "", "a b"):
        with pytest.raises(ValueError, match="is not a valid C identifier"):
            arm.export_c(bad)
