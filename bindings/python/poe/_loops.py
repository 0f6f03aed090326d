"""Closed kinematic loops on a Model (the C core's poe/loops.h): poe.Loop,
and the Model methods on loops: the closure error, the loops' Jacobian and
the constrained forward dynamics.

A loop is two frames of the model's tree, A and B (URDF links, each with an
optional placement in it), that coincide in the held components of their
relative pose: the translations `axes` and the rotations `rotation_axes`,
in base axes. Per loop the six components are (x, y, z, rx, ry, rz),
linear first: the closure error (p_B - p_A, log(R_B R_A^T)) [m, rad], the
Jacobian rows J_c = J_B - J_A of the frames' origins (velocity, angular
velocity), and the cut wrench (force [N], moment [N m] about the cut
point), in base axes, that B's side applies to A's body. The tree's torques
are tau = M qdd + C qd + g + J_c^T w; a component a loop does not hold is 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._errors import ModelError, raise_status, status_string
from ._geometry import store_transform, transform_matrix
from ._poe_cffi import ffi, lib

__all__ = ["Loop", "LoopDynamics", "parse_axes"]

Array = NDArray[np.float64]
_DOUBLES = ffi.typeof("double[]")
# C orders a loop's components (rotation, translation); Python (translation, rotation).
_TO_PY = np.array([3, 4, 5, 0, 1, 2])


def parse_axes(axes: str, what: str) -> int:
    """The mask (POE_LOOP_X | ...) of an axes string such as "xz"."""
    if not isinstance(axes, str) or len(set(axes)) != len(axes) or set(axes) - set("xyz"):
        raise ValueError(f"{what}: {axes!r}, expected distinct letters of 'xyz' (or '')")
    return sum(1 << "xyz".index(a) for a in axes)


@dataclass(frozen=True)
class Loop:
    """A loop closure: the URDF frames `frames` = (A, B) coincide in the
    translations `axes` and the rotations `rotation_axes` (base axes;
    "xyz" and "xyz" weld them, "xyz" and "" make a spherical joint of the
    cut, "xz" and "y" a planar weld in the x-z plane). `placements`: a 4x4
    pose of each cut frame in its URDF frame (None: the frame itself).

    >>> import poe
    >>> Loop(("object_grasp_b", "b_hand"), axes="xz", rotation_axes="y").axes
    'xz'
    """

    frames: Tuple[str, str]
    axes: str = "xyz"
    rotation_axes: str = "xyz"
    placements: Tuple[Optional[ArrayLike], Optional[ArrayLike]] = (None, None)
    name: str = ""

    def label(self) -> str:
        """How messages name the loop."""
        return self.name or f"loop {self.frames[0]} - {self.frames[1]}"

    def held(self) -> Array:
        """The held components of the six (x, y, z, rx, ry, rz), as a mask."""
        t, r = parse_axes(self.axes, "axes"), parse_axes(self.rotation_axes, "rotation_axes")
        return np.array([t >> k & 1 for k in range(3)] + [r >> k & 1 for k in range(3)],
                        dtype=bool)


class LoopDynamics:
    """The Model methods on loops (mixed into poe.Model, whose C model,
    scratch, lock and frames they use)."""

    _m: Any
    _d: Any
    _mu: Any
    _n: int
    _frames: Any

    def _c_loops(self, loops: Sequence[Loop]) -> Tuple[Any, int, Array]:
        """The poe_loop array of `loops`, their count, and for each held row
        (C's order) its index among the loops' Python components (6 l + c)."""
        if isinstance(loops, Loop):
            loops = [loops]
        if len(loops) > lib.POE_MAX_LOOPS:
            raise ValueError(f"{len(loops)} loops, more than POE_MAX_LOOPS = {lib.POE_MAX_LOOPS}")
        c = ffi.new("poe_loop[]", max(1, len(loops)))
        rows: List[int] = []
        for i, loop in enumerate(loops):
            if not isinstance(loop, Loop):
                raise TypeError(f"loops[{i}]: {type(loop).__name__}, expected poe.Loop")
            if len(loop.frames) != 2 or len(loop.placements) != 2:
                raise ValueError(f"{loop.label()}: frames and placements need two entries each")
            c[i].axes = parse_axes(loop.axes, f"{loop.label()}: axes")
            c[i].rotation_axes = parse_axes(loop.rotation_axes, f"{loop.label()}: rotation_axes")
            if not c[i].axes and not c[i].rotation_axes:
                raise ValueError(f"{loop.label()}: holds nothing (axes and rotation_axes empty)")
            for k in range(2):
                self._set_frame(c[i].frame[k], loop.frames[k], loop.placements[k], loop)
            rows += [6 * i + int(_TO_PY[r]) for r in range(6)
                     if (c[i].rotation_axes if r < 3 else c[i].axes) >> (r % 3) & 1]
        st = lib.poe_loops_check(self._m, c, len(loops), ffi.NULL)
        if st != lib.POE_OK:
            raise_status(st, "loops")
        return c, len(loops), np.array(rows, dtype=int)

    def _set_frame(self, f: Any, name: str, placement: Optional[ArrayLike], loop: Loop) -> None:
        try:
            link, offset = self._frames[name]
        except (KeyError, TypeError):
            raise KeyError(f"{loop.label()}: no link named {name!r} in the model (links: "
                           f"{', '.join(self._frames)})") from None
        H = transform_matrix(offset)
        if placement is not None:
            P = np.asarray(placement, dtype=float)
            if P.shape != (4, 4) or not np.isfinite(P).all():
                raise ValueError(f"{loop.label()}: placement in {name!r}: expected a finite "
                                 f"4x4 pose, got shape {P.shape}")
            R = P[:3, :3]
            if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
                raise ValueError(f"{loop.label()}: placement in {name!r} is not a rigid motion")
            H = H @ P
        f.link = link
        store_transform(f.placement, H)

    def _loop_states(self, what: str, *named: Tuple[str, Any]) -> Tuple[List[Array], int, bool]:
        arrays: List[Array] = []
        for name, x in named:
            a = np.ascontiguousarray(x, dtype=float)
            if not (a.shape == (self._n,) or (a.ndim == 2 and a.shape[1] == self._n)) or \
                    (arrays and a.shape != arrays[0].shape):
                raise ValueError(f"{what}: {name}: shape {a.shape}, expected ({self._n},) or "
                                 f"(N, {self._n}) like the first argument")
            arrays.append(a)
        first = arrays[0]
        return arrays, (first.shape[0] if first.ndim == 2 else 1), first.ndim == 2

    def _loop_fail(self, code: int, what: str, names: Sequence[str], batch: bool) -> None:
        st, arg, col, row = (code & 0xFF, ((code >> 8) & 0xFF) - 1, ((code >> 16) & 0xFFFF) - 1,
                             (code >> 32) - 1)
        at = f" at row {row}" if batch and row >= 0 else ""
        if st == lib.POE_ERR_NONFINITE and arg >= 0:
            raise ValueError(f"{what}: {names[arg]}{f'[{row}]' if batch else ''}[{col}] is not "
                             f"finite (poe_status {st}: {status_string(st)})")
        if st == lib.POE_ERR_SINGULAR:
            raise ModelError(
                f"{what}{at}: the loops' constraints are redundant here (their Jacobian has "
                "lower rank than the rows they hold: an axis no joint moves along, a loop "
                "held twice, more held components than joints, or a singular configuration); "
                f"hold fewer axes (poe_status {st}: {status_string(st)})")
        raise_status(st, f"{what}{at}")

    def _spread(self, held: Array, rows: Array, count: int, shape: Tuple[int, ...]) -> Array:
        """(..., k, *shape) held rows -> (..., count, 6, *shape), zeros elsewhere."""
        lead = held.shape[:-1 - len(shape)]
        out = np.zeros(lead + (6 * count,) + shape)
        out[(Ellipsis, rows) + (slice(None),) * len(shape)] = held
        return out.reshape(lead + (count, 6) + shape)

    def loop_error(self, q: ArrayLike, loops: Sequence[Loop]) -> Array:
        """The closure error of each loop at q: (p_B - p_A, log(R_B R_A^T))
        [m, rad] in base axes, (loops, 6), the components a loop does not
        hold 0; (N, loops, 6) for q (N, n).

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> loop = poe.Loop(("tool", "base"), axes="x", rotation_axes="")
        >>> arm.loop_error(np.zeros(2), [loop]).round(6) + 0.0
        array([[-1.,  0.,  0.,  0.,  0.,  0.]])
        """
        c, count, rows = self._c_loops(loops)
        (q,), N, batch = self._loop_states("loop_error", ("q", q))
        e = np.empty((N, rows.size))
        code = lib.poepy_loop_error(self._mu, self._m, self._d, c, count, N,
                                    ffi.from_buffer(_DOUBLES, q), ffi.from_buffer(_DOUBLES, e),
                                    ffi.NULL)
        if code:
            self._loop_fail(code, "loop_error", ("q",), batch)
        out = self._spread(e, rows, count, ())
        return out if batch else out[0]

    def loop_jacobian(self, q: ArrayLike, loops: Sequence[Loop]) -> Array:
        """The loops' Jacobian J_c = J_B - J_A at q, (loops, 6, n): row c
        of loop l maps qd to component c of the frames' relative velocity
        (velocity of B's origin minus A's, then angular velocities), base
        axes; rows a loop does not hold are 0. (N, loops, 6, n) for q (N, n)."""
        c, count, rows = self._c_loops(loops)
        (q,), N, batch = self._loop_states("loop_jacobian", ("q", q))
        J = np.empty((N, rows.size, self._n))
        code = lib.poepy_loop_jacobian(self._mu, self._m, self._d, c, count, N,
                                       ffi.from_buffer(_DOUBLES, q),
                                       ffi.from_buffer(_DOUBLES, J))
        if code:
            self._loop_fail(code, "loop_jacobian", ("q",), batch)
        out = self._spread(J, rows, count, (self._n,))
        return out if batch else out[0]

    def close_loops(self, q: ArrayLike, loops: Sequence[Loop], fixed: Sequence[int] = (),
                    tol: float = 1e-12, steps: int = 50) -> Array:
        """q (n,) moved onto the loops: Gauss-Newton steps of least norm,
        q -= J^+ e, on the closure error e (its exact derivative J), the
        joints `fixed` (indices) left where they are, until every held
        component is within `tol` [m or rad]. Raises ValueError naming the
        loop and its gap if they do not close in `steps` steps (out of reach).

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> reach = poe.Loop(("tool", "base"), axes="xz", rotation_axes="",
        ...                  placements=(None, np.array([[1, 0, 0, 0.6], [0, 1, 0, 0],
        ...                                              [0, 0, 1, -0.3], [0, 0, 0, 1]])))
        >>> q = arm.close_loops([0.5, 0.5], [reach])
        >>> bool(np.abs(arm.loop_error(q, [reach])).max() < 1e-12)
        True
        """
        c, count, rows = self._c_loops(loops)
        x = np.array(q, dtype=float)
        if x.shape != (self._n,) or not np.isfinite(x).all():
            raise ValueError(f"close_loops: q must be {self._n} finite values, got {x}")
        free = np.setdiff1d(np.arange(self._n), np.asarray(fixed, dtype=int))
        e = np.empty(rows.size)
        J = np.empty((rows.size, self._n))
        for _ in range(steps + 1):
            code = lib.poepy_loop_error(self._mu, self._m, self._d, c, count, 1,
                                        ffi.from_buffer(_DOUBLES, x),
                                        ffi.from_buffer(_DOUBLES, e),
                                        ffi.from_buffer(_DOUBLES, J))
            if code:
                self._loop_fail(code, "close_loops", ("q",), False)
            if np.abs(e).max(initial=0.0) <= tol:
                return x
            x[free] -= np.linalg.lstsq(J[:, free], e, rcond=None)[0]
        worst = int(np.argmax(np.abs(e)))
        loop = loops[int(rows[worst]) // 6] if not isinstance(loops, Loop) else loops
        raise ValueError(f"close_loops: {loop.label()} does not close from q = {np.asarray(q)}: "
                         f"a gap of {abs(e[worst]):.3g} after {steps} Gauss-Newton steps "
                         "(out of reach?)")

    def constrained_forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike,
                                     loops: Sequence[Loop], alpha: float = 0.0,
                                     beta: float = 0.0) -> Tuple[Array, Array]:
        """The accelerations qdd and the cut wrenches w that the torques tau
        produce at (q, qd) with the loops closed (poe_constrained_forward_
        dynamics): M qdd + C qd + g + J_c^T w = tau and J_c qdd + dJ_c/dt qd
        = -2 alpha J_c qd - beta^2 e, Baumgarte's stabilization with the
        rates alpha, beta >= 0 [1/s] (0: none). Returns qdd (n,) and w
        (loops, 6): (force [N], moment [N m]) on frame A's body about its
        origin, base axes; (N, n) and (N, loops, 6) for (N, n) inputs.
        Redundant loops (a Jacobian of lower rank than its rows) raise
        ModelError.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> q = np.array([0.3, -0.6])    # the tool pinned to the base where it is now
        >>> pin = poe.Loop(("tool", "base"), axes="xz", rotation_axes="",
        ...                placements=(None, arm.frame_pose(q, "tool")))
        >>> qdd, w = arm.constrained_forward_dynamics(q, np.zeros(2), np.zeros(2), [pin])
        >>> bool(np.abs(qdd).max() < 1e-12)    # two joints, two rows: nothing moves
        True
        >>> w[0, :3].round(3) + 0.0    # the pin's force on the tool [N]
        array([15.857,  0.   ,  9.81 ])
        """
        for name, rate in (("alpha", alpha), ("beta", beta)):
            if not (np.isfinite(rate) and rate >= 0):
                raise ValueError(f"constrained_forward_dynamics: {name} = {rate}, expected a "
                                 "finite rate >= 0 [1/s]")
        c, count, _ = self._c_loops(loops)
        (q, qd, tau), N, batch = self._loop_states("constrained_forward_dynamics", ("q", q),
                                                   ("qd", qd), ("tau", tau))
        qdd = np.empty((N, self._n))
        w = np.empty((N, count, 6))
        code = lib.poepy_constrained_fd(self._mu, self._m, self._d, c, count, N,
                                        *(ffi.from_buffer(_DOUBLES, a) for a in (q, qd, tau)),
                                        float(alpha), float(beta),
                                        ffi.from_buffer(_DOUBLES, qdd),
                                        ffi.from_buffer(_DOUBLES, w))
        if code:
            self._loop_fail(code, "constrained_forward_dynamics", ("q", "qd", "tau"), batch)
        w = w[..., _TO_PY]
        return (qdd, w) if batch else (qdd[0], w[0])
