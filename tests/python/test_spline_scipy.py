"""poe.BSpline against an independent implementation, scipy.interpolate.BSpline:
random degrees 1..5, random non-decreasing knot vectors (clamped
and unclamped, interior knots repeated up to the degree), random control
points; position and the first three derivatives at random times, and the
basis (identity control points) summing to one.

poe maps the knot domain [u_p, u_m] onto [0, T]: t = T (u - u_p) / (u_m - u_p),
so d^k q / dt^k = (u_m - u_p)^k / T^k d^k q / du^k. Tolerance 1e-10 relative to
the scale of each derivative.

At the end of the domain, T, poe's value is the limit from inside the domain
(it uses the last nonempty knot interval); scipy's is 0 when that interval is
empty (repeated end knots of an unclamped vector), so there scipy is asked one
ulp inside.
"""
from __future__ import annotations

import numpy as np
import pytest

import poe

scipy_interpolate = pytest.importorskip("scipy.interpolate")


def random_knots(rng: np.random.Generator, degree: int, m: int, clamped: bool) -> np.ndarray:
    """m + degree + 1 non-decreasing knots; interior knots repeated at most
    `degree` times (so the curve stays continuous)."""
    count = m + degree + 1
    while True:
        inner = np.sort(rng.uniform(0.0, 1.0, count))
        repeat = rng.random(count) < 0.2  # some knots repeated
        for k in range(1, count):
            if repeat[k]:
                inner[k] = inner[k - 1]
        inner = np.sort(inner)
        if clamped:
            inner[:degree + 1] = inner[0]
            inner[m:] = inner[-1]
        _, counts = np.unique(inner[degree + 1:m], return_counts=True)
        _, every = np.unique(inner, return_counts=True)
        if inner[m] - inner[degree] > 0.05 and (counts.size == 0 or counts.max() <= degree) \
                and every.max() <= degree + 1:
            return inner


@pytest.mark.parametrize("seed", range(40))
def test_against_scipy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    degree = int(rng.integers(1, 6))
    m = int(rng.integers(degree + 1, degree + 12))
    n = int(rng.integers(1, 4))
    knots = random_knots(rng, degree, m, clamped=bool(seed % 2))
    P = rng.normal(size=(m, n))
    T = float(rng.uniform(0.5, 3.0))
    ours = poe.BSpline(degree, P, T, knots=knots)
    ref = scipy_interpolate.BSpline(knots, P, degree, extrapolate=False)
    u0, u1 = knots[degree], knots[m]
    t = np.concatenate([[0.0, T], rng.uniform(0.0, T, 50)])
    u = u0 + (u1 - u0) * t / T
    # the end of the domain: poe gives the limit from inside; scipy gives 0
    # there when the last knot interval is empty, so ask it just inside
    u[1] = np.nextafter(u1, -np.inf)
    q, qd, qdd = ours.sample(t)
    jerk = ours.jerk(t)
    for k, got in enumerate((q, qd, qdd, jerk)):
        want = ref(u, nu=k) * ((u1 - u0) / T) ** k if k <= degree else np.zeros_like(got)
        scale = max(1.0, float(np.abs(want).max()))
        err = float(np.abs(got - want).max())
        assert err <= 1e-10 * scale, (f"degree {degree}, m {m}, derivative {k}: error {err:.3e} "
                                      f"of {scale:.3g}")


@pytest.mark.parametrize("degree", [3, 5])
def test_clamped_uniform_default_is_scipys(degree: int) -> None:
    """The default basis: clamped, uniform on [0, 1]."""
    m = 9
    knots = np.concatenate([np.zeros(degree), np.linspace(0.0, 1.0, m - degree + 1),
                            np.ones(degree)])
    P = np.random.default_rng(degree).normal(size=(m, 2))
    ours = poe.BSpline(degree, P, 1.0)
    np.testing.assert_allclose(ours.knots, knots, atol=1e-15)
    t = np.linspace(0.0, 1.0, 101)
    ref = scipy_interpolate.BSpline(knots, P, degree)
    np.testing.assert_allclose(ours.sample(t)[0], ref(t), atol=1e-12)
    np.testing.assert_allclose(ours.sample(t)[2], ref(t, nu=2), atol=1e-9)


def test_partition_of_unity() -> None:
    rng = np.random.default_rng(7)
    for degree in range(1, 6):
        m = degree + 6
        knots = random_knots(rng, degree, m, clamped=False)
        basis = poe.BSpline(degree, np.eye(m), 1.0, knots=knots)
        B, dB, ddB = basis.sample(rng.uniform(0.0, 1.0, 30))
        np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-13)
        np.testing.assert_allclose(dB.sum(axis=1), 0.0, atol=1e-9)
        np.testing.assert_allclose(ddB.sum(axis=1), 0.0, atol=1e-6)
        assert (B >= -1e-15).all()
