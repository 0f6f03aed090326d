"""A problem file's values, checked and in the model's terms (joint and link
indices, SI units, arrays in joint order): what _cproblem writes into the C
optimizer's problem. Each error names the file, the table and the key."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from . import _blend, _cproblem, _warm
from ._errors import ProblemError
from ._geometry import rpy_matrix, transform_matrix
from ._loops import Loop
from ._model import Model
from ._schema import default, key, value

__all__ = ["Settings", "read"]

Array = NDArray[np.float64]


@dataclass
class Payload:
    """[payload]: the carrying joint's link, the pose `com` (4x4, in that
    link's frame) of the centre of mass and the axes of `inertia`, the
    rotational inertia of 1 kg of it (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) [kg m^2],
    and the mass [kg] with its bounds."""
    link: int
    com: Array
    inertia: Array
    mass: float
    low: float
    high: float


@dataclass
class Drives:
    """[drives]: per joint (n,) each; coulomb_speed the tanh smoothing [rad/s]."""
    armature: Array
    viscous: Array
    coulomb: Array
    coulomb_speed: float


@dataclass
class Cartesian:
    """One [[cartesian]]: a point on a joint's link (in the link's frame) at
    `position` (base frame) with the link's axes at `rotation`, the
    constrained axes as bit masks, at the end or the start."""
    link: int
    point: Array
    position: Array
    rotation: Array
    position_axes: int
    rotation_axes: int
    at_end: bool


@dataclass
class Initial:
    """[initial]: the control points (m, n), the trajectory variables they
    give, and the ends they set where an end is free (else None)."""
    control_points: Array
    variables: List[float]
    start: Optional[Array]
    end: Optional[Array]


@dataclass
class Options:
    """[solver]: Ipopt's options."""
    tol: float
    max_iter: int
    max_time: float
    print_level: int
    gradient: str
    derivative_test: bool
    lbfgs_history: int
    hessian: str
    ipopt: Dict[str, Any]


@dataclass
class Settings:
    """Everything a problem file sets, checked (see docs/problems.md); its
    passive joints are marked on the model (_cproblem.passive)."""
    degree: int
    control_points: int
    free_start: bool
    free_end: bool
    q_start: Array
    q_end: Array
    locked: List[int]
    integrated: bool
    flight_steps: int
    rest_start: bool
    rest_end: bool
    start_velocity: Dict[int, float]
    end_velocity: Dict[int, float]
    duration: float
    duration_min: float
    duration_max: float
    effort_weight: float
    passive_weight: float
    weight: Array
    terminal_weight: Array
    terminal_target: Array
    quadrature_points: int
    position_limits: bool
    velocity_limits: bool
    torque_limits: bool
    check_points: int
    options: Options
    payload: Optional[Payload] = None
    payload_weight: float = 0.0
    drives: Optional[Drives] = None
    cartesian: List[Cartesian] = field(default_factory=list)
    loops: List[Loop] = field(default_factory=list)
    loop_tolerance: List[float] = field(default_factory=list)
    loop_times: List[float] = field(default_factory=list)  # more times of the closure rows
    initial: Optional[Initial] = None


def box_unit_inertia(size: Sequence[float]) -> Array:
    """(Ixx, Ixy, Ixz, Iyy, Iyz, Izz) of a 1 kg solid box a x b x c about its centre."""
    a, b, c = (float(s) for s in size)
    return np.array([(b * b + c * c) / 12, 0, 0, (a * a + c * c) / 12, 0, (a * a + b * b) / 12])


class _Reader:
    """The values of one problem dict, each checked where it is read."""

    def __init__(self, model: Model, spec: Mapping[str, Any], source: str) -> None:
        self.model, self.spec, self.source = model, spec, source

    def get(self, table: str, name: str) -> Any:
        return value(self.spec, table, name)

    def where(self, table: str, name: str) -> str:
        return f"{self.source}: [{table}] {name}"

    def number(self, table: str, name: str, v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ProblemError(f"{self.where(table, name)}: {v!r} is not a finite number")
        return float(v)

    def joints(self, table: str, name: str, v: Any, fill: float) -> Array:
        """A per-joint value: a list in joint order, a table by joint name
        (unnamed joints get `fill`), or one number for all."""
        n, names = self.model.nq, self.model.joint_names
        out = np.full(n, float(fill))
        if isinstance(v, Mapping):
            for joint, x in v.items():
                if joint not in names:
                    raise ProblemError(f"{self.where(table, name)}: no joint named '{joint}' "
                                       f"(joints: {', '.join(names)})")
                out[names.index(joint)] = self.number(table, name, x)
        elif isinstance(v, (list, tuple)):
            if len(v) != n:
                raise ProblemError(f"{self.where(table, name)}: {len(v)} values, the model "
                                   f"has {n} joints ({', '.join(names)})")
            out[:] = [self.number(table, name, x) for x in v]
        else:
            out[:] = self.number(table, name, v)
        return out

    def per_joint(self, table: str, name: str) -> Array:
        """A per-joint key, its default where not given."""
        return self.joints(table, name, self.get(table, name), default(table, name))

    def names(self, table: str, name: str, v: Any) -> List[int]:
        joints = self.model.joint_names
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise ProblemError(f"{self.where(table, name)}: expected a list of joint names")
        out = []
        for joint in v:
            if joint not in joints:
                raise ProblemError(f"{self.where(table, name)}: no joint named '{joint}' "
                                   f"(joints: {', '.join(joints)})")
            out.append(joints.index(joint))
        return out

    def choice(self, table: str, name: str, v: Any) -> Any:
        """One of the key's choices."""
        choices = key(table, name).choices
        if v not in choices or isinstance(v, bool):
            listed = [repr(c) for c in choices]
            raise ProblemError(f"{self.where(table, name)}: {v!r}, expected "
                               f"{', '.join(listed[:-1])} or {listed[-1]}")
        return v

    def link(self, table: str, name: Any) -> Tuple[int, Any]:
        """The carrying joint's link and the offset (a poe_transform) of
        URDF link `name`."""
        try:
            return self.model._frame(name)
        except KeyError as e:
            raise ProblemError(f"{self.where(table, 'link')}: {e.args[0]}") from None

    def axes(self, text: Any, name: str) -> int:
        """'xz' -> the bit mask 0b101."""
        if not isinstance(text, str) or not text or any(c not in "xyz" for c in text):
            raise ProblemError(f"{self.where('cartesian', name)}: {text!r}, expected letters "
                               "of 'xyz'")
        return sum(1 << "xyz".index(c) for c in set(text))


def read(model: Model, spec: Mapping[str, Any], source: str) -> Settings:
    """The Settings of the problem dict `spec` (tables and keys already
    checked by _schema.check_tables) on `model`; marks the model's passive
    joints. Raises ProblemError naming the key."""
    r = _Reader(model, spec, source)
    passive = r.names("model", "passive", r.get("model", "passive") or [])
    _cproblem.mark_passive(model, passive)
    q_start, q_end = r.per_joint("start", "q"), r.per_joint("goal", "q")
    drives = {k: r.per_joint("drives", k) for k in ("armature", "viscous", "coulomb")}
    options = _options(r, spec.get("solver", {}))
    degree, control_points = int(r.get("trajectory", "degree")), \
        int(r.get("trajectory", "control_points"))
    free_start = bool(r.get("trajectory", "free_start"))
    free_end = bool(r.get("trajectory", "free_end"))
    locked = r.names("trajectory", "locked", r.get("trajectory", "locked") or [])
    mode = r.choice("trajectory", "passive", r.get("trajectory", "passive"))
    loops, loop_tolerance = _loops(r, spec.get("loop", []))
    if loops and "passive" in spec.get("trajectory", {}):
        raise ProblemError(f"{r.where('trajectory', 'passive')}: with [[loop]] the cut "
                           "wrenches hold the passive joints' torques at 0: leave it out")
    integrated = mode == "integrate" and any(_cproblem.passive(model)) and not loops
    flight_steps = 0
    if integrated:
        step = r.number("trajectory", "integration_step", r.get("trajectory", "integration_step"))
        if step <= 0:
            raise ProblemError(f"{r.where('trajectory', 'integration_step')}: must be positive")
        T = r.number("trajectory", "duration", r.get("trajectory", "duration"))
        flight_steps = max(1, int(math.ceil(T / step - 1e-9)))
    velocities = []
    for table in ("start", "goal"):
        qd = spec.get(table, {}).get("qd")
        given: Dict[int, float] = {}
        if qd is not None:
            names = list(qd) if isinstance(qd, Mapping) else list(model.joint_names)
            v = r.joints(table, "qd", qd, 0.0)
            given = {model.joint_names.index(name): float(v[model.joint_names.index(name)])
                     for name in names}
        velocities.append(given)
    duration = duration_min = duration_max = r.number("trajectory", "duration",
                                                      r.get("trajectory", "duration"))
    bounds = r.get("trajectory", "duration_bounds")
    if bounds is not None:
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise ProblemError(f"{r.where('trajectory', 'duration_bounds')}: expected [min, max]")
        duration_min, duration_max = (r.number("trajectory", "duration_bounds", b)
                                      for b in bounds)
    target = r.get("cost", "terminal_target")
    s = Settings(
        degree=degree, control_points=control_points, free_start=free_start, free_end=free_end,
        q_start=q_start, q_end=q_end, locked=locked, integrated=integrated,
        flight_steps=flight_steps, rest_start=bool(r.get("trajectory", "rest_start")),
        rest_end=bool(r.get("trajectory", "rest_end")), start_velocity=velocities[0],
        end_velocity=velocities[1], duration=duration, duration_min=duration_min,
        duration_max=duration_max,
        effort_weight=r.number("cost", "effort", r.get("cost", "effort")),
        passive_weight=r.number("cost", "passive", r.get("cost", "passive")),
        weight=r.per_joint("cost", "weights"),
        terminal_weight=r.per_joint("cost", "terminal_weight"),
        terminal_target=r.joints("cost", "terminal_target",
                                 list(q_end) if target is None else target, 0.0),
        quadrature_points=int(r.get("solver", "quadrature_points")),
        position_limits=bool(r.get("limits", "position")),
        velocity_limits=bool(r.get("limits", "velocity")),
        torque_limits=bool(r.get("limits", "torque")),
        check_points=int(r.get("limits", "check_points")), options=options)
    if spec.get("payload") is not None:
        s.payload = _payload(r, spec["payload"])
    s.payload_weight = r.number("cost", "payload", r.get("cost", "payload"))
    if "drives" in spec:
        s.drives = Drives(**drives, coulomb_speed=r.number(
            "drives", "coulomb_speed", r.get("drives", "coulomb_speed")))
    s.cartesian = _cartesians(r, spec.get("cartesian", []))
    s.loops, s.loop_tolerance = loops, loop_tolerance
    if loops:
        check_loop_ends(s, model, source)
    if "initial" in spec:
        s.initial = _initial(r, s, spec["initial"])
    elif loops:  # the straight line, moved onto the loops
        P = _warm.within_limits(
            _warm.loop_guess(model, loops, degree, control_points, _cproblem.repeated(s),
                             s.q_start, s.q_end, s.locked), spec, degree, model.lower, model.upper)
        s.initial = Initial(control_points=P, variables=_cproblem.trajectory_variables(s, P),
                            start=P[0] if s.free_start else None,
                            end=P[-1] if s.free_end else None)
    return s


def _options(r: _Reader, solver: Mapping[str, Any]) -> Options:
    get = lambda name: solver.get(name, default("solver", name))  # noqa: E731
    gradient = r.choice("solver", "gradient", get("gradient"))
    hessian = r.choice("solver", "hessian", get("hessian"))
    extra = solver.get("ipopt", {})
    if not isinstance(extra, Mapping):
        raise ProblemError(f"{r.where('solver', 'ipopt')}: expected a table of Ipopt options")
    return Options(tol=float(get("tol")), max_iter=int(get("max_iter")),
                   max_time=float(get("max_time")), print_level=int(get("print_level")),
                   gradient=gradient, derivative_test=bool(get("derivative_test")),
                   lbfgs_history=int(get("lbfgs_history")), hessian=hessian, ipopt=dict(extra))


def _payload(r: _Reader, p: Mapping[str, Any]) -> Payload:
    get = lambda name: p.get(name, default("payload", name))  # noqa: E731
    if "link" not in p:
        raise ProblemError(f"{r.where('payload', 'link')}: required")
    link, offset = r.link("payload", p["link"])
    if link < 0:
        raise ProblemError(f"{r.where('payload', 'link')}: '{p['link']}' is fixed to the base: "
                           "a payload there moves nothing")
    shape = r.choice("payload", "shape", get("shape"))
    Ic = np.zeros(6)  # a point mass
    if shape in ("plate", "box"):
        size = p.get("size")
        if not isinstance(size, list) or len(size) != 3:
            raise ProblemError(f"{r.where('payload', 'size')}: a {shape} needs [a, b, c] in m")
        Ic = box_unit_inertia([r.number("payload", "size", x) for x in size])
    # the payload's centre in the carrying link's frame: offset o within
    # the URDF link's frame F, F itself at (R_F, p_F) on the link
    F = transform_matrix(offset)
    com = F.copy()
    com[:3, 3] = F[:3, 3] + F[:3, :3] @ np.array([float(x) for x in get("offset")])
    mass = r.number("payload", "mass", get("mass"))
    lo, hi = p.get("bounds", [mass, mass])
    return Payload(link=link, com=com, inertia=Ic, mass=mass,
                   low=r.number("payload", "bounds", lo), high=r.number("payload", "bounds", hi))


def _cartesians(r: _Reader, items: Any) -> List[Cartesian]:
    if isinstance(items, Mapping):
        items = [items]
    if len(items) > _cproblem.MAX_CARTESIAN:
        raise ProblemError(f"{r.source}: more than {_cproblem.MAX_CARTESIAN} [[cartesian]]")
    out = []
    for c, item in enumerate(items):
        get = lambda name: item.get(name, default("cartesian", name))  # noqa: E731
        if "link" not in item or "position" not in item:
            raise ProblemError(f"{r.source}: [[cartesian]] {c + 1} needs link and position")
        link, offset = r.link("cartesian", item["link"])
        if link < 0:
            raise ProblemError(f"{r.where('cartesian', 'link')}: '{item['link']}' is fixed to "
                               "the base")
        F = transform_matrix(offset)
        point = np.array([float(v) for v in get("point")])
        position = np.array([r.number("cartesian", "position", v) for v in item["position"]])
        R_t = np.eye(3)
        position_axes, rotation_axes = r.axes(get("axes"), "axes"), 0
        if "rpy" in item:  # the URDF frame's axes: the link's are R_t R_off^T
            rotation_axes = r.axes(get("rotation_axes"), "rotation_axes")
            R_t = rpy_matrix([r.number("cartesian", "rpy", v) for v in item["rpy"]])
            R_t = R_t @ F[:3, :3].T
        elif "rotation_axes" in item:
            raise ProblemError(f"{r.where('cartesian', 'rotation_axes')}: needs rpy")
        at = r.choice("cartesian", "at", get("at"))
        out.append(Cartesian(link=link, point=F[:3, :3] @ point + F[:3, 3], position=position,
                             rotation=R_t, position_axes=position_axes,
                             rotation_axes=rotation_axes, at_end=at == "end"))
    return out


def _loops(r: _Reader, items: Any) -> Tuple[List[Loop], List[float]]:
    """[[loop]]: two URDF frames that coincide, the held axes, and the
    tolerance of each."""
    if isinstance(items, Mapping):
        items = [items]
    out: List[Loop] = []
    tolerance: List[float] = []
    for c, item in enumerate(items):
        where = f"{r.source}: [[loop]] {c + 1}"
        frames = item.get("frames")
        if not isinstance(frames, list) or len(frames) != 2 or \
                not all(isinstance(f, str) for f in frames):
            raise ProblemError(f"{where}: frames must be two URDF link names, got {frames!r}")
        for f in frames:
            if f not in r.model.link_names:
                raise ProblemError(f"{where}: frames: no link named '{f}' (links: "
                                   f"{', '.join(r.model.link_names)})")
        loop = Loop((frames[0], frames[1]), item.get("axes", default("loop", "axes")),
                    item.get("rotation_axes", default("loop", "rotation_axes")),
                    name=f"[[loop]] {c + 1} ({frames[0]} - {frames[1]})")
        try:
            if not loop.held().any():
                raise ValueError("axes and rotation_axes are both empty: it holds nothing")
        except ValueError as e:
            raise ProblemError(f"{where}: {e}") from None
        tol = r.number("loop", "tolerance", item.get("tolerance", default("loop", "tolerance")))
        if not tol > 0:
            raise ProblemError(f"{where}: tolerance {tol:g} must be positive [m or rad]")
        out.append(loop)
        tolerance.append(tol)
    return out, tolerance


def loop_gap(model: Model, loops: Sequence[Loop], q: Array) -> Tuple[float, str]:
    """The largest closure error of the loops at q and where it is (the
    loop, the component and its unit)."""
    e = np.abs(model.loop_error(q, loops))
    l, c = np.unravel_index(int(np.argmax(e)), e.shape)
    what = f"{loops[l].label()}: {abs(e[l, c]):.3g} {'m' if c < 3 else 'rad'} in " \
        f"{'xyz'[c % 3] if c < 3 else 'r' + 'xyz'[c % 3]}"
    return float(e[l, c]), what


def check_loop_ends(s: Settings, model: Model, source: str) -> None:
    """A fixed start or goal must close every loop (to its tolerance); a
    free one (the initial guess) is moved onto the loops."""
    for table, free, name in (("start", s.free_start, "q_start"), ("goal", s.free_end, "q_end")):
        q = getattr(s, name)
        if free:
            try:
                setattr(s, name, model.close_loops(q, s.loops, fixed=s.locked))
            except ValueError as e:
                raise ProblemError(f"{source}: [{table}] q (the free {table}'s initial guess): "
                                   f"{e}") from None
            continue
        e = np.abs(model.loop_error(q, s.loops)).max(axis=1)
        if (e > np.array(s.loop_tolerance)).any():
            gap, what = loop_gap(model, s.loops, q)
            raise ProblemError(f"{source}: [{table}] q does not close {what} (tolerance "
                               f"{s.loop_tolerance[int(np.argmax(e / s.loop_tolerance))]:g})")


def _initial(r: _Reader, s: Settings, init: Mapping[str, Any]) -> Initial:
    """[initial] control points (m, n), or the blend of [initial]
    primitives (poe.primitives): the trajectory variables they give."""
    n, m = r.model.nq, s.control_points
    if "primitives" in init:
        if "control_points" in init:
            raise ProblemError(f"{r.where('initial', 'primitives')}: give control_points or "
                               "primitives, not both")
        try:
            P = _blend.initial_control_points(init, r.source, r.model, r.spec, s.degree,
                                              s.control_points, s.q_start, s.q_end)
        except ValueError as e:
            raise ProblemError(str(e)) from None
    elif "weights" in init:
        raise ProblemError(f"{r.where('initial', 'weights')}: weights of what? needs primitives")
    else:
        P = np.asarray(init.get("control_points"), dtype=np.float64)
    if P.shape != (m, n):
        raise ProblemError(f"{r.where('initial', 'control_points')}: shape {P.shape}, expected "
                           f"({m}, {n}) (control_points x joints)")
    a, b = _cproblem.repeated(s)
    start, end = P[0], P[-1]
    if not (np.allclose(P[:a], start) and np.allclose(P[m - b:], end)):
        raise ProblemError(f"{r.where('initial', 'control_points')}: the first {a} and the "
                           f"last {b} rows must repeat (rest at an end at rest)")
    if not s.free_start and not np.allclose(start, s.q_start):
        raise ProblemError(f"{r.where('initial', 'control_points')}: the first row differs "
                           "from [start] q, which is fixed")
    if not s.free_end and not np.allclose(end, s.q_end):
        raise ProblemError(f"{r.where('initial', 'control_points')}: the last row differs "
                           "from [goal] q, which is fixed")
    return Initial(control_points=P, variables=_cproblem.trajectory_variables(s, P),
                   start=start if s.free_start else None, end=end if s.free_end else None)
