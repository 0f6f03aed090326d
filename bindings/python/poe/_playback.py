"""poe.Playback: a problem's motion played from its variables or a result:
the samples of a solution or of the initial guess, the drive torques along
states, and the forward simulation of the planned torques (simulate,
verify, growth_rate)."""
from __future__ import annotations

import math
from typing import Any, Callable, Dict, Iterator, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from . import _layout
from ._cproblem import CProblem
from ._model import Model
from ._result import Result
from ._spline import BSpline

__all__ = ["Playback"]

Array = NDArray[np.float64]
SAMPLES = ("control_points", "duration", "payload", "t", "q", "qd", "qdd", "tau", "loop_wrench")
#: The closure's check grid [Hz] (loop_gap) and the Baumgarte rates [1/s] of
#: verify's constrained forward dynamics for loops: a gap decays as
#: e^(-20 t) (1 + 20 t).
LOOP_GRID = 2000.0
BAUMGARTE = 20.0
# C orders a loop's wrench (moment, force); Result (force, moment)
_FORCE_FIRST = np.array([3, 4, 5, 0, 1, 2])


class Playback:
    """The motions of a problem (poe.Problem.playback): sampled from the
    optimizer's variables, with the drive torques the problem models, and
    played back open loop on its model, e.g.
    `problem.playback.verify(problem.solve())`."""

    def __init__(self, c: CProblem) -> None:
        """`c`: the problem's C side (poe.Problem.c)."""
        self._c = c
        self._s = c.settings
        self.model = c.model

    def samples(self, x: Array, rate: float = 200.0) -> Dict[str, Any]:
        """The motion of the optimizer's variables x: a dict of
        control_points, duration [s], payload [kg], and t, q, qd, qdd, tau,
        loop_wrench (see Result) sampled at `rate` Hz (at least 200 samples; the
        integration grid for integrated passive joints)."""
        s = self._s
        P, T, mass = self._c.decode(x)
        loop_wrench = np.zeros((0, 0, 6))
        if s.integrated:
            t, q, qd, qdd, tau = self._c.flight_samples(x)
        else:
            t = np.linspace(0.0, T, max(200, int(math.ceil(rate * T)) + 1))
            q, qd, qdd = BSpline(s.degree, P, T).sample(t)
            if s.loops:
                tau, w = self._c.torques(x, q, qd, qdd)
                loop_wrench = w[..., _FORCE_FIRST]
            else:
                tau = self.torque(q, qd, qdd, mass)
        return dict(zip(SAMPLES, (P, T, mass, t, q, qd, qdd, tau, loop_wrench)))

    def loop_gaps(self, P: Array, T: float) -> Tuple[Array, Array]:
        """The closure error of the loops along the path with control points
        P (m, n) played over T [s], on the LOOP_GRID grid: the times t and
        each time's largest error relative to its loop's tolerance."""
        s = self._s
        t = np.linspace(0.0, T, int(math.ceil(LOOP_GRID * T)) + 1)
        e = np.abs(self.model.loop_error(BSpline(s.degree, P, T).sample(t)[0], s.loops))
        return t, (e.max(axis=2) / np.array(s.loop_tolerance)).max(axis=1)

    def loop_gap_of(self, P: Array, T: float) -> float:
        """The largest closure error of the loops [m or rad] along the path
        with control points P played over T, on the LOOP_GRID grid (0
        without loops)."""
        s = self._s
        if not s.loops:
            return 0.0
        t = np.linspace(0.0, T, int(math.ceil(LOOP_GRID * T)) + 1)
        return float(np.abs(self.model.loop_error(BSpline(s.degree, P, T).sample(t)[0],
                                                  s.loops)).max())

    def initial(self, rate: float = 200.0) -> Dict[str, Any]:
        """The initial guess the optimizer starts from, sampled like a
        result (see samples)."""
        return self.samples(self._c.initial(), rate)

    def loaded_model(self, payload: float = 0.0) -> Model:
        """The model with a payload of the given mass [kg] on its link (the
        model itself when there is none)."""
        return self._c.loaded_model(payload)

    def torque(self, q: Array, qd: Array, qdd: Array, payload: float = 0.0) -> Array:
        """The drive torques of the problem along sampled states (N, n): RNEA
        with the payload of the given mass [kg] on its link, plus the drive
        terms (armature, viscous and smoothed Coulomb friction) if any."""
        tau = self.loaded_model(payload).inverse_dynamics(q, qd, qdd)
        self._c.add_drive_torque(qd, qdd, tau)
        return tau

    def simulate(self, result: Result, dt: float = 1e-3) -> Tuple[Array, Array, Array]:
        """Plays the planned torques back on the model: RK4 with step dt
        (shortened to divide T) from the planned initial state (q(0),
        qd(0)), the planned torques on the actuated joints and zero torque on
        the passive ones. Forward dynamics by ABA, or, with drives, by the
        mass matrix with the armature added and the friction moved to the
        torque side; with loops, by the constrained forward dynamics
        (Model.constrained_forward_dynamics, Baumgarte rates BAUMGARTE).
        Returns the step times t and the simulated q, qd."""
        replay = _Replay(self, result, dt)
        q, qd = replay.run(0, replay.steps, *replay.plan_state(0))
        return replay.t, q, qd

    def growth_rate(self, result: Result, times: int = 11) -> float:
        """How fast the motion's errors grow open loop [1/s]: the largest
        real part of the eigenvalues of the forward dynamics of simulate(),
        linearized in (q, qd) by central differences under the planned
        torques, at `times` evenly spaced samples of the result. Above 1/T
        a replay over T amplifies its seeds (the integrator's error, the
        plan's own closure error) by about e^(rate T)."""
        n = self.model.nq
        accel = _accel(self, self.loaded_model(result.payload))
        passive = np.array(_layout.passive(self.model), dtype=bool)
        worst = -math.inf
        for k in np.linspace(0, result.t.size - 1, times).round().astype(int):
            tau = np.where(passive, 0.0, result.tau[k])
            z = np.concatenate([result.q[k], result.qd[k]])
            step = 1e-6 * np.maximum(1.0, np.abs(z))
            A = np.empty((2 * n, 2 * n))
            for i in range(2 * n):
                dz = np.zeros(2 * n)
                dz[i] = step[i]
                hi, lo = z + dz, z - dz
                A[n:, i] = (accel(hi[:n], hi[n:], tau) - accel(lo[:n], lo[n:], tau)) / (2 * step[i])
            A[:n] = np.eye(n, 2 * n, n)  # d q / dt = qd
            worst = max(worst, float(np.linalg.eigvals(A).real.max()))
        return worst

    def verify(self, result: Result, dt: float = 1e-3,
               interval: Optional[float] = None) -> Dict[str, Any]:
        """The simulation check of simulate(): the largest deviation of the
        simulated joint paths from the planned ones, per joint [rad or m],
        and the deviation at T, of the replay over the whole duration (open
        loop); and the same replay restarted from the plan's state every
        `interval` [s] (default: the duration split into pieces of at most
        one e-folding time 1/growth_rate, the whole duration for a motion
        stable over it), its largest deviation per joint in any piece
        (interval_deviation): the plan's dynamic consistency where an
        unstable motion amplifies the open loop replay's tiny seeds into
        radians. growth_rate and interval (the pieces' length) come with
        them; with loops, loop_gap, the open loop replay's largest closure
        error."""
        if interval is not None and not (math.isfinite(interval) and interval > 0):
            raise ValueError(f"verify: interval = {interval}, expected a positive duration [s]")
        replay = _Replay(self, result, dt)
        rate = self.growth_rate(result)
        T = result.duration
        pieces = max(1, math.ceil(T / interval - 1e-9) if interval is not None
                     else math.ceil(rate * T - 1e-9))
        q = replay.run(0, replay.steps, *replay.plan_state(0))[0]
        keep, dev = replay.deviation(0, q)
        q = q[keep]
        piece_dev, longest = np.zeros(self.model.nq), 0.0
        for a, b in replay.pieces(pieces):
            piece = replay.run(a, b, *replay.plan_state(a))[0]
            piece_dev = np.maximum(piece_dev, replay.deviation(a, piece)[1].max(axis=0))
            longest = max(longest, float(replay.t[b] - replay.t[a]))
        out = {"t": replay.t[keep], "q": q, "max_deviation": dev.max(axis=0),
               "final_deviation": dev[-1], "interval_deviation": piece_dev, "interval": longest,
               "growth_rate": rate, "joint_names": self.model.joint_names}
        if self._s.loops:  # the simulated motion's largest closure error
            out["loop_gap"] = float(np.abs(self.model.loop_error(q, self._s.loops)).max())
        return out

    def _variables(self, result: Result) -> Array:
        """The optimizer's variables of a result's control points, duration
        and payload (for the C torque model, which reads the payload mass
        from them)."""
        return self._c.nlp_variables(result.control_points, result.duration, result.payload)


def _accel(pb: Playback, model: Model) -> Callable[[Array, Array, Array], Array]:
    """The forward dynamics qdd(q, qd, tau) of pb's problem on `model`
    (see Playback.simulate)."""
    s = pb._s
    arm = s.drives.armature if s.drives is not None else None

    def accel(q: Array, qd: Array, tau: Array) -> Array:
        if s.loops:
            return model.constrained_forward_dynamics(q, qd, tau, s.loops, BAUMGARTE,
                                                      BAUMGARTE)[0]
        if arm is None:
            return model.forward_dynamics(q, qd, tau)
        bias = model.inverse_dynamics(q, qd, np.zeros_like(q))
        pb._c.add_drive_torque(qd, np.zeros_like(q), bias)
        return np.linalg.solve(model.mass_matrix(q) + np.diag(arm), tau - bias)
    return accel


class _Replay:
    """A result's planned torques at every half step of RK4 on a grid of
    `steps` steps over T (the step dt shortened to divide T; for an
    integrated motion, to divide its grid's spacing, the torques between its
    samples by cubic Hermite interpolation), and RK4 from any step."""

    def __init__(self, pb: Playback, result: Result, dt: float) -> None:
        s, T = pb._s, result.duration
        self.result, self.integrated, self.spline = result, s.integrated, result.spline()
        if s.integrated:
            sub = max(1, int(math.ceil((result.t[1] - result.t[0]) / dt - 1e-9)))
            self.steps = sub * (result.t.size - 1)
        else:
            self.steps = max(1, int(math.ceil(T / dt)))
        self.h = T / self.steps
        th = np.linspace(0.0, T, 2 * self.steps + 1)  # every half step
        self.t = th[::2]
        if s.integrated:
            tau = _hermite(result.t, result.tau, th)
            # the step of each of the plan's samples
            self.grid = np.round(np.interp(result.t, self.t, np.arange(self.t.size))).astype(int)
        elif s.loops:
            tau = pb._c.torques(pb._variables(result), *self.spline.sample(th))[0]
        else:
            tau = pb.torque(*self.spline.sample(th), payload=result.payload)
        tau[:, np.array(_layout.passive(pb.model), dtype=bool)] = 0.0
        self.tau = tau
        self.accel = _accel(pb, pb.loaded_model(result.payload))

    def plan_state(self, k: int) -> Tuple[Array, Array]:
        """The plan's (q, qd) at step k (for an integrated motion, a step of
        its grid)."""
        if self.integrated:
            i = int(np.searchsorted(self.grid, k))
            return self.result.q[i], self.result.qd[i]
        q, qd = self.spline.sample(self.t[k])[:2]
        return q, qd

    def pieces(self, count: int) -> Iterator[Tuple[int, int]]:
        """The first and last steps of `count` pieces of about equal length
        covering the grid (on the plan's grid for an integrated motion)."""
        ends = self.grid if self.integrated else np.arange(self.steps + 1)
        cut = np.unique(ends[np.linspace(0, ends.size - 1, count + 1).round().astype(int)])
        return zip(cut[:-1].tolist(), cut[1:].tolist())

    def deviation(self, a: int, q: Array) -> Tuple[Array, Array]:
        """A replay q from step a against the plan where the plan is known:
        the steps of q compared and |q - plan| there."""
        k = np.arange(a, a + q.shape[0])
        if self.integrated:
            keep = np.isin(k, self.grid)
            return k[keep], np.abs(q[keep] - self.result.q[np.searchsorted(self.grid, k[keep])])
        return k, np.abs(q - self.spline.sample(self.t[k])[0])

    def run(self, a: int, b: int, q: Array, qd: Array) -> Tuple[Array, Array]:
        """RK4 from (q, qd) at step a to step b: q and qd at every step."""
        h, tau, accel = self.h, self.tau, self.accel
        qs, qds = [q], [qd]
        for k in range(a, b):
            t0, tm, t1 = tau[2 * k], tau[2 * k + 1], tau[2 * k + 2]
            k1q, k1v = qd, accel(q, qd, t0)
            k2q, k2v = qd + h / 2 * k1v, accel(q + h / 2 * k1q, qd + h / 2 * k1v, tm)
            k3q, k3v = qd + h / 2 * k2v, accel(q + h / 2 * k2q, qd + h / 2 * k2v, tm)
            k4q, k4v = qd + h * k3v, accel(q + h * k3q, qd + h * k3v, t1)
            q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            qd = qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            qs.append(q)
            qds.append(qd)
        return np.array(qs), np.array(qds)


def _hermite(t: Array, y: Array, ts: Array) -> Array:
    """y (N, n) sampled at t, at the times ts: cubic Hermite interpolation
    with slopes by central differences (one-sided at the ends)."""
    dy = np.gradient(y, t, axis=0)
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, t.size - 2)
    h = (t[k + 1] - t[k])[:, None]
    s = ((ts - t[k]) / (t[k + 1] - t[k]))[:, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * y[k] + h10 * h * dy[k] + h01 * y[k + 1] + h11 * h * dy[k + 1]
