"""An anchor's motion checked by Pinocchio, not by the method that found it.

The effort J = integral of 1/2 |w tau|^2 dt is recomputed from the motion's
q, qd, qdd on a dense uniform grid (the trapezoidal rule) with pin.rnea on
the problem's URDF, and the limits are checked on the same grid: how far
the positions leave the joint limits [rad or m], and how far the velocities
and torques exceed their limits, relative to the limit (0: within). The
ends: the distance of q(0), q(T) from the start and goal and the largest
|qd| there.
"""
from __future__ import annotations

from typing import Any, Dict, List, Tuple

import numpy as np
import pinocchio as pin

from task import Task  # (and tools/ on sys.path)
import make_golden_motions as mgm  # noqa: E402  (Pinocchio's model and RNEA of a problem)

RATE = 2000.0   # [Hz] the dense grid
KINDS = ("position", "velocity", "torque", "ends", "end_speed", "gaps")  # what check() reports
Segment = Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # t, q, qd, qdd


def grid(task: Task) -> np.ndarray:
    return np.linspace(0.0, task.T, int(round(task.T * RATE)) + 1)


class Checker:
    """Pinocchio's model of a Task's URDF (tools/make_golden_motions.py's)."""

    def __init__(self, task: Task) -> None:
        self.task = task
        self.model = mgm.pinocchio_model(task.path, task.spec, 0.0)
        self.model.gravity.linear = task.gravity

    def check(self, segments: List[Segment]) -> Dict[str, Any]:
        """The effort and the limit violations of a motion given as segments
        (t, q, qd, qdd) on each of which it is smooth (uniform t): the
        trapezoidal rule on each, summed. joints: the velocity and torque
        violations per joint."""
        task = self.task
        effort, position = 0.0, 0.0
        joints = {"velocity": np.zeros(task.n), "torque": np.zeros(task.n)}
        for t, q, qd, qdd in segments:
            tau = mgm.pinocchio_torque(self.model, task.spec, tuple(task.names), q, qd, qdd)
            effort += float(np.trapezoid(0.5 * np.sum((task.w * tau) ** 2, axis=1), t))
            for kind, x, limit in (("velocity", qd, task.vmax), ("torque", tau, task.tmax)):
                joints[kind] = np.maximum(joints[kind], over(x, limit))
            position = max(position, float(np.max(q - task.upper)), float(np.max(task.lower - q)))
        q0, qd0, q1, qd1 = segments[0][1][0], segments[0][2][0], segments[-1][1][-1], \
            segments[-1][2][-1]
        return dict(effort=effort, position=position, velocity=float(joints["velocity"].max()),
                    torque=float(joints["torque"].max()), joints=joints,
                    ends=float(max(np.max(np.abs(q0 - task.q0)), np.max(np.abs(q1 - task.q1)))),
                    end_speed=float(max(np.max(np.abs(qd0)), np.max(np.abs(qd1)))))

    def simulate(self, xs: np.ndarray, us: np.ndarray, dt: float) -> Tuple[List[Segment], float]:
        """The motion of a shooting solution: from each state xs[k] (the free
        joints' q, v) the torques us[k] held for dt, by RK4 with pin.aba on
        the model with the locked joints fixed, at least RATE steps per
        second; one segment per knot (the acceleration jumps between them).
        Also returns the largest gap between a segment's end and the next
        state, max |dq| + |dv| dt (multiple shooting: an open-loop
        simulation of the whole motion drifts away exponentially)."""
        task = self.task
        free, nf = task.free, len(task.free)
        locked = [self.model.getJointId(task.names[j]) for j in task.locked]
        qref = pin.neutral(self.model)
        qref[[self.model.joints[i].idx_q for i in locked]] = task.q0[task.locked]
        model = pin.buildReducedModel(self.model, locked, qref) if locked else self.model
        data = model.createData()
        sub = max(1, int(np.ceil(dt * RATE)))
        h = dt / sub
        out, gap = [], 0.0
        for k, u in enumerate(us):
            f = lambda q, v: (v, pin.aba(model, data, q, v, u).copy())  # noqa: E731  (data.ddq)
            q, v = xs[k, :nf].copy(), xs[k, nf:].copy()
            Q, V = [q], [v]
            for _ in range(sub):
                k1 = f(q, v)
                k2 = f(q + h / 2 * k1[0], v + h / 2 * k1[1])
                k3 = f(q + h / 2 * k2[0], v + h / 2 * k2[1])
                k4 = f(q + h * k3[0], v + h * k3[1])
                q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
                v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
                Q.append(q)
                V.append(v)
            gap = max(gap, float(np.max(np.abs(q - xs[k + 1, :nf]) +
                                        np.abs(v - xs[k + 1, nf:]) * dt)))
            A = [f(a, b)[1] for a, b in zip(Q, V)]
            seg = [np.tile(task.q0, (len(Q), 1)), np.zeros((len(Q), task.n)),
                   np.zeros((len(Q), task.n))]
            for dst, src in zip(seg, (Q, V, A)):
                dst[:, free] = np.array(src)
            out.append((k * dt + h * np.arange(sub + 1), *seg))
        return out, gap


def over(x: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """Per joint, how far |x| (K, n) exceeds the limits, relative (0: within;
    inf limits: none)."""
    return np.maximum(0.0, np.max(np.abs(x), axis=0) / limit - 1)


def violates(c: Dict[str, Any], tol: float = 1e-3) -> bool:
    """Outside its limits by more than tol (relative for velocity and torque,
    rad or m for positions, the ends and the gaps; rad/s for the end speeds)."""
    return any(c.get(k, 0.0) > tol for k in KINDS)
