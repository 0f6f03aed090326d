"""Direct transcription of a minimum-effort Task: CasADi + Ipopt.

The motion is discretized on N equal intervals of h = T / N. Variables: q,
v and the acceleration a at the 2N + 1 points t_j = j h / 2 (nodes at even
j, interval midpoints at odd j). On each interval the acceleration is the
quadratic through its three points' a, integrated twice (motion() below):
a C^2 motion, piecewise quartic in q. The Hermite-Simpson defects of the
state (q, v) with the dynamics (v, a), in the separated form (Betts,
Practical Methods for Optimal Control, 2nd ed., sec. 4.6.6),

    x_m = (x_k + x_k+1) / 2 + h / 8 (f_k - f_k+1),
    x_k+1 - x_k = h / 6 (f_k + 4 f_m + f_k+1),      f = (v, a),

are exact for that motion (Simpson's rule is exact for cubics): they make
it pass through every point's q and v.

The cost is the effort of that motion, J = integral of 1/2 |w tau|^2 dt,
by GAUSS-point Gauss-Legendre on each interval, tau = RNEA(q, v, a) of the
motion there, in CasADi symbols (tools/compare_casadi.py's rnea on the
URDF; not poe's). Not Simpson's rule on the points' own (q, v, a): with a
as the control, that sum can be driven down by accelerations that drop
the torque to nothing at the points (a heavy robot's free fall) while the
motion between them pays dearly (the weightlifter: 2.5e4 at the points
against 5e6 for the motion).

Limits: the joint and velocity limits are bounds at the points and rows
on the motion at the fractions `between` of each interval; the torque
limits are rows at the Gauss points and the nodes. The ends: q0 and q1 at rest (and
a = 0 there for quintic problems). Ipopt with CasADi's exact Hessian.

These paths are piecewise polynomials with breakpoints every h / 2, not
poe's B-splines: as N grows J_N converges to the optimum of the problem
itself, which poe's spline optimum approaches from above as the spline
refines.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.interpolate import PPoly

from task import Task, cc

ca = cc.ca
GAUSS = 4   # Gauss-Legendre points per interval for the effort


def motion(t: np.ndarray, q0: np.ndarray, v0: np.ndarray, a: np.ndarray) -> Callable[..., Any]:
    """The motion of a Hermite-Simpson solution: on each interval the
    acceleration is the quadratic through a at its first, middle and last
    points (t (2N + 1,), a (2N + 1, n)), integrated twice from q0, v0. Simpson's
    rule is exact for it, so the defects make it pass through every node's
    q and v: a C^2 motion whose velocity between the points is a cubic.
    Returns f(ts) -> (q, qd, qdd), each (len(ts), n)."""
    h = t[2] - t[0]
    a0, am, a1 = a[0:-1:2], a[1::2], a[2::2]          # (N, n) each
    c = np.stack([2 * (a0 - 2 * am + a1) / h ** 2, (4 * am - 3 * a0 - a1) / h, a0])
    acc = PPoly(c, t[::2])                              # c: (3, N, n)
    vel, pos = acc.antiderivative(1), acc.antiderivative(2)

    def at(ts: np.ndarray) -> Any:
        return q0 + np.outer(ts, v0) + pos(ts), v0 + vel(ts), acc(ts)
    return at


def torque_function(task: Task) -> Any:
    """tau(q, v, a) -> (n,) by tools/compare_casadi.py's RNEA, with the
    locked joints' q, v and a constants (at q0, 0, 0), so that its
    derivatives leave them out."""
    n, free = task.n, task.free
    qs, vs, as_ = (ca.SX.sym(k, n) for k in ("q", "v", "a"))

    def held(x: Any, value: np.ndarray) -> Any:
        return ca.vertcat(*[x[j] if j in free else float(value[j]) for j in range(n)])
    zero = np.zeros(n)
    tau = cc.rnea(task.robot, held(qs, task.q0), held(vs, zero), held(as_, zero))
    return ca.Function("tau", [qs, vs, as_], [tau])


class Rows:
    """Constraint rows and their bounds, gathered; a limit's rows (kind
    "velocity" or "torque", joints: each row's joint) can be tightened."""

    def __init__(self) -> None:
        self.g: List[Any] = []
        self.lb: List[np.ndarray] = []
        self.ub: List[np.ndarray] = []
        self.kind: List[str] = []
        self.joints: List[Optional[np.ndarray]] = []

    def add(self, g: Any, lb: Any, ub: Any, kind: str = "",
            joints: Optional[np.ndarray] = None) -> None:
        self.g.append(g)
        self.lb.append(np.broadcast_to(lb, (g.shape[0],)))
        self.ub.append(np.broadcast_to(ub, (g.shape[0],)))
        self.kind.append(kind)
        self.joints.append(joints)

    def bounds(self, scale: Dict[str, np.ndarray]) -> Tuple[np.ndarray, np.ndarray]:
        """The bounds, those of each kind in scale multiplied by its per-joint factors."""
        f = [scale[k][j] if k in scale else 1.0 for k, j in zip(self.kind, self.joints)]
        return (np.concatenate([lb * x for lb, x in zip(self.lb, f)]),
                np.concatenate([ub * x for ub, x in zip(self.ub, f)]))


class Collocation:
    """The NLP of a Task on N intervals, built once; solve() from any guess."""

    def __init__(self, task: Task, N: int, tol: float = 1e-8, max_iter: int = 3000,
                 between: Sequence[float] = tuple(k / 8 for k in range(1, 8) if k != 4)) -> None:
        self.task, self.N = task, N
        n, T = task.n, task.T
        self.h = h = T / N
        self.t = np.linspace(0.0, T, 2 * N + 1)
        tau = torque_function(task)
        X = ca.SX.sym("X", 3 * n, 2 * N + 1)  # columns: (q, v, a) at t_j
        Q, V, A = X[:n, :], X[n:2 * n, :], X[2 * n:, :]
        # the interval's first, middle and last points (explicit indices: CasADi
        # reads a slice with a negative stop differently from numpy)
        k0, km, k1 = (list(range(j, 2 * N + j, 2)) for j in (0, 1, 2))
        S, F = X[:2 * n, :], X[n:, :]   # the state (q, v) and its derivative (v, a)
        rows = Rows()
        for d in (S[:, km] - (S[:, k0] + S[:, k1]) / 2 - h / 8 * (F[:, k0] - F[:, k1]),
                  S[:, k1] - S[:, k0] - h / 6 * (F[:, k0] + 4 * F[:, km] + F[:, k1])):
            rows.add(ca.vec(d), 0.0, 0.0)
        # the motion at a fraction f of every interval: q, v, a (n x N each)
        a0, am, a1 = A[:, k0], A[:, km], A[:, k1]
        c0, c1, c2 = a0, (4 * am - 3 * a0 - a1) / h, 2 * (a0 - 2 * am + a1) / h ** 2

        def at(f: float) -> Tuple[Any, Any, Any]:
            s = f * h
            return (Q[:, k0] + V[:, k0] * s + c0 * s ** 2 / 2 + c1 * s ** 3 / 6 +
                    c2 * s ** 4 / 12, V[:, k0] + c0 * s + c1 * s ** 2 / 2 + c2 * s ** 3 / 3,
                    c0 + c1 * s + c2 * s ** 2)
        trq = [j for j in range(n) if np.isfinite(task.tmax[j])]
        x, wg = np.polynomial.legendre.leggauss(GAUSS)
        J = 0
        for f, wf in zip((x + 1) / 2, wg / 2):
            tauf = tau.map(N)(*at(f))
            J = J + h * wf * ca.sum2(0.5 * ca.sum1((ca.DM(task.w) * tauf) ** 2))
            if trq:
                rows.add(ca.vec(tauf[trq, :]), -np.tile(task.tmax[trq], N),
                         np.tile(task.tmax[trq], N), "torque", np.tile(trq, N))
        if trq:  # and at the nodes, which no Gauss point is near enough (the ends' jumps)
            rows.add(ca.vec(tau.map(N + 1)(Q[:, ::2], V[:, ::2], A[:, ::2])[trq, :]),
                     -np.tile(task.tmax[trq], N + 1), np.tile(task.tmax[trq], N + 1),
                     "torque", np.tile(trq, N + 1))
        pos = [j for j in task.free if np.isfinite(task.lower[j]) or np.isfinite(task.upper[j])]
        vel = [j for j in task.free if np.isfinite(task.vmax[j])]
        for f in between:
            qf, vf, _ = at(f)
            if pos:
                rows.add(ca.vec(qf[pos, :]), np.tile(task.lower[pos], N),
                         np.tile(task.upper[pos], N))
            if vel:
                rows.add(ca.vec(vf[vel, :]), -np.tile(task.vmax[vel], N),
                         np.tile(task.vmax[vel], N), "velocity", np.tile(vel, N))
        self.rows = rows
        self.tighten(np.ones(n), np.ones(n))
        self.solver = ca.nlpsol("colloc", "ipopt",
                                {"x": ca.vec(X), "f": J, "g": ca.vertcat(*rows.g)},
                                {"print_time": False,
                                 "ipopt": {"print_level": 0, "sb": "yes", "tol": tol,
                                           "max_iter": max_iter}})

    def tighten(self, velocity: np.ndarray, torque: np.ndarray) -> None:
        """Solve with the velocity and torque limits multiplied by these
        per-joint factors (no rebuild: they are bounds)."""
        task, n, N = self.task, self.task.n, self.N
        vmax = task.vmax * velocity
        lo = np.concatenate([task.lower, -vmax, np.full(n, -np.inf)])
        hi = np.concatenate([task.upper, vmax, np.full(n, np.inf)])
        for j in task.locked:  # a locked joint does not move
            lo[n + j] = hi[n + j] = lo[2 * n + j] = hi[2 * n + j] = 0.0
        lbx, ubx = np.tile(lo, (2 * N + 1, 1)), np.tile(hi, (2 * N + 1, 1))
        ends = 3 * n if task.rest_acceleration else 2 * n
        rest = np.zeros(n)
        for j, qe in ((0, task.q0), (2 * N, task.q1)):
            lbx[j, :ends] = ubx[j, :ends] = np.concatenate([qe, rest, rest])[:ends]
        self.lbx, self.ubx = lbx.ravel(), ubx.ravel()
        self.lbg, self.ubg = self.rows.bounds({"velocity": velocity, "torque": torque})

    def guess(self, path: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """Variables from a path q(t) (-> (len(t), n)): q at the points, v and
        a by central differences, q clipped to the bounds."""
        n, d = self.task.n, 1e-4 * self.task.T
        t = self.t
        q, qp, qm = path(t), path(np.clip(t + d, 0, self.task.T)), \
            path(np.clip(t - d, 0, self.task.T))
        dt = np.clip(t + d, 0, self.task.T) - np.clip(t - d, 0, self.task.T)
        v = (qp - qm) / dt[:, None]
        a = (qp - 2 * q + qm) / d ** 2
        a[0], a[-1] = a[1], a[-2]
        q = np.clip(q, self.task.lower, self.task.upper)
        X = np.hstack([q, v, a])
        X = np.clip(X, self.lbx.reshape(-1, 3 * n), self.ubx.reshape(-1, 3 * n))
        return X.ravel()

    def from_motion(self, f: Callable[..., Any]) -> np.ndarray:
        """Variables from a motion f(t) -> (q, qd, qdd) (a coarser solution)."""
        X = np.hstack(f(self.t))
        return np.clip(X, self.lbx.reshape(X.shape), self.ubx.reshape(X.shape)).ravel()

    def solve(self, x0: np.ndarray) -> Dict[str, Any]:
        t0 = time.perf_counter()
        sol = self.solver(x0=x0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        st = self.solver.stats()
        return {"J": float(sol["f"]), "N": self.N, "status": st["return_status"],
                "success": bool(st["success"]), "iterations": int(st["iter_count"]),
                "time": wall, "x": np.array(sol["x"]).ravel()}

    def motion(self, sol: Dict[str, Any]) -> Callable[..., Any]:
        """The solution as a C^2 motion (the function motion above)."""
        n = self.task.n
        X = sol["x"].reshape(2 * self.N + 1, 3 * n)
        return motion(self.t, X[0, :n], X[0, n:2 * n], X[:, 2 * n:])


def initial_path(task: Task, seed: Optional[int]) -> Callable[[np.ndarray], np.ndarray]:
    """An initial guess q(t), drawn reproducibly from seed. None: the
    straight line with a quintic smoothstep in time (at rest at both ends).
    Else, by the seed's parity: a time-warped straight line (each joint
    its own monotone warp), or a path through a via-point drawn uniformly
    within the joint limits at a random time in [0.25 T, 0.75 T] (the line
    plus a smooth rest-to-rest bump that reaches the via-point there)."""
    T, q0, q1 = task.T, task.q0, task.q1
    smooth = lambda s: s ** 3 * (10 - 15 * s + 6 * s ** 2)  # noqa: E731
    if seed is None:
        return lambda t: q0 + np.outer(smooth(t / T), q1 - q0)
    rng = np.random.default_rng(seed)
    if seed % 2:
        c = rng.uniform(-0.9, 0.9, (2, task.n))  # |c| < 1: s + c sin / 2 pi is monotone

        def warped(t: np.ndarray) -> np.ndarray:
            s = (t / T)[:, None]
            u = s + c[0] * np.sin(2 * np.pi * s) / (2 * np.pi) + \
                c[1] * np.sin(4 * np.pi * s) / (8 * np.pi)
            return q0 + smooth(np.clip(u, 0, 1)) * (q1 - q0)
        return warped
    lo, hi = task.bounds()
    via = rng.uniform(lo, hi)
    via[task.locked] = q0[task.locked]
    sv = rng.uniform(0.25, 0.75)

    def through(t: np.ndarray) -> np.ndarray:
        s = t / T
        # a bump 0 -> 1 -> 0 with zero slopes at 0, sv and 1
        b = np.where(s < sv, smooth(np.clip(s / sv, 0, 1)),
                     smooth(np.clip((1 - s) / (1 - sv), 0, 1)))
        line = q0 + np.outer(smooth(s), q1 - q0)
        at_sv = q0 + smooth(sv) * (q1 - q0)
        return line + np.outer(b, via - at_sv)
    return through
