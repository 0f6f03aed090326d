"""poe.BSpline and poe.effort: joint paths as B-splines and the effort
integral with its exact gradient (paper, section 2.3, eq. 5-8)."""
from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._errors import raise_status
from ._model import Model
from ._poe_cffi import ffi, lib

__all__ = ["BSpline", "effort"]

Array = NDArray[np.float64]
_DOUBLES = ffi.typeof("double[]")


def _floats(x: Any, name: str, ndim: int) -> Array:
    try:
        a = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: cannot be read as an array of floats ({e})") from None
    if a.ndim != ndim:
        raise ValueError(f"{name}: {a.ndim}-dimensional, expected {ndim}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: not finite at {np.argwhere(~np.isfinite(a))[0].tolist()}")
    return a


class BSpline:
    """n joint paths q(t) = sum_i B_i(t / T) p_i sharing one B-spline basis
    of degree 3 or 5 (or 1..5), played over `duration` T [s].

    control_points: (m, n), row i the control point p_i [rad or m] of every
    joint. The basis is clamped and uniform on [0, 1] unless `knots` (m +
    degree + 1 non-decreasing values) are given, in which case their domain
    [knots[degree], knots[m]] is mapped to [0, T]. With a clamped basis,
    q(0) = p_0 and q(T) = p_{m-1}; repeating the first (last) (degree+1)/2
    control points puts the path at rest there.

    >>> import numpy as np, poe
    >>> P = np.array([[0.0], [0.0], [1.0], [1.0]])   # cubic, 4 points, rest to rest
    >>> q, qd, qdd = poe.BSpline(3, P, 2.0).sample([0.0, 1.0, 2.0])
    >>> q.ravel().round(3), qd.ravel().round(3)
    (array([0. , 0.5, 1. ]), array([0.  , 0.75, 0.  ]))
    """

    def __init__(self, degree: int, control_points: ArrayLike, duration: float,
                 knots: Optional[Sequence[float]] = None) -> None:
        P = _floats(control_points, "control_points", 2)
        m, n = P.shape
        if not 1 <= n <= lib.POE_MAX_JOINTS:
            raise ValueError(f"control_points: {n} joints, expected 1..{lib.POE_MAX_JOINTS}")
        T = float(duration)
        if not (np.isfinite(T) and T > 0):
            raise ValueError(f"duration: {duration!r}, expected a positive number of seconds")
        b = ffi.new("poe_bspline *")
        if knots is None:
            st = lib.poe_bspline_uniform(b, int(degree), m, 0.0, 1.0)
        else:
            U = _floats(knots, "knots", 1)
            if U.size != m + int(degree) + 1:
                raise ValueError(f"knots: {U.size} values, expected m + degree + 1 = "
                                 f"{m + int(degree) + 1}")
            st = lib.poe_bspline_init(b, int(degree), m, ffi.from_buffer(_DOUBLES, U))
        if st != lib.POE_OK:
            raise_status(st, f"BSpline(degree={degree}, {m} control points"
                             f"{', knots' if knots is not None else ''})")
        self._b = b
        self._P = P
        self.degree = int(degree)
        self.duration = T

    @property
    def control_points(self) -> Array:
        """(m, n) control points (a read-only view)."""
        v = self._P.view()
        v.flags.writeable = False
        return v

    @property
    def knots(self) -> Array:
        """The m + degree + 1 knots."""
        return np.array([self._b.knots[k] for k in range(self._b.m + self.degree + 1)])

    def _eval(self, t: ArrayLike, jerk: bool) -> Tuple[Array, ...]:
        ts = _floats(np.atleast_1d(np.asarray(t, dtype=np.float64)), "t", 1)
        N, n = ts.size, self._P.shape[1]
        out = [np.empty((N, n)) for _ in range(4 if jerk else 3)]
        bufs = [ffi.from_buffer(_DOUBLES, o) for o in out] + ([] if jerk else [ffi.NULL])
        st = lib.poepy_spline_sample(self._b, ffi.from_buffer(_DOUBLES, self._P), n,
                                     self.duration, N, ffi.from_buffer(_DOUBLES, ts), *bufs)
        if st != lib.POE_OK:
            raise_status(st, f"BSpline.sample: times must lie in [0, {self.duration:g}] s")
        return tuple(o[0] if np.ndim(t) == 0 else o for o in out)

    def sample(self, t: ArrayLike) -> Tuple[Array, Array, Array]:
        """(q, qd, qdd) at the times t [s] in [0, duration]: each (n,) for a
        scalar t, (N, n) for N times."""
        q, qd, qdd = self._eval(t, False)
        return q, qd, qdd

    def jerk(self, t: ArrayLike) -> Array:
        """The third derivative d^3 q / dt^3 at the times t (shaped as in sample)."""
        return self._eval(t, True)[3]


def effort(model: Model, spline: BSpline, weights: Optional[ArrayLike] = None,
           points: int = 8) -> Tuple[float, Array]:
    """The effort J = integral over [0, T] of 1/2 sum_j (w_j tau_j)^2 dt
    [N^2 m^2 s] of the spline's motion on `model` (tau by RNEA; passive
    joints excluded), and its exact gradient dJ/dP, shaped like the control
    points (m, n). Gauss-Legendre with `points` nodes per knot span.

    >>> import numpy as np, poe
    >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
    >>> P = np.array([[0, 0], [0, 0], [0.5, -0.5], [1, -1], [1, -1]], dtype=float)
    >>> J, grad = poe.effort(arm, poe.BSpline(3, P, 1.5))
    >>> grad.shape, bool(J > 0)
    ((5, 2), True)
    """
    P = spline._P
    if P.shape[1] != model.nq:
        raise ValueError(f"effort: the spline has {P.shape[1]} joints, the model {model.nq}")
    cfg = ffi.new("poe_effort_config *")
    cfg.points = int(points)
    if weights is not None:
        w = _floats(weights, "weights", 1)
        if w.shape != (model.nq,):
            raise ValueError(f"weights: shape {w.shape}, expected ({model.nq},)")
        wbuf = ffi.from_buffer(_DOUBLES, w)
        cfg.weight = wbuf
    out = ffi.new("poe_effort_value *")
    G = np.empty_like(P)
    st = lib.poepy_effort(model._mu, model._m, model._d, spline._b,
                          ffi.from_buffer(_DOUBLES, P), spline.duration, cfg, out,
                          ffi.from_buffer(_DOUBLES, G), ffi.NULL)
    if st != lib.POE_OK:
        raise_status(st, f"effort (points={points})")
    return float(out.J), G
