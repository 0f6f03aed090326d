"""poe.Playback: a problem's motion played from its variables or a result:
the samples of a solution or of the initial guess, the drive torques along
states, and the forward simulation of the planned torques (simulate,
verify)."""
from __future__ import annotations

import math
from typing import Any, Dict, Tuple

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
        s = self._s
        model = self.loaded_model(result.payload)
        spline = result.spline()
        T = result.duration
        if s.integrated:
            # the plan is known at its grid: step a divisor of its spacing,
            # torques between samples by cubic Hermite interpolation
            sub = max(1, int(math.ceil((result.t[1] - result.t[0]) / dt - 1e-9)))
            steps = sub * (result.t.size - 1)
        else:
            steps = max(1, int(math.ceil(T / dt)))
        h = T / steps
        th = np.linspace(0.0, T, 2 * steps + 1)  # every half step
        if s.integrated:
            tau_plan = _hermite(result.t, result.tau, th)
            q, qd = result.q[0], result.qd[0]
        elif s.loops:
            tau_plan = self._c.torques(self._variables(result), *spline.sample(th))[0]
            q, qd = spline.sample(0.0)[:2]
        else:
            tau_plan = self.torque(*spline.sample(th), payload=result.payload)
            q, qd = spline.sample(0.0)[:2]
        tau_plan[:, np.array(_layout.passive(self.model), dtype=bool)] = 0.0
        arm = s.drives.armature if s.drives is not None else None

        def accel(q: Array, qd: Array, tau: Array) -> Array:
            if s.loops:
                return model.constrained_forward_dynamics(q, qd, tau, s.loops, BAUMGARTE,
                                                          BAUMGARTE)[0]
            if arm is None:
                return model.forward_dynamics(q, qd, tau)
            bias = model.inverse_dynamics(q, qd, np.zeros_like(q))
            self._c.add_drive_torque(qd, np.zeros_like(q), bias)
            return np.linalg.solve(model.mass_matrix(q) + np.diag(arm), tau - bias)

        qs, qds = [q], [qd]
        for k in range(steps):
            t0, tm, t1 = tau_plan[2 * k], tau_plan[2 * k + 1], tau_plan[2 * k + 2]
            k1q, k1v = qd, accel(q, qd, t0)
            k2q, k2v = qd + h / 2 * k1v, accel(q + h / 2 * k1q, qd + h / 2 * k1v, tm)
            k3q, k3v = qd + h / 2 * k2v, accel(q + h / 2 * k2q, qd + h / 2 * k2v, tm)
            k4q, k4v = qd + h * k3v, accel(q + h * k3q, qd + h * k3v, t1)
            q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            qd = qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            qs.append(q)
            qds.append(qd)
        return th[::2], np.array(qs), np.array(qds)

    def verify(self, result: Result, dt: float = 1e-3) -> Dict[str, Any]:
        """The simulation check of simulate(): the largest deviation of the
        simulated joint paths from the planned ones, per joint [rad or m],
        and the deviation at T."""
        t, q, _ = self.simulate(result, dt)
        if self._s.integrated:  # compare at the plan's grid
            pick = np.round(np.interp(result.t, t, np.arange(t.size))).astype(int)
            q, plan = q[pick], result.q
            t = result.t
        else:
            plan = result.spline().sample(t)[0]
        dev = np.abs(q - plan)
        out = {"t": t, "q": q, "max_deviation": dev.max(axis=0), "final_deviation": dev[-1],
               "joint_names": self.model.joint_names}
        if self._s.loops:  # the simulated motion's largest closure error
            out["loop_gap"] = float(np.abs(self.model.loop_error(q, self._s.loops)).max())
        return out

    def _variables(self, result: Result) -> Array:
        """The optimizer's variables of a result's control points, duration
        and payload (for the C torque model, which reads the payload mass
        from them)."""
        return self._c.nlp_variables(result.control_points, result.duration, result.payload)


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
