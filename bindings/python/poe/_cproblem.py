"""The C optimizer's problem and options (poe_opt_problem, poe_opt_options;
poe/opt.h) from the checked settings of a problem file (_settings), and the
C calls on them: the one module that knows those structs' fields. Their
defaults (poe_opt_problem_defaults, poe_opt_options_defaults) are the
problem file's (_schema). The planned joints on the C problem's tree and
its trajectory variables: _layout."""
from __future__ import annotations

import contextlib
import functools
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from ._errors import ProblemError, raise_status
from ._geometry import store_transform, transform_matrix
from ._layout import Tree
from ._model import Model
from ._outcome import Level, Outcome, Row
from ._poe_cffi import ffi, lib
from ._result import SUCCESS

__all__ = ["HAVE_OPTIMIZER", "HESSIANS", "LIMIT_METHODS", "MAX_CONTROL_POINTS",
           "MAX_GAUSS_POINTS", "ROW_KINDS", "CProblem", "defaults", "refinable", "refine_next",
           "refine_start", "require", "succeeded"]

Array = NDArray[np.float64]
_DOUBLES = ffi.typeof("double[]")
HAVE_OPTIMIZER = hasattr(lib, "poe_opt_solve")
MAX_CONTROL_POINTS = lib.POE_MAX_CONTROL_POINTS
MAX_GAUSS_POINTS = lib.POE_MAX_GAUSS_POINTS
#: [solver] hessian: the names of poe/opt.h's POE_HESSIAN_ constants
#: (POE_HESSIAN_LIMITED_MEMORY: "limited-memory"), in their order.
HESSIANS: Dict[str, int] = dict(sorted(
    ((name[len("POE_HESSIAN_"):].lower().replace("_", "-"), getattr(lib, name))
     for name in dir(lib) if name.startswith("POE_HESSIAN_")), key=lambda item: item[1]))


#: [limits] method: the names of POE_LIMITS_HULL and POE_LIMITS_SAMPLED, by value.
LIMIT_METHODS: Dict[int, str] = {lib.POE_LIMITS_HULL: "hull", lib.POE_LIMITS_SAMPLED: "sampled"} \
    if HAVE_OPTIMIZER else {}


def require() -> None:
    """RuntimeError when the package was built without the optimizer."""
    if not HAVE_OPTIMIZER:
        raise RuntimeError("poe was built without Ipopt: install coinor-libipopt-dev and "
                           "pkg-config, then reinstall the package")


def _check(st: int, what: str) -> None:
    if st != lib.POE_OK:  # pragma: no cover - a broken build
        raise_status(st, what)


@functools.lru_cache(maxsize=None)
def defaults() -> Dict[Tuple[str, str], Any]:
    """The problem file's value of each (table, key) that the C defaults
    functions set."""
    require()
    pb, o = ffi.new("poe_opt_problem *"), ffi.new("poe_opt_options *")
    _check(lib.poe_opt_problem_defaults(pb, ffi.new("poe_model *")), "poe_opt_problem_defaults")
    _check(lib.poe_opt_options_defaults(o), "poe_opt_options_defaults")
    name = {code: key for key, code in HESSIANS.items()}
    return {
        ("trajectory", "degree"): pb.trajectory.degree,
        ("trajectory", "control_points"): pb.trajectory.control_points,
        ("trajectory", "duration"): float(pb.trajectory.duration),
        ("trajectory", "free_start"): bool(pb.trajectory.free_start),
        ("trajectory", "free_end"): bool(pb.trajectory.free_end),
        ("trajectory", "rest_start"): bool(pb.trajectory.rest_start),
        ("trajectory", "rest_end"): bool(pb.trajectory.rest_end),
        ("cost", "effort"): float(pb.cost.effort),
        ("cost", "weights"): float(pb.cost.weights[0]),
        ("cost", "terminal_weight"): float(pb.cost.terminal_weight[0]),
        ("cost", "payload"): float(pb.cost.payload),
        ("cost", "passive"): float(pb.cost.passive),
        ("cost", "velocity"): float(pb.cost.velocity[0]),
        ("cost", "acceleration"): float(pb.cost.acceleration[0]),
        ("cost", "jerk"): float(pb.cost.jerk[0]),
        ("cost", "duration"): float(pb.cost.duration),
        ("limits", "position"): bool(pb.limits.position),
        ("limits", "method"): LIMIT_METHODS[pb.limits.method],
        ("limits", "check_points"): pb.limits.check_points,
        ("limits", "refine"): pb.limits.refine > 0,
        ("payload", "mass"): float(pb.payload.mass),
        ("drives", "armature"): float(pb.drives.armature[0]),
        ("drives", "viscous"): float(pb.drives.viscous[0]),
        ("drives", "coulomb"): float(pb.drives.coulomb[0]),
        ("drives", "coulomb_speed"): float(pb.drives.coulomb_speed),
        ("solver", "tol"): float(o.tol),
        ("solver", "max_iter"): o.max_iter,
        ("solver", "max_time"): float(o.max_cpu_time),
        ("solver", "print_level"): o.print_level,
        ("solver", "gradient"): "finite-difference" if o.finite_differences else "exact",
        ("solver", "quadrature_points"): pb.cost.quadrature_points,
        ("solver", "derivative_test"): bool(o.derivative_test),
        ("solver", "lbfgs_history"): o.lbfgs_history,
        ("solver", "hessian"): name[o.hessian],
    }


def refine_start(degree: int, max_points: int) -> int:
    """The coarsest level of control_points = "auto" (poe_opt_refine_start;
    -1: none)."""
    require()
    return int(lib.poe_opt_refine_start(degree, max_points))


def refine_next(degree: int, m: int) -> int:
    """The control points of the level after one of m (poe_opt_refine_next)."""
    return int(lib.poe_opt_refine_next(degree, m))


def refinable(status_code: int, violation: float) -> bool:
    """Whether the next level may start from one that ended so (poe_opt_refinable)."""
    return bool(lib.poe_opt_refinable(status_code, violation))


def succeeded(status_code: int) -> bool:
    """Ipopt's Solve_Succeeded or Solved_To_Acceptable_Level."""
    return status_code in SUCCESS


def _mask(axes: str) -> int:
    """'xz' -> the bit mask 0b101."""
    return sum(1 << "xyz".index(a) for a in axes)


def _text(ipopt: Dict[str, Any]) -> bytes:
    """Ipopt options as poe_opt_options.ipopt's lines "name value"."""
    return "".join(f"{k} {str(v).lower() if isinstance(v, bool) else v}\n"
                   for k, v in ipopt.items()).encode()


#: The kinds of rows by the name of their term in the C NLP (poe_nlp_row_info);
#: a Cartesian row is "position", "rotation" or "tilt" by its component. A hull
#: row's value is a derivative control point over its limit (libpoe/opt/term_hull_rows.c).
ROW_KINDS: Dict[str, str] = {"velocity rows": "velocity", "acceleration rows": "acceleration",
                             "jerk rows": "jerk", "velocity hull rows": "velocity hull",
                             "acceleration hull rows": "acceleration hull",
                             "jerk hull rows": "jerk hull",
                             "torque rows": "torque", "passive rows": "passive",
                             "Cartesian waypoints": "cartesian",
                             "Cartesian path constraints": "cartesian",
                             "mimic rows": "mimic"}
#: A Cartesian row's kind and axis by its component (cartesian_rows.h).
_CARTESIAN_COMPONENTS = [("position", a) for a in range(3)] + \
    [("rotation", a) for a in range(3)] + [("tilt", -1)]


class CProblem:
    """The poe_opt_problem of a problem's Settings (checked by
    poe_opt_check), the buffers it points to, and the C calls on it."""

    def __init__(self, model: Model, s: Any, source: str) -> None:
        """`s`: the _settings.Settings of the problem file `source`."""
        require()
        self.model, self.source = model, source
        self.settings = s
        self.tree = Tree(model)
        self._keep: List[Any] = []  # C buffers the problem points to
        pb = self.pb = ffi.new("poe_opt_problem *")
        _check(lib.poe_opt_problem_defaults(pb, model._m), "poe_opt_problem_defaults")
        self._mimic(s)
        self._trajectory(s)
        self._cost(s)
        self._limits(s)
        if s.payload is not None:
            self._payload(s.payload)
        pb.cost.payload = s.payload_weight
        if s.drives is not None:
            pb.drives.enabled = 1
            for name in ("armature", "viscous", "coulomb"):
                self._fill(getattr(pb.drives, name), getattr(s.drives, name))
            pb.drives.coulomb_speed = s.drives.coulomb_speed
        if s.cartesian:
            entries = ffi.new("poe_cartesian[]", len(s.cartesian))
            self._keep.append(entries)
            for c, item in enumerate(s.cartesian):
                self._cartesian(entries[c], item)
            pb.cartesian, pb.ncartesian = entries, len(s.cartesian)
            self._fixed_ends(s.cartesian)
        self._loops(s.loops, s.loop_tolerance, s.loop_times)
        if s.initial is not None:
            self._initial(s.initial)
        why = ffi.new("char **")
        st = lib.poe_opt_check(pb, ffi.cast("const char **", why))
        if st != lib.POE_OK:
            raise ProblemError(f"{source}: {ffi.string(why[0]).decode()}")
        d = pb.drives  # the planned joints' (add_drive_torque)
        planned = [ffi.new("double[]", list(self.tree.pick(np.array(list(getattr(d, name))))))
                   for name in ("armature", "viscous", "coulomb")]
        self._keep.extend(planned)
        self._actuators = ffi.new("poe_actuators *", {
            "armature": planned[0], "viscous": planned[1], "coulomb": planned[2],
            "eps": d.coulomb_speed})

    # ------------------------------------------------------------ filling

    def _fill(self, out: Any, values: Sequence[float]) -> None:
        """A C array per tree joint from values per planned joint (0 at the mimics)."""
        for i, v in enumerate(self.tree.spread(values)):
            out[i] = v

    def _mimic(self, s: Any) -> None:
        """pb.mimic: each mimic joint of the tree and the joint it follows
        (with B-splines only, and no loops)."""
        if self.tree.mimic and (s.integrated or s.loops):
            what = "[[loop]]" if s.loops else ('[trajectory] passive = "integrate" (the default '
                                              'with passive joints; "constrain" takes them)')
            raise ProblemError(f"{self.source}: {what} does not take mimic joints "
                               f"({', '.join(self.model.mimic_joints)})")
        mc = self.pb.mimic
        mc.count = len(self.tree.mimic)
        for k, (i, master, a, b) in enumerate(self.tree.mimic):
            mc.joint[k], mc.master[k], mc.multiplier[k], mc.offset[k] = i, master, a, b

    def _locked(self, locked: Sequence[int]) -> List[int]:
        """The tree joints held at their start: the planned ones locked and
        their mimics, and the mimics of fixed joints."""
        held = {self.tree.joints[k] for k in locked}
        return sorted(held | {i for i, master, _, _ in self.tree.mimic
                              if master < 0 or master in held})

    def _trajectory(self, s: Any) -> None:
        pb, tr, tree = self.pb, self.pb.trajectory, self.tree
        tr.degree, tr.control_points = s.degree, s.control_points
        tr.free_start, tr.free_end = int(s.free_start), int(s.free_end)
        for i, (q0, q1) in enumerate(zip(tree.positions(s.q_start), tree.positions(s.q_end))):
            tr.q_start[i], tr.q_end[i] = q0, q1
        for i in self._locked(s.locked):
            tr.locked[i] = 1
        pb.path = lib.POE_PATH_INTEGRATED if s.integrated else lib.POE_PATH_SPLINES
        if s.integrated:
            pb.integrated.steps = s.flight_steps
        tr.rest_start, tr.rest_end = int(s.rest_start), int(s.rest_end)
        for velocity, given, value in ((s.start_velocity, tr.start_velocity_set,
                                        tr.start_velocity),
                                       (s.end_velocity, tr.end_velocity_set, tr.end_velocity)):
            for j, v in velocity.items():
                for i in np.flatnonzero(tree.G[:, j]):
                    given[i], value[i] = 1, tree.G[i, j] * v
        tr.duration, tr.duration_min, tr.duration_max = s.duration, s.duration_min, \
            s.duration_max

    def _limits(self, s: Any) -> None:
        lim = self.pb.limits
        lim.position, lim.check_points = int(s.position_limits), s.check_points
        lim.method = {name: code for code, name in LIMIT_METHODS.items()}[s.limit_method]
        if not s.refine:  # else the C default's passes
            lim.refine = 0
        for name, values in (("velocity", s.velocity_limit), ("acceleration",
                             s.acceleration_limit), ("jerk", s.jerk_limit),
                             ("torque", s.torque_limit)):
            self._fill(getattr(lim, name), values)

    def _cost(self, s: Any) -> None:
        pb = self.pb
        pb.cost.effort, pb.cost.passive = s.effort_weight, s.passive_weight
        pb.cost.duration = s.duration_weight
        for name, values in (("weights", s.weight), ("terminal_weight", s.terminal_weight),
                             ("terminal_target", s.terminal_target),
                             ("velocity", s.velocity_weight),
                             ("acceleration", s.acceleration_weight), ("jerk", s.jerk_weight)):
            self._fill(getattr(pb.cost, name), values)
        pb.cost.quadrature_points = s.quadrature_points

    def _payload(self, p: Any) -> None:
        pb = self.pb
        com = ffi.new("poe_transform *")
        store_transform(com, p.com)
        st = lib.poe_inertia_from_com(1.0, com, ffi.new("double[6]", list(p.inertia)),
                                      ffi.addressof(pb.payload, "unit"))
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: [payload] shape")
        pb.payload.link = p.link
        pb.payload.mass, pb.payload.min, pb.payload.max = p.mass, p.low, p.high

    def _cartesian(self, k: Any, c: Any) -> None:
        """The poe_cartesian k of the entry c (_settings.Cartesian): its
        point, axes and orientation moved from the URDF link's frame to the
        frame of the link that carries it; its times as fractions of T."""
        link, offset = self.model._frame(c.link)
        F = transform_matrix(offset)
        k.link = link
        point, axis = F[:3, :3] @ c.point + F[:3, 3], F[:3, :3] @ c.axis
        for i in range(3):
            k.point[i], k.axis[i], k.up[i] = point[i], axis[i], c.up[i]
        if c.waypoint:
            k.when, k.time[0] = lib.POE_CARTESIAN_FRACTION, c.at
            H = np.eye(4)
            if c.rotation is not None:  # the URDF frame's axes: the link's are R_t R_off^T
                H[:3, :3] = c.rotation @ F[:3, :3].T
            if c.position is not None:
                H[:3, 3] = c.position
            store_transform(ffi.addressof(k, "target"), H)
            k.position_axes, k.rotation_axes = _mask(c.axes), _mask(c.rotation_axes)
            return
        k.when = lib.POE_CARTESIAN_DURING_FRACTION
        k.time[0], k.time[1] = c.during
        k.lower_axes, k.upper_axes = _mask("".join(c.lower)), _mask("".join(c.upper))
        for i, a in enumerate("xyz"):
            k.lower[i], k.upper[i] = c.lower.get(a, 0.0), c.upper.get(a, 0.0)
        k.tilt = c.tilt or 0.0

    def _fixed_ends(self, entries: Sequence[Any]) -> None:
        """ProblemError naming the entry and its gap where one at a fixed
        start or end does not hold there (poe_opt_cartesian_gap)."""
        gap, end = ffi.new("double *"), ffi.new("int *")
        for c, e in enumerate(entries):
            _check(lib.poe_opt_cartesian_gap(self.pb, c, gap, end), "poe_opt_cartesian_gap")
            if end[0] >= 0:
                which, flag, q = (("end", "free_end", "goal") if end[0] else
                                  ("start", "free_start", "start"))
                what = "from its target" if e.waypoint else "outside its bounds"
                metres = e.position is not None or bool(e.lower or e.upper)
                radians = e.rotation is not None or e.tilt is not None
                unit = "m" if not radians else ("rad" if not metres else "m or rad")
                raise ProblemError(
                    f"{self.source}: [[cartesian]] {e.number} (link '{e.link}') is {gap[0]:.6g} "
                    f"{unit} {what} at the {which}, which is fixed: the [{q}] q there must "
                    f"meet it, or set [trajectory] {flag} = true")

    def _loops(self, loops: Sequence[Any], tolerance: Sequence[float],
               times: Sequence[float]) -> None:
        """[[loop]]: the poe_loop of each (Model's frames), its tolerance,
        and the extra times of the closure rows."""
        if not loops:
            return
        c, count, _ = self.model._c_loops(loops)
        L = self.pb.loops
        L.count = count
        for i in range(count):
            L.loop[i] = c[i]
            L.tolerance[i] = tolerance[i]
        extra = ffi.new("double[]", [float(t) for t in times] or [0.0])
        self._keep.append(extra)
        L.nextra, L.extra = len(times), extra

    def _initial(self, init: Any) -> None:
        pb = self.pb
        for q, end in ((pb.trajectory.q_start, init.start), (pb.trajectory.q_end, init.end)):
            if end is not None:
                for i, v in enumerate(self.tree.positions(end)):
                    q[i] = v
        points = np.reshape(init.variables, (-1, self.model.nq))
        x = ffi.new("double[]", [float(v) for v in self.tree.positions(points).ravel()])
        self._keep.append(x)
        pb.trajectory.initial = x

    def _options(self) -> Any:
        o = ffi.new("poe_opt_options *")
        lib.poe_opt_options_defaults(o)
        s = self.settings.options
        o.tol, o.max_iter, o.max_cpu_time = s.tol, s.max_iter, s.max_time
        o.print_level, o.lbfgs_history = s.print_level, s.lbfgs_history
        o.finite_differences = int(s.gradient == "finite-difference")
        o.derivative_test = int(s.derivative_test)
        o.hessian = HESSIANS[s.hessian]
        text = ffi.new("char[]", _text(s.ipopt))
        self._keep.append(text)
        o.ipopt = text
        return o

    # ------------------------------------------------------------ solving

    @property
    def control_points(self) -> int:
        """The control points of the problem."""
        return int(self.pb.trajectory.control_points)

    @contextlib.contextmanager
    def at(self, control_points: int) -> Iterator[None]:
        """The problem with other control points while the block runs: those
        of a refined solution, for decode and the samples."""
        tr = self.pb.trajectory
        kept, tr.control_points = tr.control_points, control_points
        try:
            yield
        finally:
            tr.control_points = kept

    def _call(self, on_iteration: Callable[[int, float, float], bool],
              run: Callable[[Any, Any, Any], int], max_iter: Optional[int]) -> Outcome:
        """run(options, result, why), the C call, with the progress callback
        set (and `max_iter` overriding the settings'); its poe_opt_result as
        an Outcome."""
        o = self._options()
        if max_iter is not None:
            o.max_iter = max_iter
        handle = ffi.new_handle(on_iteration)
        o.progress = lib.poepy_progress
        o.user = handle
        room = 4096
        added = ffi.new("poe_opt_added_row[]", room)
        o.added, o.added_max = added, room
        res, why = ffi.new("poe_opt_result *"), ffi.new("char **")
        st = run(o, res, ffi.cast("const char **", why))
        if st != lib.POE_OK:
            raise ProblemError(f"{self.source}: {ffi.string(why[0]).decode()}")
        name = {code: key for key, code in HESSIANS.items()}
        return Outcome(status=ffi.string(res.status_name).decode(), status_code=res.status,
                       cost=res.cost, initial_cost=res.initial_cost, effort=res.effort,
                       initial_effort=res.initial_effort, iterations=res.iterations,
                       solve_time=res.solve_time, violation=res.violation,
                       hessian=name.get(res.hessian, ""), rows=res.rows,
                       refine_passes=res.refine_passes, refined=bool(res.refined),
                       added=[self._added(ffi.string(a.term).decode(), a.joint, float(a.s))
                              for a in added[0:min(res.added_rows, room)]],
                       control_points=self.control_points)

    def _added(self, term: str, joint: int, s: float) -> Tuple[str, int, float]:
        """A row the refinement added: its kind, its planned joint (a
        Cartesian row's component), its time."""
        kind = ROW_KINDS.get(term, "")
        return kind, joint if kind == "cartesian" or joint < 0 else self.tree.planned[joint], s

    def solve(self, on_iteration: Callable[[int, float, float], bool],
              start: Optional[Tuple[Array, float]] = None,
              max_iter: Optional[int] = None) -> Tuple[Array, Outcome]:
        """poe_opt_solve: the variables Ipopt ends on and its report;
        `on_iteration(iteration, cost, violation)` returns False to stop.
        `start`: the trajectory variables (variables()) and the duration to
        start from instead of the problem's; `max_iter` overrides the
        settings'."""
        x = np.zeros(lib.poe_opt_num_variables(self.pb))
        with self._starting(start):
            out = self._call(on_iteration, lambda o, res, why: lib.poe_opt_solve(
                self.pb, o, ffi.from_buffer(_DOUBLES, x), res, why), max_iter)
        return x, out

    def solve_refined(self, on_iteration: Callable[[int, float, float], bool], tol: float,
                      max_points: int, start: Optional[Tuple[Array, float]] = None,
                      solved: Optional[Tuple[Array, Outcome]] = None,
                      max_iter: Optional[int] = None) -> Tuple[Array, Outcome]:
        """poe_opt_solve_refined from the problem's control points (or from
        `start`, as solve), or, given `solved` (a solution x of this problem
        and its Outcome), from the next level of x (poe_opt_refine_problem).
        x is the last level's: decode it within at(out.control_points)."""
        lv = ffi.new("poe_opt_levels *")
        r = ffi.new("poe_opt_refinement *", {"tol": tol, "max_points": max_points})
        with self.at(max_points):
            x = np.zeros(lib.poe_opt_num_variables(self.pb))
        pb, why = self.pb, ffi.new("char **")
        xi = np.zeros(x.size)  # the finer level's start, which pb points to
        if solved is not None:
            pb = ffi.new("poe_opt_problem *")
            st = lib.poe_opt_refine_problem(self.pb, ffi.from_buffer(_DOUBLES, solved[0]), pb,
                                            ffi.from_buffer(_DOUBLES, xi),
                                            ffi.cast("const char **", why))
            if st != lib.POE_OK:
                raise ProblemError(f"{self.source}: {ffi.string(why[0]).decode()}")
            lv.count = 1
            first = solved[1].level()
            for name in ("control_points", "initial_cost", "cost", "effort", "violation",
                         "iterations", "solve_time"):
                setattr(lv.level[0], name, getattr(first, name))
            lv.level[0].status = first.status_code
        with self._starting(start):
            out = self._call(on_iteration, lambda o, res, why: lib.poe_opt_solve_refined(
                pb, o, r, ffi.from_buffer(_DOUBLES, x), res, lv, why), max_iter)
        out.levels = [Level(L.control_points, L.status, L.initial_cost, L.cost, L.effort,
                            L.violation, L.iterations, L.solve_time)
                      for L in lv.level[0:lv.count]]
        out.converged = bool(lv.converged)
        out.control_points = out.levels[-1].control_points
        with self.at(out.control_points):
            return x[:lib.poe_opt_num_variables(self.pb)], out

    @contextlib.contextmanager
    def _starting(self, start: Optional[Tuple[Array, float]]) -> Iterator[None]:
        """The problem starting from start = (trajectory variables,
        duration) while the block runs (None: its own initial guess)."""
        if start is None:
            yield
            return
        tr = self.pb.trajectory
        kept = tr.initial, tr.duration
        buf = ffi.new("double[]", [float(v) for v in start[0]])
        tr.initial, tr.duration = buf, start[1]
        try:
            yield
        finally:
            tr.initial, tr.duration = kept

    def variables(self, P: Array) -> Array:
        """The trajectory variables (the free control points, by
        poe_trajectory_variables) of control points P (m, n) at the
        problem's control points, degree, ends and rest conditions."""
        tr, t = ffi.new("poe_trajectory *"), self.pb.trajectory
        n = self.model.nq
        P = np.ascontiguousarray(P, dtype=np.float64)
        if P.shape != (self.control_points, n):
            raise ValueError(f"control points of shape {P.shape}, expected "
                             f"({self.control_points}, {n})")
        P, n = np.ascontiguousarray(self.tree.positions(P)), self.tree.n
        st = lib.poe_trajectory_init(tr, t.degree, t.control_points, n, t.free_start, t.free_end)
        if st == lib.POE_OK:
            st = lib.poe_trajectory_set_rest(tr, t.rest_start, t.rest_end)
        x = np.zeros(lib.poe_trajectory_num_variables(tr) if st == lib.POE_OK else 0)
        if st == lib.POE_OK:
            st = lib.poe_trajectory_variables(tr, ffi.from_buffer(_DOUBLES, P),
                                              ffi.from_buffer(_DOUBLES, x))
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: the variables of control points")
        return x

    def dense_violation(self, x: Array, rate: float) -> Dict[str, float]:
        """The largest violation of each limit kind along the motion of x on
        a grid of `rate` Hz (poe_opt_dense_violation): relative to the
        limit, or in m or rad for a Cartesian bound; a kind of one entry
        of several (a [[cartesian]] entry) is named "kind N", N its
        number in the file (from 1)."""
        room = 64
        out = ffi.new("poe_opt_dense[]", room)
        st = ffi.new("poe_status *")
        count = lib.poe_opt_dense_violation(self.pb, ffi.from_buffer(_DOUBLES, x), rate, out,
                                            room, st)
        if st[0] != lib.POE_OK:
            raise_status(st[0], f"{self.source}: the dense check of the limits")
        table: Dict[str, float] = {}
        for e in out[0:min(count, room)]:
            label = ffi.string(e.label).decode()
            table[label if e.item < 0 else f"{label} {e.item + 1}"] = float(e.violation)
        return table

    def _nlp(self) -> Any:
        """A poe_nlp of the problem (the caller destroys it)."""
        st, why = ffi.new("poe_status *"), ffi.new("char **")
        nlp = lib.poe_nlp_create(self.pb, st, ffi.cast("const char **", why))
        if nlp == ffi.NULL:
            raise ProblemError(f"{self.source}: {ffi.string(why[0]).decode()}")
        return nlp

    def rows(self, x: Array) -> List[Row]:
        """The constraint rows of the NLP at the variables x (empty where
        they cannot be evaluated at x)."""
        nlp = self._nlp()
        try:
            nx, ng = lib.poe_nlp_num_variables(nlp), lib.poe_nlp_num_constraints(nlp)
            g, gl, gu, xl, xu = (np.zeros(k) for k in (ng, ng, ng, nx, nx))
            buf = lambda a: ffi.from_buffer(_DOUBLES, a)  # noqa: E731
            if lib.poe_nlp_bounds(nlp, buf(xl), buf(xu), buf(gl), buf(gu)) != lib.POE_OK or \
                    lib.poe_nlp_constraints(nlp, buf(np.ascontiguousarray(x)), buf(g)) != \
                    lib.POE_OK:
                return []
            term, joint, entry = ffi.new("char **"), ffi.new("int *"), ffi.new("int *")
            s = ffi.new("double *")
            out = []
            for r in range(ng):
                _check(lib.poe_nlp_row_info(nlp, r, ffi.cast("const char **", term), joint,
                                            entry, s), "poe_nlp_row_info")
                name = ffi.string(term[0]).decode()
                kind = ROW_KINDS.get(name, name)
                j = joint[0]
                if kind == "cartesian":
                    kind, j = _CARTESIAN_COMPONENTS[j]
                elif j >= 0:
                    j = self.tree.planned[j]
                out.append(Row(kind, j, entry[0], float(s[0]), float(g[r]), float(gl[r]),
                               float(gu[r])))
            return out
        finally:
            lib.poe_nlp_destroy(nlp)

    @staticmethod
    def _start(nlp: Any) -> Array:
        x = np.zeros(lib.poe_nlp_num_variables(nlp))
        lib.poe_nlp_initial(nlp, ffi.from_buffer(_DOUBLES, x))
        return x

    def initial(self) -> Array:
        """The variables the optimizer starts from."""
        nlp = self._nlp()
        try:
            return self._start(nlp)
        finally:
            lib.poe_nlp_destroy(nlp)

    def initial_effort(self) -> float:
        """The effort J at the initial guess."""
        nlp = self._nlp()
        J = ffi.new("double *")
        try:
            code = lib.poe_nlp_effort(nlp, ffi.from_buffer(_DOUBLES, self._start(nlp)), J)
        finally:
            lib.poe_nlp_destroy(nlp)
        if code != lib.POE_OK:
            raise_status(code, f"{self.source}: the effort of the initial guess")
        return float(J[0])

    # ------------------------------------------------------------ the motion

    def decode(self, x: Array) -> Tuple[Array, float, float]:
        """The control points of the planned joints (m, model.nq), duration
        and payload mass of x."""
        P = np.zeros((self.pb.trajectory.control_points, self.tree.n))
        T, mass = ffi.new("double *"), ffi.new("double *")
        lib.poe_opt_decode(self.pb, ffi.from_buffer(_DOUBLES, x), ffi.from_buffer(_DOUBLES, P),
                           T, mass)
        return self.tree.pick(P), float(T[0]), float(mass[0])

    def flight_samples(self, x: Array) -> Tuple[Array, ...]:
        """The integrated motion of x at its integration grid: t, q, qd, qdd,
        tau (poe_opt_flight_samples)."""
        rows, n = self.pb.integrated.steps + 1, self.model.nq
        t, out = np.empty(rows), [np.empty((rows, n)) for _ in range(4)]
        count = ffi.new("int *")
        st = lib.poe_opt_flight_samples(self.pb, ffi.from_buffer(_DOUBLES, x), rows, count,
                                        ffi.from_buffer(_DOUBLES, t),
                                        *[ffi.from_buffer(_DOUBLES, a) for a in out])
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: integrating the passive joints")
        return (t, *out)

    def nlp_variables(self, P: Array, T: float, mass: float) -> Array:
        """The optimizer's variables of control points P, duration T and
        payload mass: the trajectory's, then T and the mass where free."""
        pb = self.pb
        x = list(self.variables(P))
        if pb.trajectory.duration_min < pb.trajectory.duration_max:
            x.append(T)
        if pb.payload.link >= 0:
            x.append(mass)
        return np.array(x)

    def warm_start(self, x: Array) -> None:
        """Starts the next solve from x (a solution of this problem or one
        with other loop row times): its trajectory variables, duration and
        payload mass become the initial guess."""
        pb = self.pb
        P, T, mass = self.decode(x)
        trajectory = [float(v) for v in self.variables(P)]
        keep = ffi.new("double[]", trajectory)
        self._keep.append(keep)
        pb.trajectory.initial = keep
        for i, (q0, q1) in enumerate(zip(self.tree.positions(P[0]), self.tree.positions(P[-1]))):
            if pb.trajectory.free_start:
                pb.trajectory.q_start[i] = q0
            if pb.trajectory.free_end:
                pb.trajectory.q_end[i] = q1
        pb.trajectory.duration = T
        if pb.payload.link >= 0:
            pb.payload.mass = min(max(mass, pb.payload.min), pb.payload.max)

    def torques(self, x: Array, q: Array, qd: Array, qdd: Array) -> Tuple[Array, Array]:
        """The problem's torque model at the states (N, n), the payload mass
        of x: tau (N, n) and the loops' cut wrenches (N, loops, 6), (n, f)
        per loop (poe_opt_torques)."""
        tree = self.tree
        N = q.shape[0]
        tau, w = np.empty((N, tree.n)), np.empty((N, self.pb.loops.count, 6))
        q, qd, qdd = (np.ascontiguousarray(a, dtype=np.float64) for a in
                      (tree.positions(q), tree.velocities(qd), tree.velocities(qdd)))
        st = lib.poe_opt_torques(self.pb, ffi.from_buffer(_DOUBLES, x), N,
                                 *[ffi.from_buffer(_DOUBLES, a) for a in (q, qd, qdd, tau, w)])
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: the torques of the loops' model")
        return tree.pick(tau), w

    def loaded_model(self, mass: float) -> Model:
        """The model with the payload of `mass` [kg] on its link (the model
        itself when there is none)."""
        pb = self.pb
        if pb.payload.link < 0 or mass == 0:
            return self.model
        model = self.model.copy()
        st = lib.poepy_add_payload(model._mu, model._m, pb.payload.link,
                                   ffi.addressof(pb.payload, "unit"), mass)
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: a payload of {mass:g} kg")
        return model

    def add_drive_torque(self, qd: Array, qdd: Array, tau: Array) -> None:
        """tau += the drive terms at (qd, qdd), shapes (n,) or (N, n)
        (poe/actuator.h: armature, viscous and smoothed Coulomb friction);
        nothing without drives."""
        if not self.pb.drives.enabled:
            return
        n = self.model.nq
        qd, qdd = np.ascontiguousarray(qd, dtype=np.float64), \
            np.ascontiguousarray(qdd, dtype=np.float64)
        st = lib.poepy_drive_torque(self._actuators, n, tau.size // n,
                                    ffi.from_buffer(_DOUBLES, qd), ffi.from_buffer(_DOUBLES, qdd),
                                    ffi.from_buffer(_DOUBLES, tau))
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: the drive terms")


if HAVE_OPTIMIZER:
    @ffi.def_extern()
    def poepy_progress(user: Any, it: int, cost: float, violation: float) -> int:
        """Ipopt's iteration callback, forwarded to CProblem.solve's closure."""
        try:
            return 1 if ffi.from_handle(user)(it, cost, violation) else 0
        except Exception:  # an exception cannot cross C: stop the solve
            return 0
