"""A problem file's values, checked and in the model's terms (joint and link
indices, SI units, arrays in joint order): what _cproblem writes into the C
optimizer's problem. Each error names the file, the table and the key."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from . import _blend, _cproblem, _layout, _warm
from ._errors import ModelError, ProblemError
from ._geometry import rpy_matrix, transform_matrix
from ._loops import Loop
from ._model import Model
from ._schema import TABLES, Joints, Values, check, check_tables, default, key, shown

__all__ = ["Cartesian", "Refinement", "Search", "Settings", "model_of", "read"]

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


AXES = "xyz"


@dataclass
class Cartesian:
    """One [[cartesian]] entry (docs/problems.md), as its file gives it:
    `number` its place there (from 1), the URDF `link` and the `point` in
    that link's frame [m]. A waypoint has `at`, its instant as a fraction
    of T (start 0, end 1), with `position` (base frame [m]; its
    components `axes`, e.g. "xz") and/or `rotation`, the link frame's axes
    there (3x3; its components `rotation_axes`). A path constraint has
    `during`, its interval as fractions of T, with `lower` and `upper`, the
    bounds by axis ("x", "y", "z": [m], base frame), and `tilt` [rad], the
    largest angle between the link's `axis` (in its frame) and `up` (base
    frame), or None. `times(T)` gives either in seconds."""
    number: int
    link: str
    point: Array
    at: Optional[float] = None
    position: Optional[Array] = None
    axes: str = ""
    rotation: Optional[Array] = None
    rotation_axes: str = ""
    during: Optional[Tuple[float, float]] = None
    lower: Dict[str, float] = field(default_factory=dict)
    upper: Dict[str, float] = field(default_factory=dict)
    tilt: Optional[float] = None
    axis: Array = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    up: Array = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))

    @property
    def waypoint(self) -> bool:
        """True for a waypoint, False for a path constraint."""
        return self.at is not None

    def times(self, duration: float) -> Tuple[float, float]:
        """The instant (twice) or the interval [s] of a motion of `duration` [s]."""
        s0, s1 = (self.at, self.at) if self.at is not None else self.during  # type: ignore
        return s0 * duration, s1 * duration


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
class Refinement:
    """[trajectory] refine (with control_points = "auto", or a number to
    start from): the relative change of the cost that ends it and the most
    control points (poe_opt_solve_refined)."""
    tol: float
    max_points: int


@dataclass
class Search:
    """[solver] starts (initial guesses solved, the best kept), the seed of
    their draws, and the worker processes (0: one per CPU)."""
    starts: int = 1
    seed: int = 0
    workers: int = 0


@dataclass
class Settings:
    """Everything a problem file sets, checked (see docs/problems.md); its
    passive joints are marked on the model (_layout.passive)."""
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
    velocity_limit: Array      # per joint, 0: none ([limits], times their scales)
    acceleration_limit: Array
    jerk_limit: Array
    torque_limit: Array
    limit_method: str
    check_points: int
    refine: bool
    options: Options
    payload: Optional[Payload] = None
    payload_weight: float = 0.0
    velocity_weight: Array = field(default_factory=lambda: np.zeros(0))
    acceleration_weight: Array = field(default_factory=lambda: np.zeros(0))
    jerk_weight: Array = field(default_factory=lambda: np.zeros(0))
    duration_weight: float = 0.0
    drives: Optional[Drives] = None
    cartesian: List[Cartesian] = field(default_factory=list)
    loops: List[Loop] = field(default_factory=list)
    loop_tolerance: List[float] = field(default_factory=list)
    loop_times: List[float] = field(default_factory=list)  # more times of the closure rows
    initial: Optional[Initial] = None
    refinement: Optional[Refinement] = None  # [trajectory] refine
    search: Search = field(default_factory=Search)


def box_unit_inertia(size: Sequence[float]) -> Array:
    """(Ixx, Ixy, Ixz, Iyy, Iyz, Izz) of a 1 kg solid box a x b x c about its centre."""
    a, b, c = (float(s) for s in size)
    return np.array([(b * b + c * c) / 12, 0, 0, (a * a + c * c) / 12, 0, (a * a + b * b) / 12])


class _Reader:
    """The checked values of one problem dict (_schema.Values) on its model."""

    def __init__(self, model: Model, spec: Mapping[str, Any], source: str) -> None:
        self.model, self.spec, self.source = model, spec, source
        self.values = Values(spec, source, Joints(model.joint_names, model.mimic_joints))
        self.get, self.has, self.where = self.values.get, self.values.has, self.values.where

    def joints(self, given: Mapping[int, float], fill: float) -> Array:
        """A per-joint value in joint order: the joints `given` sets, `fill`
        for the others."""
        out = np.full(self.model.nq, float(fill))
        for j, x in given.items():
            out[j] = x
        return out

    def per_joint(self, table: str, name: str) -> Array:
        """A per-joint key, its default where the file does not set it."""
        v = self.get(table, name)
        return self.joints(v, default(table, name)) if isinstance(v, Mapping) else \
            np.full(self.model.nq, float(v))

    def limit(self, name: str, urdf: Optional[Array]) -> Array:
        """A [limits] key: true (the URDF's `urdf`), false, or per joint (a
        table by joint name limits only the joints it names), times its
        scale where it has one; 0 for none (an infinite URDF limit too)."""
        v = self.get("limits", name)
        if v is True and urdf is None:
            raise ProblemError(f"{self.where('limits', name)} = true: a URDF has no {name} "
                               "limits; give them per joint or false")
        if isinstance(v, bool):
            out = np.array(urdf, dtype=float) if v else np.zeros(self.model.nq)
        else:
            out = self.joints(v, 0.0)
        out[~np.isfinite(out)] = 0.0
        scale = f"{name}_scale"
        return out * self.get("limits", scale) if scale in TABLES["limits"] else out

    def link(self, where: str, name: str) -> Tuple[int, Any]:
        """The carrying joint's link and the offset (a poe_transform) of
        URDF link `name`."""
        try:
            return self.model._frame(name)
        except KeyError as e:
            raise ProblemError(f"{where}: {e.args[0]}") from None

    @staticmethod
    def axes(text: str, where: str) -> str:
        """'zx' -> 'xz', the axes named, checked."""
        if any(c not in AXES for c in text):
            raise ProblemError(f"{where} = {shown(text)} is not letters of 'xyz'")
        return "".join(a for a in AXES if a in text)


def model_of(spec: Mapping[str, Any], base: Any, source: str) -> Tuple[Model, Mapping[str, Any]]:
    """The model of a problem dict (its tables and keys checked; [model]
    urdf relative to `base`, with its gravity) and the dict with its
    primitives file relative to `base` too."""
    check_tables(spec, source)
    if "urdf" not in spec.get("model", {}):
        raise ProblemError(f"{source}: [model] urdf is required")
    where = lambda name: f"{source}: [model] {name}"  # noqa: E731
    urdf = Path(base) / check(key("model", "urdf"), spec["model"]["urdf"], where("urdf"))
    try:
        model = Model.from_urdf(urdf)
    except ModelError as e:
        raise ModelError(f"{where('urdf')}: {e}") from None
    init = spec.get("initial")
    if isinstance(init, Mapping) and isinstance(init.get("primitives"), str):
        spec = {**spec, "initial": {**init, "primitives": str(Path(base) / init["primitives"])}}
    if "gravity" in spec["model"]:
        model.gravity = check(key("model", "gravity"), spec["model"]["gravity"], where("gravity"))
    return model, spec


def read(model: Model, spec: Mapping[str, Any], source: str) -> Settings:
    """The Settings of the problem dict `spec` (tables and keys already
    checked by _schema.check_tables) on `model`; marks the model's passive
    joints. Raises ProblemError naming the file, the key, the joint, the
    value and the bound."""
    r = _Reader(model, spec, source)
    _layout.mark_passive(model, r.get("model", "passive") or [])
    free_start, free_end = r.get("trajectory", "free_start"), r.get("trajectory", "free_end")
    if not free_end and not r.has("goal", "q"):
        raise ProblemError(f"{r.where('goal', 'q')} is required (where the motion ends), "
                           "unless [trajectory] free_end = true")
    q_start, q_end = r.per_joint("start", "q"), r.per_joint("goal", "q")
    goal = q_end.copy()
    if free_end and not r.has("goal", "q"):  # the guess: stay (or _seed_end)
        q_end = q_start.copy()
    degree = r.get("trajectory", "degree")
    control_points, refinement = _refinement(r, degree)
    least = degree + 1 + (degree == 5)
    if control_points < least:
        raise ProblemError(f"{r.where('trajectory', 'control_points')} = {control_points} is "
                           f"below the minimum {least} of degree {degree}")
    loops, loop_tolerance = _loops(r)
    if loops and refinement is not None:
        raise ProblemError(f"{r.where('trajectory', 'control_points')}: a problem with [[loop]] "
                           "is not refined by knot insertion (its loop rows are refined on "
                           "the dense grid): give a number, without refine")
    if loops and r.get("solver", "starts") > 1:
        raise ProblemError(f"{r.where('solver', 'starts')} = {r.get('solver', 'starts')}: a "
                           "problem with [[loop]] solves from one start")
    if loops and r.has("trajectory", "passive"):
        raise ProblemError(f"{r.where('trajectory', 'passive')}: with [[loop]] the cut "
                           "wrenches hold the passive joints' torques at 0: leave it out")
    mode = r.get("trajectory", "passive")
    integrated = mode == "integrate" and any(_layout.passive(model)) and not loops
    duration = r.get("trajectory", "duration")
    flight_steps = 0
    if integrated:
        flight_steps = max(1, int(math.ceil(duration / r.get("trajectory", "integration_step")
                                            - 1e-9)))
    velocities = [dict(r.get(table, "qd") or {}) for table in ("start", "goal")]
    duration_min = duration_max = duration
    if r.has("trajectory", "duration_bounds"):
        duration_min, duration_max = r.get("trajectory", "duration_bounds")
        if not duration_min <= duration <= duration_max:
            raise ProblemError(f"{r.where('trajectory', 'duration')} = {shown(duration)} is "
                               f"outside duration_bounds {shown([duration_min, duration_max])}")
    target = r.get("cost", "terminal_target")
    s = Settings(
        degree=degree, control_points=control_points, free_start=free_start, free_end=free_end,
        q_start=q_start, q_end=q_end, locked=r.get("trajectory", "locked") or [],
        integrated=integrated, flight_steps=flight_steps,
        rest_start=r.get("trajectory", "rest_start"), rest_end=r.get("trajectory", "rest_end"),
        start_velocity=velocities[0], end_velocity=velocities[1], duration=duration,
        duration_min=duration_min, duration_max=duration_max,
        effort_weight=r.get("cost", "effort"), passive_weight=r.get("cost", "passive"),
        weight=r.per_joint("cost", "weights"),
        terminal_weight=r.per_joint("cost", "terminal_weight"),
        terminal_target=goal if target is None else r.joints(target, 0.0),
        quadrature_points=r.get("solver", "quadrature_points"),
        position_limits=r.get("limits", "position"),
        velocity_limit=r.limit("velocity", model.velocity_limit),
        acceleration_limit=r.limit("acceleration", None), jerk_limit=r.limit("jerk", None),
        torque_limit=r.limit("torque", model.effort_limit),
        limit_method=r.get("limits", "method"), check_points=r.get("limits", "check_points"),
        refine=r.get("limits", "refine"), options=_options(r))
    _within_limits(r, s)
    if r.has("payload"):
        s.payload = _payload(r)
    s.payload_weight = r.get("cost", "payload")
    s.velocity_weight, s.acceleration_weight, s.jerk_weight = (
        r.per_joint("cost", name) for name in ("velocity", "acceleration", "jerk"))
    s.duration_weight = r.get("cost", "duration")
    if r.has("drives"):
        s.drives = Drives(**{k: r.per_joint("drives", k) for k in ("armature", "viscous",
                                                                     "coulomb")},
                          coulomb_speed=r.get("drives", "coulomb_speed"))
    s.cartesian = _cartesians(r, (duration, duration_min, duration_max))
    s.loops, s.loop_tolerance = loops, loop_tolerance
    if loops:
        check_loop_ends(s, model, source)
    elif free_end and not r.has("goal", "q") and not r.has("initial"):
        _seed_end(r, s)
    if r.has("initial"):
        s.initial = _initial(r, s, spec["initial"])
    elif loops:  # the straight line, moved onto the loops
        P = _warm.within_limits(
            _warm.loop_guess(model, loops, degree, control_points, _layout.repeated(s),
                             s.q_start, s.q_end, s.locked), spec, degree, model.lower, model.upper)
        s.initial = Initial(control_points=P, variables=_layout.trajectory_variables(s, P),
                            start=P[0] if s.free_start else None,
                            end=P[-1] if s.free_end else None)
    s.refinement = refinement
    s.search = Search(**{name: r.get("solver", name) for name in ("starts", "seed", "workers")})
    return s


def _refinement(r: _Reader, degree: int) -> Tuple[int, Optional[Refinement]]:
    """[trajectory] control_points and refine: the control points of the
    (first) solve, and the refinement when "auto" or refine asks for one."""
    m = r.get("trajectory", "control_points")
    if m != "auto" and not r.has("trajectory", "refine"):
        return m, None
    table = r.get("trajectory", "refine") or check(key("trajectory", "refine"), {}, "")
    most = table["max_points"]
    if m == "auto":
        m = _cproblem.refine_start(degree, most)
        if m < 0:
            raise ProblemError(f"{r.where('trajectory', 'refine')}.max_points = {most} leaves "
                               f"no level of degree {degree}")
    elif m > most:
        raise ProblemError(f"{r.where('trajectory', 'refine')}.max_points = {most} is below "
                           f"control_points = {m}")
    return m, Refinement(tol=table["tol"], max_points=most)


def _seed_end(r: _Reader, s: Settings) -> None:
    """A free end without [goal] q starts its guess where inverse
    kinematics from [start] q puts a waypoint at the end that fixes the
    whole position (and the whole orientation, if it gives one), rather
    than at [start] q. Locked joints keep their start; the seed is kept
    only if it still reaches the target then."""
    full = 0b111
    for c in s.cartesian:
        if c.at != 1.0 or c.position is None or c.axes != full:
            continue
        pose = c.rotation is not None and c.rotation_axes == full
        target: Array = c.position
        if pose:
            target = np.eye(4)
            target[:3, :3], target[:3, 3] = c.rotation, c.position - c.rotation @ c.point
        ik = r.model.inverse_kinematics(c.link, target, s.q_start, point=None if pose else c.point)
        q = ik.q.copy()
        q[s.locked] = s.q_start[s.locked]
        T = r.model.frame_pose(q, c.link)
        error = np.linalg.norm(T[:3, :3] @ c.point + T[:3, 3] - c.position)
        if pose:
            error += np.linalg.norm(T[:3, :3] - c.rotation)
        if ik.success and error < 1e-8:
            s.q_end = q
        return


def _within_limits(r: _Reader, s: Settings) -> None:
    """The fixed ends (and a free end's initial guess) within the joint
    limits, and locked joints ending where they start; the error names the
    joint, its value and the limit."""
    m = r.model
    for table, q in (("start", s.q_start), ("goal", s.q_end)):
        for j, name in enumerate(m.joint_names):
            if not s.position_limits:
                break
            for side, limit, out in (("lower", m.lower[j], q[j] < m.lower[j]),
                                     ("upper", m.upper[j], q[j] > m.upper[j])):
                if out:
                    raise ProblemError(
                        f"{r.where(table, 'q')}.{name} = {shown(float(q[j]))} is "
                        f"{'below' if side == 'lower' else 'above'} the joint's {side} limit "
                        f"{shown(float(limit))}")
    for j in s.locked:
        if s.q_end[j] != s.q_start[j]:
            name = m.joint_names[j]
            raise ProblemError(f"{r.where('trajectory', 'locked')}: joint '{name}' is locked at "
                               f"[start] q.{name} = {shown(float(s.q_start[j]))} but [goal] "
                               f"q.{name} = {shown(float(s.q_end[j]))}: a locked joint must end "
                               "where it starts")


def _options(r: _Reader) -> Options:
    get = lambda name: r.get("solver", name)  # noqa: E731
    return Options(tol=get("tol"), max_iter=get("max_iter"), max_time=get("max_time"),
                   print_level=get("print_level"), gradient=get("gradient"),
                   derivative_test=get("derivative_test"), lbfgs_history=get("lbfgs_history"),
                   hessian=get("hessian"), ipopt=dict(get("ipopt") or {}))


def _payload(r: _Reader) -> Payload:
    get = lambda name: r.get("payload", name)  # noqa: E731
    if not r.has("payload", "link"):
        raise ProblemError(f"{r.where('payload', 'link')} is required")
    link, offset = r.link(r.where("payload", "link"), get("link"))
    if link < 0:
        raise ProblemError(f"{r.where('payload', 'link')} = {shown(get('link'))} is fixed to "
                           "the base: a payload there moves nothing")
    shape = get("shape")
    Ic = np.zeros(6)  # a point mass
    if shape in ("plate", "box"):
        if not r.has("payload", "size"):
            raise ProblemError(f"{r.where('payload', 'size')}: a {shape} needs [a, b, c] in m")
        Ic = box_unit_inertia(get("size"))
    # the payload's centre in the carrying link's frame: offset o within
    # the URDF link's frame F, F itself at (R_F, p_F) on the link
    F = transform_matrix(offset)
    com = F.copy()
    com[:3, 3] = F[:3, 3] + F[:3, :3] @ np.array(get("offset"), dtype=float)
    mass = get("mass")
    lo, hi = get("bounds") if r.has("payload", "bounds") else (mass, mass)
    if not lo <= mass <= hi:
        raise ProblemError(f"{r.where('payload', 'mass')} = {shown(mass)} is outside the "
                           f"payload bounds {shown([lo, hi])}")
    return Payload(link=link, com=com, inertia=Ic, mass=mass, low=lo, high=hi)


_WAYPOINT_KEYS = ("position", "rpy", "axes", "rotation_axes", "at", "at_fraction")
_PATH_KEYS = ("during", "during_fraction", "lower", "upper", "tilt", "axis", "up")


def _cartesians(r: _Reader, duration: Tuple[float, float, float]) -> List[Cartesian]:
    """The [[cartesian]] entries (their values checked by kind);
    `duration` (T, min, max) of the problem."""
    out = []
    for c, item in enumerate(r.values.items("cartesian")):
        where = lambda name: r.where("cartesian", name, c)  # noqa: E731
        if "link" not in item:
            raise ProblemError(f"{where('link')} is required")
        link, _ = r.link(where("link"), item["link"])
        if link < 0:
            raise ProblemError(f"{where('link')} = {shown(item['link'])} is fixed to the base")
        waypoint = [k for k in _WAYPOINT_KEYS if k in item]
        path = [k for k in _PATH_KEYS if k in item]
        if waypoint and path:
            raise ProblemError(f"{r.source}: [[cartesian]] {c + 1}: {', '.join(waypoint)} "
                               f"make a waypoint and {', '.join(path)} a path constraint: one "
                               "entry is one of them")
        e = Cartesian(number=c + 1, link=item["link"],
                      point=np.array(item.get("point", default("cartesian", "point")), float))
        (_path if path else _waypoint)(r, item, e, where, duration)
        out.append(e)
    return out


def _fraction(where: str, t: float, duration: Tuple[float, float, float], name: str) -> float:
    """Time t [s] as a fraction of the (fixed) duration."""
    T, lo, hi = duration
    if lo < hi:
        raise ProblemError(f"{where} = {shown(t)}: a time in seconds needs a fixed duration; "
                           f"with duration_bounds give {name}_fraction")
    if not t <= T:
        raise ProblemError(f"{where} = {shown(t)} is after the motion's end, {shown(T)} s")
    return t / T


def _waypoint(r: _Reader, item: Mapping[str, Any], e: Cartesian, where: Any,
              duration: Tuple[float, float, float]) -> None:
    get = lambda name: item.get(name, default("cartesian", name))  # noqa: E731
    if "position" not in item and "rpy" not in item:
        raise ProblemError(f"{where('position')} is required (or rpy): a waypoint needs one")
    if "position" in item:
        e.position = np.array(item["position"], dtype=float)
        e.axes = r.axes(get("axes"), where("axes"))
    elif "axes" in item:
        raise ProblemError(f"{where('axes')} needs position")
    if "rpy" in item:
        e.rotation = rpy_matrix(item["rpy"])
        e.rotation_axes = r.axes(get("rotation_axes"), where("rotation_axes"))
    elif "rotation_axes" in item:
        raise ProblemError(f"{where('rotation_axes')} needs rpy")
    if "at" in item and "at_fraction" in item:
        raise ProblemError(f"{where('at_fraction')}: give at or at_fraction, not both")
    if "at_fraction" in item:
        e.at = item["at_fraction"]
    elif isinstance(get("at"), str):
        e.at = 0.0 if get("at") == "start" else 1.0
    else:
        e.at = _fraction(where("at"), get("at"), duration, "at")


def _path(r: _Reader, item: Mapping[str, Any], e: Cartesian, where: Any,
          duration: Tuple[float, float, float]) -> None:
    if "during" in item and "during_fraction" in item:
        raise ProblemError(f"{where('during_fraction')}: give during or during_fraction, not "
                           "both")
    span = item.get("during_fraction", item.get("during", default("cartesian", "during")))
    if span == "all":
        e.during = (0.0, 1.0)
    elif "during_fraction" in item:
        e.during = span
    else:
        e.during = (_fraction(where("during"), span[0], duration, "during"),
                    _fraction(where("during"), span[1], duration, "during"))
    e.lower, e.upper = dict(item.get("lower", {})), dict(item.get("upper", {}))
    for a in AXES:
        if a in e.lower and a in e.upper and e.lower[a] > e.upper[a]:
            raise ProblemError(f"{where('lower')}.{a} = {shown(e.lower[a])} is above "
                               f"upper.{a} = {shown(e.upper[a])}")
    if "tilt" in item:
        e.tilt = item["tilt"]
        for name in ("axis", "up"):
            v = np.array(item.get(name, default("cartesian", name)), dtype=float)
            if not np.any(v):
                raise ProblemError(f"{where(name)} = {shown(list(v))} is not a direction")
            setattr(e, name, v / np.linalg.norm(v))
    elif "axis" in item or "up" in item:
        raise ProblemError(f"{where('axis' if 'axis' in item else 'up')} belongs to a tilt: "
                           "needs tilt")
    if not e.lower and not e.upper and e.tilt is None:
        raise ProblemError(f"{r.source}: [[cartesian]] {e.number}: a path constraint needs "
                           "lower, upper or tilt")


def _loops(r: _Reader) -> Tuple[List[Loop], List[float]]:
    """[[loop]]: two URDF frames that coincide, the held axes, and the
    tolerance of each."""
    out: List[Loop] = []
    tolerance: List[float] = []
    for c, item in enumerate(r.values.items("loop")):
        where = f"{r.source}: [[loop]] {c + 1}"
        frames = item.get("frames")
        if frames is None or len(frames) != 2:
            raise ProblemError(f"{where}: frames must be two URDF link names, got "
                               f"{shown(frames)}")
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
        tol = item.get("tolerance", default("loop", "tolerance"))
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
    where = lambda name: r.where("initial", name)  # noqa: E731
    if r.has("initial", "primitives"):
        if r.has("initial", "control_points"):
            raise ProblemError(f"{where('primitives')}: give control_points or primitives, "
                               "not both")
        try:
            P = _blend.initial_control_points(init, r.source, r.model, r.spec, s.degree,
                                              s.control_points, s.q_start, s.q_end)
        except ValueError as e:
            raise ProblemError(str(e)) from None
    elif r.has("initial", "weights"):
        raise ProblemError(f"{where('weights')}: weights of what? needs primitives")
    elif r.has("initial", "control_points"):
        P = r.get("initial", "control_points")
    else:
        raise ProblemError(f"{r.source}: [initial] needs control_points or primitives")
    if P.shape != (m, n):
        raise ProblemError(f"{where('control_points')}: shape {P.shape}, expected "
                           f"({m}, {n}) (control_points x joints)")
    a, b = _layout.repeated(s)
    start, end = P[0], P[-1]
    if not (np.allclose(P[:a], start) and np.allclose(P[m - b:], end)):
        raise ProblemError(f"{where('control_points')}: the first {a} and the "
                           f"last {b} rows must repeat (rest at an end at rest)")
    if not s.free_start and not np.allclose(start, s.q_start):
        raise ProblemError(f"{where('control_points')}: the first row differs "
                           "from [start] q, which is fixed")
    if not s.free_end and not np.allclose(end, s.q_end):
        raise ProblemError(f"{where('control_points')}: the last row differs "
                           "from [goal] q, which is fixed")
    return Initial(control_points=P, variables=_layout.trajectory_variables(s, P),
                   start=start if s.free_start else None, end=end if s.free_end else None)
