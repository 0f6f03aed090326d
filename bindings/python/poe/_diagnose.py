"""Why a problem has no solution: bounds that rule a problem out before Ipopt
runs (a joint's travel against its velocity limit and the duration, the
torque that holds an end at rest against the effort limits, a Cartesian
target against the arm's reach), and, after a failed solve, the constraint
rows the solver left violated most. Each message names the joint or entry,
the numbers and the limit."""
from __future__ import annotations

import math
from typing import List, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from ._cproblem import CProblem
from ._layout import passive
from ._export import units
from ._model import Model
from ._outcome import Row
from ._schema import shown

__all__ = ["infeasible", "violated"]

Array = NDArray[np.float64]
# The configurations sampled for the reach warning (one batched frame_pose).
_REACH_SAMPLES = 4096


def _g(x: float) -> str:
    return f"{x:.4g}"


def infeasible(c: CProblem) -> Tuple[List[str], List[str]]:
    """The errors (problems no motion can solve) and warnings (targets that
    may be out of reach) of a problem's settings, before the solve, each
    without the file's name. With loops the holding torques are not the
    tree's alone (the cut wrenches share them): the poe_opt_check and the
    solve judge them."""
    s = c.settings
    errors = _travel(c) + ([] if s.loops else _holding(c))
    reach = [_reach(c, i) for i in range(len(s.cartesian))]
    errors += [m for kind, m in reach if kind == "error"]
    return errors, [m for kind, m in reach if kind == "warning"]


def _travel(c: CProblem) -> List[str]:
    """The shortest time a joint's travel d can take, whatever the path:
    d / v under |qd| <= v; between two ends at rest under |qdd| <= a too,
    the bang-bang time 2 sqrt(d / a), or d / v + v / a when the joint
    reaches v (d > v^2 / a) and cruises."""
    s, m = c.settings, c.model
    rest = s.rest_start and s.rest_end
    accel = s.acceleration_limit if rest else np.zeros(m.nq)
    if not (s.velocity_limit.any() or accel.any()) or s.free_start or s.free_end:
        return []
    skip = passive(m) if s.integrated else (False,) * m.nq
    T = s.duration_max
    allowed = f"[trajectory] duration_bounds allow at most {_g(T)} s" \
        if s.duration_min < s.duration_max else f"[trajectory] duration is {_g(T)} s"
    out = []
    for j, name in enumerate(m.joint_names):
        d = abs(float(s.q_end[j] - s.q_start[j]))
        v, a = float(s.velocity_limit[j]), float(accel[j])
        t, by = _shortest(d, v, a, m.joint_types[j])
        if skip[j] or t <= T * (1 + 1e-12):
            continue
        pos = units(m.joint_types[j])[0]
        out.append(f"joint '{name}' travels {_g(d)} {pos} from [start] q to [goal] q, "
                   f"which takes at least {_g(t)} s at its {by}, but {allowed}")
    return out


def _shortest(d: float, v: float, a: float, joint_type: str) -> Tuple[float, str]:
    """The least time for a travel d from rest to rest under the velocity
    limit v and the acceleration limit a (0: none), and the limits named."""
    pos, vel, _ = units(joint_type)
    acc = f"{pos}/s²"
    vs, as_ = f"velocity limit {_g(v)} {vel}", f"acceleration limit {_g(a)} {acc}"
    if not a > 0:
        return (d / v, vs) if v > 0 else (0.0, "")
    if v > 0 and d > v * v / a:
        return d / v + v / a, f"{vs} and {as_}"
    return 2.0 * math.sqrt(d / a), as_


def _holding(c: CProblem) -> List[str]:
    """At an end at rest the drives hold gravity (and the payload): tau =
    g(q) + m g_unit(q), affine in the payload mass m; no mass within its
    bounds may need more than the effort limit of an actuated joint. Only
    a quintic is at rest with qdd = 0 too: a cubic's acceleration there is
    free (the arm may start by falling), so its torque is not g alone."""
    s, model = c.settings, c.model
    if not s.torque_limit.any() or s.degree != 5:
        return []
    ends = []
    if s.rest_start and not s.free_start:
        ends.append(("start", s.q_start))
    if s.rest_end and not s.free_end:
        ends.append(("goal", s.q_end))
    p = s.payload
    low, high = (p.low, p.high) if p is not None else (0.0, 0.0)
    unit = c.loaded_model(1.0) if p is not None else model
    actuated = [j for j, pas in enumerate(passive(model)) if not pas and s.torque_limit[j] > 0]
    out = []
    for table, q in ends:
        tau0 = model.gravity_torque(q)
        tau_u = unit.gravity_torque(q) - tau0 if p is not None else np.zeros_like(tau0)
        lo, hi = low, high  # the masses that every joint can hold here
        for j in actuated:
            L = float(s.torque_limit[j])
            a, b = float(tau0[j]), float(tau_u[j])
            if b == 0:
                if abs(a) <= L * (1 + 1e-9):
                    continue
                lo, hi = math.inf, -math.inf
            else:
                m1, m2 = sorted(((-L - a) / b, (L - a) / b))
                lo, hi = max(lo, m1), min(hi, m2)
            if lo > hi * (1 + 1e-9) + 1e-12:
                m_best = min(max(-a / b, low), high) if b else 0.0
                _, _, eff = units(model.joint_types[j])
                mass = "" if p is None else (
                    f" and the payload of {_g(low)} kg" if low == high else
                    f" and the payload at its best mass within [{_g(low)}, {_g(high)}] kg, "
                    f"{_g(m_best)} kg")
                out.append(f"[{table}] q: joint '{model.joint_names[j]}' needs "
                           f"{_g(abs(a + b * m_best))} {eff} to hold the {table} at rest "
                           f"(gravity{mass}), above its effort limit {_g(L)} {eff} "
                           "([limits] torque)")
                break
    return out


def _chain(model: Model, link: str, point: Array) -> Tuple[List[int], Array, Array]:
    """The joints that move `point` (in the URDF link's frame), base first,
    and the spatial screws (w, v) of them at q = 0 (6, k), the point at q = 0
    in the base frame."""
    q0 = np.zeros(model.nq)
    J = model.jacobian(q0, link, frame="spatial")
    chain = [j for j in range(model.nq) if np.any(J[:, j] != 0)]
    H = model.frame_pose(q0, link)
    return chain, J[:, chain], H[:3, :3] @ point + H[:3, 3]


def _reach(c: CProblem, i: int) -> Tuple[str, str]:
    """("error", why) if Cartesian target i is out of the reach of its
    point for sure, ("warning", why) if no sampled configuration within the
    joint limits reaches as far, else ("", "").

    The bound: a revolute joint turns everything after it about its axis,
    so the distance between a point on its axis and a point on the next
    revolute joint's axis (or the target point) never changes; a prismatic
    joint adds at most its travel. The point thus stays within the sum L of
    those distances (at q = 0) and travels from a point b on the first
    axis; a target farther than L from b, in the constrained axes, is out
    of reach."""
    s, model = c.settings, c.model
    k = s.cartesian[i]
    if k.position is None or not k.axes:
        return "", ""
    link = k.link
    chain, S, p0 = _chain(model, link, k.point)
    lower, upper = (model.lower, model.upper) if s.position_limits else \
        (np.full(model.nq, -np.inf), np.full(model.nq, np.inf))
    pivots, travel = [], 0.0
    for col, j in enumerate(chain):
        w, v = S[:3, col], S[3:, col]
        if np.linalg.norm(w) > 0.5:  # revolute: a point of the axis, the nearest to p0
            a = np.cross(w, v)
            pivots.append(a + w * np.dot(w, p0 - a))
        else:
            travel += max(abs(float(lower[j])), abs(float(upper[j])))
    if not math.isfinite(travel):
        return "", ""
    points = pivots + [p0]
    L = travel + sum(float(np.linalg.norm(b - a)) for a, b in zip(points, points[1:]))
    base = points[0]
    axes = ["xyz".index(a) for a in k.axes]
    d = float(np.linalg.norm((k.position - base)[axes]))
    where = f"[[cartesian]] {i + 1} position"
    target = shown([float(x) for x in k.position])
    anchor = f"a point on the axis of joint '{model.joint_names[chain[0]]}'" if pivots else \
        "where the point starts"
    if len(axes) < 3:
        anchor += f" (in {', '.join('xyz'[a] for a in axes)})"
    if d > L * (1 + 1e-9) + 1e-12:
        return "error", (f"{where} = {target} is {_g(d)} m from {anchor}, out of the reach "
                         f"of link '{link}': its point stays within {_g(L)} m of it")
    reach = _sampled_reach(model, link, k.point, base, axes, lower, upper)
    if d > reach:
        return "warning", (f"{where} = {target} is {_g(d)} m from {anchor}, farther than link "
                           f"'{link}' gets in any of {_REACH_SAMPLES} configurations within "
                           f"the joint limits ({_g(reach)} m; the bound is {_g(L)} m): it may "
                           "be out of reach")
    return "", ""


def _sampled_reach(model: Model, link: str, point: Array, base: Array, axes: Sequence[int],
                   lower: Array, upper: Array) -> float:
    """The farthest from `base` (in `axes`) that the point gets over a fixed
    sample of configurations within the joint limits (a revolute joint
    without limits: one turn)."""
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(lower), lower, -math.pi)
    hi = np.where(np.isfinite(upper), upper, math.pi)
    q = rng.uniform(lo, hi, (_REACH_SAMPLES, model.nq))
    H = model.frame_pose(q, link)
    p = np.einsum("nij,j->ni", H[:, :3, :3], point) + H[:, :3, 3]
    return float(np.max(np.linalg.norm((p - base)[:, axes], axis=1)))


def violated(c: CProblem, x: Array, duration: float, count: int = 5) -> List[str]:
    """The constraint rows most violated at the variables x (at most
    `count`, the worst first), each named: kind, joint or entry, time, value
    and bounds."""
    rows = sorted((r for r in c.rows(x) if r.excess > 1e-6 * max(1.0, abs(r.low), abs(r.high))),
                  key=lambda r: -r.excess)
    return [_row_text(c, r, duration) for r in rows[:count]]


def _row_text(c: CProblem, r: Row, T: float) -> str:
    s, model = c.settings, c.model
    if r.kind in ("position", "rotation", "tilt"):
        k = s.cartesian[r.entry]
        where = f"[[cartesian]] {r.entry + 1} {r.kind}"
        if r.kind == "tilt":  # up . R axis >= cos(tilt)
            angle = math.acos(max(-1.0, min(1.0, r.value)))
            return (f"{where} at t = {_g(r.s * T)} s: {_g(angle)} rad from up, limit "
                    f"{_g(k.tilt)} rad")
        what = f" {'xyz'[r.joint]}" if r.kind == "position" else f" about {'xyz'[r.joint]}"
        if k.waypoint:
            off = r.value - r.low if r.kind == "position" else r.value
            return (f"{where}{what} at t = {_g(r.s * T)} s: {_g(abs(off))} "
                    f"{'m' if r.kind == 'position' else 'rad'} off its target")
        return (f"{where}{what} at t = {_g(r.s * T)} s: {_g(r.value)} m, bounds "
                f"[{_g(r.low)}, {_g(r.high)}] m")
    if r.joint < 0:  # a row of no joint (a loop's closure)
        return f"{r.kind} row: {_g(r.value)}, limit [{_g(r.low)}, {_g(r.high)}]"
    t = r.s * T
    name = model.joint_names[r.joint]
    _, vel, eff = units(model.joint_types[r.joint])
    what, unit = {"velocity": (f"velocity of joint '{name}'", vel),
                  "torque": (f"torque of joint '{name}'", eff),
                  "passive": (f"torque of passive joint '{name}'", eff)}.get(
                      r.kind, (f"{r.kind} of joint '{name}'", ""))
    when = f" at t = {_g(t)} s" if r.s >= 0 else ""
    unit = f" {unit}" if unit else ""
    bound = f"required {_g(r.low)}" if r.low == r.high else \
        f"limit [{_g(r.low)}, {_g(r.high)}]"
    return f"{what}{when}: {_g(r.value)}{unit}, {bound}{unit}"
