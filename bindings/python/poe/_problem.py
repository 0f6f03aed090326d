"""poe.Problem and poe.Result: optimal motions from TOML problem files,
solved by the C optimizer (libpoe/opt, Ipopt). docs/problems.md has the
file format; this module maps it onto poe_opt_problem."""
from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._errors import raise_status
from ._model import Model, _rpy_matrix, _set_transform
from ._poe_cffi import ffi, lib
from ._spline import BSpline

__all__ = ["Problem", "Result", "ProblemError"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
_DOUBLES = ffi.typeof("double[]")
HAVE_OPTIMIZER = hasattr(lib, "poe_opt_solve")
# [solver] hessian: the POE_HESSIAN_ values of poe/opt.h
_HESSIANS = {"auto": 0, "limited-memory": 1, "gauss-newton": 2, "newton": 3}

# Every key a problem file may hold, by table: anything else is a typo.
_SCHEMA: Dict[str, Tuple[str, ...]] = {
    "model": ("urdf", "gravity", "passive"),
    "trajectory": ("degree", "control_points", "duration", "duration_bounds", "free_start",
                   "free_end", "locked", "rest_start", "rest_end", "passive",
                   "integration_step"),
    "start": ("q", "qd"),
    "goal": ("q", "qd"),
    "cost": ("effort", "weights", "terminal_weight", "terminal_target", "payload", "passive"),
    "limits": ("position", "velocity", "torque", "check_points"),
    "payload": ("link", "mass", "bounds", "shape", "size", "offset"),
    "drives": ("armature", "viscous", "coulomb", "coulomb_speed"),
    "cartesian": ("link", "point", "position", "rpy", "axes", "rotation_axes", "at"),
    "initial": ("control_points", "primitives", "weights"),
    "closed_chain": ("arm_a", "arm_b", "object", "grasp_b", "hand_b", "elbow_a", "elbow_b",
                     "start", "goal", "elbow_margin", "internal_wrench"),
    "solver": ("tol", "max_iter", "max_time", "print_level", "gradient", "quadrature_points",
               "derivative_test", "lbfgs_history", "hessian", "ipopt"),
}


class ProblemError(ValueError):
    """A problem file poe cannot use; the message names the key and why."""


@dataclass
class Result:
    """A solved problem: the motion sampled uniformly over [0, T] and what
    the solver reports.

    t (N,) [s]; q, qd, qdd (N, n) [rad, rad/s, rad/s^2 or m, m/s, m/s^2];
    tau (N, n) the joint torques [N m or N] the drives must give (rigid
    body plus armature and friction when the problem has drives); the B-spline
    control points (m, n), duration [s] and payload [kg] of the solution;
    cost and initial_cost (the full objective), effort and initial_effort
    (J alone); status (Ipopt's return status, named), iterations,
    solve_time [s], violation (max constraint violation); history: the
    (iteration, cost, violation) of every iteration; hessian: the one Ipopt
    used, "newton", "gauss-newton" or "limited-memory" ([solver] hessian).

    With a [closed_chain], control_points (m, 3) and spline() are the
    object's path (x, z, angle about y), and wrench (N, 3) is the internal
    wrench arm B applies to the object (force x, force z [N], moment about y
    [N m], in the base frame); it is empty otherwise."""

    t: Array
    q: Array
    qd: Array
    qdd: Array
    tau: Array
    joint_names: Tuple[str, ...]
    control_points: Array
    degree: int
    duration: float
    payload: float
    cost: float
    initial_cost: float
    effort: float
    initial_effort: float
    status: str
    status_code: int
    iterations: int
    solve_time: float
    violation: float
    history: Array = field(default_factory=lambda: np.zeros((0, 3)))
    problem: str = ""
    wrench: Array = field(default_factory=lambda: np.zeros((0, 3)))
    hessian: str = ""

    @property
    def success(self) -> bool:
        """True if Ipopt converged (Solve_Succeeded or Solved_To_Acceptable_Level)."""
        return self.status_code in (0, 1)

    def spline(self) -> BSpline:
        """The solution as a BSpline (over [0, duration])."""
        return BSpline(self.degree, self.control_points, self.duration)

    def save(self, path: PathLike) -> None:
        """Writes the result to an .npz file (numpy arrays; strings as 0-d
        arrays)."""
        np.savez(path, t=self.t, q=self.q, qd=self.qd, qdd=self.qdd, tau=self.tau,
                 joint_names=np.array(self.joint_names), control_points=self.control_points,
                 degree=self.degree, duration=self.duration, payload=self.payload,
                 cost=self.cost, initial_cost=self.initial_cost, effort=self.effort,
                 initial_effort=self.initial_effort, status=self.status,
                 status_code=self.status_code, iterations=self.iterations,
                 solve_time=self.solve_time, violation=self.violation, history=self.history,
                 problem=self.problem, wrench=self.wrench,
                 hessian=self.hessian)

    @classmethod
    def load(cls, path: PathLike) -> "Result":
        """A Result back from save()."""
        with np.load(path, allow_pickle=False) as z:
            get = {k: z[k] for k in z.files}
        scalar = lambda k, f: f(get[k][()])  # noqa: E731
        return cls(t=get["t"], q=get["q"], qd=get["qd"], qdd=get["qdd"], tau=get["tau"],
                   joint_names=tuple(str(s) for s in get["joint_names"]),
                   control_points=get["control_points"], degree=scalar("degree", int),
                   duration=scalar("duration", float), payload=scalar("payload", float),
                   cost=scalar("cost", float), initial_cost=scalar("initial_cost", float),
                   effort=scalar("effort", float), initial_effort=scalar("initial_effort", float),
                   status=scalar("status", str), status_code=scalar("status_code", int),
                   iterations=scalar("iterations", int), solve_time=scalar("solve_time", float),
                   violation=scalar("violation", float), history=get["history"],
                   problem=scalar("problem", str),
                   wrench=get.get("wrench", np.zeros((0, 3))),
                   hessian=scalar("hessian", str) if "hessian" in get else "")


def _box_unit_inertia(size: Sequence[float]) -> Array:
    """(Ixx, Ixy, Ixz, Iyy, Iyz, Izz) of a 1 kg solid box a x b x c about its centre."""
    a, b, c = (float(s) for s in size)
    return np.array([(b * b + c * c) / 12, 0, 0, (a * a + c * c) / 12, 0, (a * a + b * b) / 12])


@dataclass
class _Settings:
    """What is not in poe_opt_problem: solver options and the sampling."""
    options: Dict[str, Any]
    drives: Dict[str, Array]


class Problem:
    """An optimal-motion problem: minimize effort_weight * J + Phi(q(T)) -
    payload_weight * m_payload over B-spline joint paths (and the duration
    and payload mass when free), subject to joint, velocity, torque,
    passive-joint and Cartesian constraints (poe/opt.h; docs/problems.md).

    Build it with Problem.from_toml(path) (or from_dict); solve() runs
    Ipopt with exact gradients and returns a Result.
    """

    def __init__(self, model: Model, spec: Mapping[str, Any], source: str = "<dict>") -> None:
        self.model = model
        self.source = source
        self.spec = spec
        self._keep: List[Any] = []  # C buffers the problem points to
        self._pb = ffi.new("poe_opt_problem *") if HAVE_OPTIMIZER else None
        self._dmodel: Optional[Any] = None
        self.integrated = False  # passive joints integrated (set by _fill)
        self.initial_control_points: Optional[Array] = None  # of [initial] (set by _fill)
        self.closed = False  # a [closed_chain] (set by _fill)
        self._settings = self._fill(spec)

    # ------------------------------------------------------------ loading

    @classmethod
    def from_toml(cls, path: PathLike) -> "Problem":
        """The problem of a TOML file (docs/problems.md); paths in it are
        relative to the file."""
        path = Path(path)
        try:
            with open(path, "rb") as f:
                spec = tomllib.load(f)
        except OSError as e:
            raise ProblemError(f"{path}: cannot read it ({e.strerror})") from None
        except tomllib.TOMLDecodeError as e:
            raise ProblemError(f"{path}: not valid TOML: {e}") from None
        return cls.from_dict(spec, path.parent, str(path.resolve()))

    @classmethod
    def from_dict(cls, spec: Mapping[str, Any], base: PathLike = ".",
                  source: str = "<dict>") -> "Problem":
        """The problem of a dict shaped like the TOML file; [model] urdf is
        relative to `base`."""
        for table, value in spec.items():
            if table not in _SCHEMA:
                raise ProblemError(f"{source}: unknown table [{table}] (known: "
                                   f"{', '.join(_SCHEMA)})")
            items = value if isinstance(value, list) else [value]
            for item in items:
                if not isinstance(item, Mapping):
                    raise ProblemError(f"{source}: [{table}] must be a table")
                for key in item:
                    if key not in _SCHEMA[table]:
                        raise ProblemError(f"{source}: unknown key '{key}' in [{table}] "
                                           f"(known: {', '.join(_SCHEMA[table])})")
        try:
            urdf = spec["model"]["urdf"]
        except (KeyError, TypeError):
            raise ProblemError(f"{source}: [model] urdf is required") from None
        model = Model.from_urdf(Path(base) / urdf)
        init = spec.get("initial")
        if isinstance(init, Mapping) and isinstance(init.get("primitives"), str):
            spec = {**spec, "initial": {**init, "primitives": str(Path(base) /
                                                                  init["primitives"])}}
        if "gravity" in spec["model"]:
            model.gravity = spec["model"]["gravity"]
        return cls(model, spec, source)

    # ------------------------------------------------------------ mapping

    def _where(self, table: str, key: str) -> str:
        return f"{self.source}: [{table}] {key}"

    def _joints(self, table: str, key: str, value: Any, default: float) -> Array:
        """A per-joint value: a list in joint order, a table by joint name
        (unnamed joints get `default`), or one number for all."""
        n, names = self.model.nq, self.model.joint_names
        out = np.full(n, float(default))
        if isinstance(value, Mapping):
            for name, v in value.items():
                if name not in names:
                    raise ProblemError(f"{self._where(table, key)}: no joint named '{name}' "
                                       f"(joints: {', '.join(names)})")
                out[names.index(name)] = self._number(table, key, v)
        elif isinstance(value, (list, tuple)):
            if len(value) != n:
                raise ProblemError(f"{self._where(table, key)}: {len(value)} values, the model "
                                   f"has {n} joints ({', '.join(names)})")
            out[:] = [self._number(table, key, v) for v in value]
        else:
            out[:] = self._number(table, key, value)
        return out

    def _number(self, table: str, key: str, v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ProblemError(f"{self._where(table, key)}: {v!r} is not a finite number")
        return float(v)

    def _names(self, table: str, key: str, value: Any) -> List[int]:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ProblemError(f"{self._where(table, key)}: expected a list of joint names")
        out = []
        for name in value:
            if name not in self.model.joint_names:
                raise ProblemError(f"{self._where(table, key)}: no joint named '{name}' "
                                   f"(joints: {', '.join(self.model.joint_names)})")
            out.append(self.model.joint_names.index(name))
        return out

    def _fill(self, spec: Mapping[str, Any]) -> _Settings:
        g = lambda table, key, default: spec.get(table, {}).get(key, default)  # noqa: E731
        model, n = self.model, self.model.nq
        for i in self._names("model", "passive", g("model", "passive", [])):
            model._m.passive[i] = 1
        traj_deg = g("trajectory", "degree", 3)
        cps = g("trajectory", "control_points", 8)
        q0 = self._joints("start", "q", g("start", "q", 0.0), 0.0)
        q1 = self._joints("goal", "q", g("goal", "q", 0.0), 0.0)
        drives = {k: self._joints("drives", k, g("drives", k, 0.0), 0.0)
                  for k in ("armature", "viscous", "coulomb")}
        solver = spec.get("solver", {})
        gradient = solver.get("gradient", "exact")
        if gradient not in ("exact", "finite-difference"):
            raise ProblemError(f"{self._where('solver', 'gradient')}: {gradient!r}, expected "
                               "'exact' or 'finite-difference'")
        hessian = solver.get("hessian", "limited-memory")
        if hessian not in _HESSIANS:
            raise ProblemError(f"{self._where('solver', 'hessian')}: {hessian!r}, expected "
                               "'auto', 'newton', 'gauss-newton' or 'limited-memory'")
        options = {"tol": float(solver.get("tol", 1e-8)),
                   "max_iter": int(solver.get("max_iter", 3000)),
                   "max_cpu_time": float(solver.get("max_time", 600)),
                   "print_level": int(solver.get("print_level", 0)),
                   "finite_differences": int(gradient == "finite-difference"),
                   "derivative_test": int(bool(solver.get("derivative_test", False))),
                   "lbfgs_history": int(solver.get("lbfgs_history", 0)),
                   "hessian": _HESSIANS[hessian]}
        extra = solver.get("ipopt", {})
        if not isinstance(extra, Mapping):
            raise ProblemError(f"{self._where('solver', 'ipopt')}: expected a table of Ipopt "
                               "options")
        self._ipopt_text = ffi.new("char[]", "".join(
            f"{k} {str(v).lower() if isinstance(v, bool) else v}\n"
            for k, v in extra.items()).encode())
        settings = _Settings(options, drives)
        self.degree, self.control_points = int(traj_deg), int(cps)
        self.q_start, self.q_end = q0, q1
        if self._pb is None:
            return settings
        pb = self._pb
        st = lib.poe_opt_problem_defaults(pb, model._m)
        if st != lib.POE_OK:  # pragma: no cover
            raise_status(st, "poe_opt_problem_defaults")
        pb.trajectory.degree, pb.trajectory.control_points = self.degree, self.control_points
        pb.trajectory.free_start = int(bool(g("trajectory", "free_start", False)))
        pb.trajectory.free_end = int(bool(g("trajectory", "free_end", False)))
        for j in range(n):
            pb.trajectory.q_start[j], pb.trajectory.q_end[j] = q0[j], q1[j]
        for i in self._names("trajectory", "locked", g("trajectory", "locked", [])):
            pb.trajectory.locked[i] = 1
        mode = g("trajectory", "passive", "integrate")
        if mode not in ("integrate", "constrain"):
            raise ProblemError(f"{self._where('trajectory', 'passive')}: {mode!r}, expected "
                               "'integrate' or 'constrain'")
        self.integrated = mode == "integrate" and any(self.passive)
        pb.path = lib.POE_PATH_INTEGRATED if self.integrated else lib.POE_PATH_SPLINES
        if self.integrated:
            step = self._number("trajectory", "integration_step",
                                g("trajectory", "integration_step", 0.005))
            if step <= 0:
                raise ProblemError(f"{self._where('trajectory', 'integration_step')}: must be "
                                   "positive")
            pb.integrated.steps = max(1, int(math.ceil(
                self._number("trajectory", "duration", g("trajectory", "duration", 1.0)) / step
                - 1e-9)))
        pb.trajectory.rest_start = int(bool(g("trajectory", "rest_start", True)))
        pb.trajectory.rest_end = int(bool(g("trajectory", "rest_end", True)))
        tr = pb.trajectory
        for table, given, value in (("start", tr.start_velocity_set, tr.start_velocity),
                                    ("goal", tr.end_velocity_set, tr.end_velocity)):
            qd = spec.get(table, {}).get("qd")
            if qd is None:
                continue
            names = list(qd) if isinstance(qd, Mapping) else list(model.joint_names)
            v = self._joints(table, "qd", qd, 0.0)
            for name in names:
                j = model.joint_names.index(name)
                given[j], value[j] = 1, v[j]
        T = self._number("trajectory", "duration", g("trajectory", "duration", 1.0))
        pb.trajectory.duration = pb.trajectory.duration_min = pb.trajectory.duration_max = T
        bounds = g("trajectory", "duration_bounds", None)
        if bounds is not None:
            if not isinstance(bounds, list) or len(bounds) != 2:
                raise ProblemError(f"{self._where('trajectory', 'duration_bounds')}: expected "
                                   "[min, max]")
            tr.duration_min, tr.duration_max = (self._number("trajectory", "duration_bounds", b)
                                                for b in bounds)
        pb.cost.effort = self._number("cost", "effort", g("cost", "effort", 1.0))
        pb.cost.passive = self._number("cost", "passive", g("cost", "passive", 0.0))
        w = self._joints("cost", "weights", g("cost", "weights", 1.0), 1.0)
        tw = self._joints("cost", "terminal_weight", g("cost", "terminal_weight", 0.0), 0.0)
        tt = self._joints("cost", "terminal_target", g("cost", "terminal_target", list(q1)), 0.0)
        for j in range(n):
            pb.cost.weights[j], pb.cost.terminal_weight[j] = w[j], tw[j]
            pb.cost.terminal_target[j] = tt[j]
        pb.cost.quadrature_points = int(solver.get("quadrature_points", 8))
        pb.limits.position = int(bool(g("limits", "position", True)))
        pb.limits.velocity = int(bool(g("limits", "velocity", False)))
        pb.limits.torque = int(bool(g("limits", "torque", False)))
        pb.limits.check_points = int(g("limits", "check_points", 50))
        self._fill_payload(spec.get("payload"))
        pb.cost.payload = self._number("cost", "payload", g("cost", "payload", 0.0))
        if "drives" in spec:
            pb.drives.enabled = 1
            for j in range(n):
                pb.drives.armature[j] = drives["armature"][j]
                pb.drives.viscous[j] = drives["viscous"][j]
                pb.drives.coulomb[j] = drives["coulomb"][j]
            pb.drives.coulomb_speed = self._number("drives", "coulomb_speed",
                                          g("drives", "coulomb_speed", 0.05))
        self._fill_cartesian(spec.get("cartesian", []))
        if "closed_chain" in spec:
            self._fill_closed(spec["closed_chain"])
        if "initial" in spec:
            self._fill_initial(spec["initial"])
        why = ffi.new("char **")
        st = lib.poe_opt_check(pb, ffi.cast("const char **", why))
        if st != lib.POE_OK:
            raise ProblemError(f"{self.source}: {ffi.string(why[0]).decode()} "
                               f"(poe_status {st})")
        return settings

    def _fill_payload(self, p: Optional[Mapping[str, Any]]) -> None:
        pb = self._pb
        if p is None:
            return
        if "link" not in p:
            raise ProblemError(f"{self._where('payload', 'link')}: required")
        link, offset = self._link("payload", p["link"])
        if link < 0:
            raise ProblemError(f"{self._where('payload', 'link')}: '{p['link']}' is fixed to "
                               "the base: a payload there moves nothing")
        shape = p.get("shape", "point")
        if shape == "point":
            Ic = np.zeros(6)
        elif shape in ("plate", "box"):
            size = p.get("size")
            if not isinstance(size, list) or len(size) != 3:
                raise ProblemError(f"{self._where('payload', 'size')}: a {shape} needs "
                                   "[a, b, c] in m")
            Ic = _box_unit_inertia([self._number("payload", "size", s) for s in size])
        else:
            raise ProblemError(f"{self._where('payload', 'shape')}: {shape!r}, expected "
                               "'point', 'plate' or 'box'")
        off = p.get("offset", [0.0, 0.0, 0.0])
        # the payload's centre in the carrying link's frame: offset o within
        # the URDF link's frame F, F itself at (R_F, p_F) on the link
        com = ffi.new("poe_transform *")
        for i in range(3):
            for j in range(3):
                com.R[i][j] = offset.R[i][j]
            com.p[i] = offset.p[i] + sum(offset.R[i][j] * float(off[j]) for j in range(3))
        st = lib.poe_inertia_from_com(1.0, com, ffi.new("double[6]", list(Ic)),
                                      ffi.addressof(pb.payload, "unit"))
        if st != lib.POE_OK:
            raise_status(st, self._where("payload", "shape"))
        pb.payload.link = link
        pb.payload.mass = self._number("payload", "mass", p.get("mass", 0.0))
        lo, hi = p.get("bounds", [pb.payload.mass, pb.payload.mass])
        pb.payload.min = self._number("payload", "bounds", lo)
        pb.payload.max = self._number("payload", "bounds", hi)

    def _fill_cartesian(self, items: Any) -> None:
        pb = self._pb
        if isinstance(items, Mapping):
            items = [items]
        if len(items) > lib.POE_MAX_CARTESIAN:
            raise ProblemError(f"{self.source}: more than {lib.POE_MAX_CARTESIAN} [[cartesian]]")
        for c, item in enumerate(items):
            k = pb.cartesian[c]
            if "link" not in item or "position" not in item:
                raise ProblemError(f"{self.source}: [[cartesian]] {c + 1} needs link and "
                                   "position")
            link, offset = self._link("cartesian", item["link"])
            if link < 0:
                raise ProblemError(f"{self._where('cartesian', 'link')}: '{item['link']}' is "
                                   "fixed to the base")
            point = np.array([float(v) for v in item.get("point", [0, 0, 0])])
            R_off = np.array([[offset.R[i][j] for j in range(3)] for i in range(3)])
            p_off = np.array([offset.p[i] for i in range(3)])
            p_link = R_off @ point + p_off
            k.link = link
            for i in range(3):
                k.point[i] = float(p_link[i])
            pos = [self._number("cartesian", "position", v) for v in item["position"]]
            R_t = np.eye(3)
            k.position_axes = self._axes(item.get("axes", "xyz"), "axes")
            if "rpy" in item:  # the URDF frame's axes: the link's are R_t R_off^T
                k.rotation_axes = self._axes(item.get("rotation_axes", "xyz"), "rotation_axes")
                R_t = _rpy_matrix([self._number("cartesian", "rpy", v) for v in item["rpy"]])
                R_t = R_t @ R_off.T
            elif "rotation_axes" in item:
                raise ProblemError(f"{self._where('cartesian', 'rotation_axes')}: needs rpy")
            _set_transform(ffi.addressof(k, "target"), pos, [0, 0, 0])
            for i in range(3):
                for j in range(3):
                    k.target.R[i][j] = float(R_t[i, j])
            at = item.get("at", "start")
            if at not in ("start", "end"):
                raise ProblemError(f"{self._where('cartesian', 'at')}: {at!r}, expected "
                                   "'start' or 'end'")
            k.at_end = int(at == "end")
        pb.ncartesian = len(items)

    def _fill_closed(self, c: Mapping[str, Any]) -> None:
        """[closed_chain]: two planar 3R arms holding one object (docs/closed_chains.md)."""
        k = self._pb.closed
        where = lambda key: self._where("closed_chain", key)  # noqa: E731
        for key in ("arm_a", "arm_b", "object", "grasp_b", "hand_b", "start", "goal"):
            if key not in c:
                raise ProblemError(f"{where(key)}: required")
        arms = {}
        for key in ("arm_a", "arm_b"):
            joints = self._names("closed_chain", key, c[key])
            if len(joints) != 3:
                raise ProblemError(f"{where(key)}: {len(joints)} joints, expected 3 (shoulder, "
                                   "elbow, wrist)")
            arms[key] = joints
            for i, j in enumerate(joints):
                getattr(k, key)[i] = j

        def frame(key: str, carrier: int) -> Array:
            """URDF link c[key] as a 4x4 in the frame of joint `carrier`'s link."""
            link, T = self._link("closed_chain", c[key])
            if link != carrier:
                raise ProblemError(f"{where(key)}: '{c[key]}' is not fixed to the link of "
                                   f"joint '{self.model.joint_names[carrier]}'")
            H = np.eye(4)
            H[:3, :3] = [[T.R[i][j] for j in range(3)] for i in range(3)]
            H[:3, 3] = [T.p[i] for i in range(3)]
            return H

        def store(T: Any, H: Array) -> None:
            for i in range(3):
                for j in range(3):
                    T.R[i][j] = float(H[i, j])
                T.p[i] = float(H[i, 3])

        obj = frame("object", arms["arm_a"][2])
        store(k.object, obj)
        store(k.grasp_b, np.linalg.solve(obj, frame("grasp_b", arms["arm_a"][2])))
        store(k.end_b, frame("hand_b", arms["arm_b"][2]))
        for key in ("elbow_a", "elbow_b"):
            v = c.get(key, 1)
            if v not in (1, -1) or isinstance(v, bool):
                raise ProblemError(f"{where(key)}: {v!r}, expected 1 or -1")
            setattr(k, key, int(v))
        for key in ("start", "goal"):
            pose = c[key]
            if not isinstance(pose, list) or len(pose) != 3:
                raise ProblemError(f"{where(key)}: expected [x, z, angle]")
            for i, v in enumerate(pose):
                getattr(k, key)[i] = self._number("closed_chain", key, v)
        k.elbow_margin = self._number("closed_chain", "elbow_margin", c.get("elbow_margin", 0.1))
        if not 0 < k.elbow_margin < math.pi / 2:
            raise ProblemError(f"{where('elbow_margin')}: must be in (0, pi/2) rad")
        wrench = c.get("internal_wrench", "best")
        if wrench not in ("best", "none"):
            raise ProblemError(f"{where('internal_wrench')}: {wrench!r}, expected 'best' or "
                               "'none'")
        k.no_wrench = int(wrench == "none")
        self._pb.path = lib.POE_PATH_CLOSED_CHAIN
        self.closed = True

    def _link(self, table: str, name: Any) -> Tuple[int, Any]:
        """The carrying link and the offset of URDF link `name`."""
        try:
            return self.model._frame(name)
        except KeyError as e:
            raise ProblemError(f"{self._where(table, 'link')}: {e.args[0]}") from None

    def _axes(self, text: Any, key: str) -> int:
        """'xz' -> the bit mask 0b101."""
        if not isinstance(text, str) or not text or any(c not in "xyz" for c in text):
            raise ProblemError(f"{self._where('cartesian', key)}: {text!r}, expected letters "
                               "of 'xyz'")
        return sum(1 << "xyz".index(c) for c in set(text))

    def _fill_initial(self, init: Mapping[str, Any]) -> None:
        """[initial] control_points (m, n), or the blend of [initial]
        primitives (poe.primitives): the trajectory variables they give."""
        pb, n, m = self._pb, self.model.nq, self.control_points
        if "primitives" in init:
            if "control_points" in init:
                raise ProblemError(f"{self._where('initial', 'primitives')}: give "
                                   "control_points or primitives, not both")
            from .primitives import initial_control_points
            try:
                P = initial_control_points(self, init)
            except ValueError as e:
                raise ProblemError(str(e)) from None
        elif "weights" in init:
            raise ProblemError(f"{self._where('initial', 'weights')}: weights of what? "
                               "needs primitives")
        else:
            P = np.asarray(init.get("control_points"), dtype=np.float64)
        self.initial_control_points = P
        if P.shape != (m, n):
            raise ProblemError(f"{self._where('initial', 'control_points')}: shape {P.shape}, "
                               f"expected ({m}, {n}) (control_points x joints)")
        r = (self.degree + 1) // 2
        a, b = (r if pb.trajectory.rest_start else 1), (r if pb.trajectory.rest_end else 1)
        start, end = P[0], P[-1]
        if not (np.allclose(P[:a], start) and np.allclose(P[m - b:], end)):
            raise ProblemError(f"{self._where('initial', 'control_points')}: the first {a} and "
                               f"the last {b} rows must repeat (rest at an end at rest)")
        tr = pb.trajectory
        rows = ([start] if tr.free_start else []) + list(P[a:m - b]) + ([end] if tr.free_end
                                                                        else [])
        if not pb.trajectory.free_start and not np.allclose(start, self.q_start):
            raise ProblemError(f"{self._where('initial', 'control_points')}: the first row "
                               "differs from [start] q, which is fixed")
        if not pb.trajectory.free_end and not np.allclose(end, self.q_end):
            raise ProblemError(f"{self._where('initial', 'control_points')}: the last row "
                               "differs from [goal] q, which is fixed")
        if pb.trajectory.free_start:
            for j in range(n):
                pb.trajectory.q_start[j] = start[j]
        if pb.trajectory.free_end:
            for j in range(n):
                pb.trajectory.q_end[j] = end[j]
        x = ffi.new("double[]", [float(v) for row in rows for v in row])
        self._keep.append(x)
        pb.trajectory.initial = x

    # ------------------------------------------------------------ solving

    def solve(self, progress: Optional[Callable[[int, float, float], Optional[bool]]] = None,
              rate: float = 200.0) -> Result:
        """Solves the problem with Ipopt; `progress(iteration, cost,
        violation)` is called at every iteration (return False to stop).
        The motion is sampled at `rate` Hz (at least 200 samples)."""
        if self._pb is None:
            raise RuntimeError("poe was built without Ipopt: install coinor-libipopt-dev and "
                               "pkg-config, then reinstall the package")
        history: List[Tuple[int, float, float]] = []

        def on_iteration(it: int, cost: float, violation: float) -> bool:
            history.append((it, cost, violation))
            return progress is None or progress(it, cost, violation) is not False

        o = ffi.new("poe_opt_options *")
        lib.poe_opt_options_defaults(o)
        for k, v in self._settings.options.items():
            setattr(o, k, v)
        o.ipopt = self._ipopt_text
        handle = ffi.new_handle(on_iteration)
        o.progress = lib.poepy_progress
        o.user = handle
        nx = lib.poe_opt_num_variables(self._pb)
        x = np.zeros(nx)
        res = ffi.new("poe_opt_result *")
        why = ffi.new("char **")
        st = lib.poe_opt_solve(self._pb, o, ffi.from_buffer(_DOUBLES, x), res,
                               ffi.cast("const char **", why))
        if st != lib.POE_OK:
            raise ProblemError(f"{self.source}: {ffi.string(why[0]).decode()} (poe_status {st})")
        return self._result(x, res, np.array(history).reshape(-1, 3), rate)

    def initial_effort(self, internal_wrench: Optional[str] = None) -> float:
        """The effort J of the initial guess (without solving). For a closed
        chain, `internal_wrench` "best" or "none" overrides the problem's
        (the straight line with arm A carrying the object alone is the
        paper's starting point)."""
        if internal_wrench is not None and (not self.closed or
                                            internal_wrench not in ("best", "none")):
            raise ValueError("internal_wrench: 'best' or 'none', for a closed chain only")
        kept = self._pb.closed.no_wrench if self._pb is not None else 0
        if internal_wrench is not None:
            self._pb.closed.no_wrench = int(internal_wrench == "none")
        try:
            nlp, x = self._initial_point()
        finally:
            if self._pb is not None:
                self._pb.closed.no_wrench = kept
        J = ffi.new("double *")
        code = lib.poe_nlp_effort(nlp, ffi.from_buffer(_DOUBLES, x), J)
        lib.poe_nlp_destroy(nlp)
        if code != lib.POE_OK:
            raise_status(code, f"{self.source}: the effort of the initial guess")
        return float(J[0])

    def _result(self, x: Array, res: Any, history: Array, rate: float) -> Result:
        P, T, mass, t, q, qd, qdd, tau, wrench = self._samples(x, rate)
        return Result(t=t, q=q, qd=qd, qdd=qdd, tau=tau, joint_names=self.model.joint_names,
                      control_points=P, degree=self.degree, duration=T, payload=mass,
                      cost=res.cost, initial_cost=res.initial_cost, effort=res.effort,
                      initial_effort=res.initial_effort,
                      status=ffi.string(res.status_name).decode(), status_code=res.status,
                      iterations=res.iterations, solve_time=res.solve_time,
                      violation=res.violation, history=history, problem=self.source,
                      wrench=wrench,
                      hessian=next((k for k, v in _HESSIANS.items() if v == res.hessian), ""))

    def _samples(self, x: Array, rate: float) -> Tuple[Any, ...]:
        """The motion of the variables x: control points, T, payload mass, and
        t, q, qd, qdd, tau, wrench sampled at `rate` Hz (at least 200
        samples; the integration grid for integrated passive joints)."""
        m, n = self.control_points, self.model.nq
        P = np.zeros((m, 3 if self.closed else n))
        wrench = np.zeros((0, 3))
        Tp, mp = ffi.new("double *"), ffi.new("double *")
        lib.poe_opt_decode(self._pb, ffi.from_buffer(_DOUBLES, x), ffi.from_buffer(_DOUBLES, P),
                           Tp, mp)
        T, mass = float(Tp[0]), float(mp[0])
        if self.integrated:
            t, q, qd, qdd, tau = self._flight_samples(x)
        else:
            t = np.linspace(0.0, T, max(200, int(math.ceil(rate * T)) + 1))
            if self.closed:
                q, qd, qdd, tau, wrench = self._closed_samples(x, t)
            else:
                q, qd, qdd = BSpline(self.degree, P, T).sample(t)
                tau = self.torque(q, qd, qdd, mass)
        return P, T, mass, t, q, qd, qdd, tau, wrench

    def initial_samples(self, rate: float = 200.0) -> Dict[str, Any]:
        """The initial guess the optimizer starts from, sampled like a
        result: a dict with control_points, duration, payload, t, q, qd, qdd,
        tau and wrench (see Result)."""
        nlp, x = self._initial_point()
        lib.poe_nlp_destroy(nlp)
        keys = ("control_points", "duration", "payload", "t", "q", "qd", "qdd", "tau", "wrench")
        return dict(zip(keys, self._samples(x, rate)))

    def _initial_point(self) -> Tuple[Any, Array]:
        """A poe_nlp of the problem (the caller destroys it) and its initial
        guess."""
        if self._pb is None:
            raise RuntimeError("poe was built without Ipopt: install coinor-libipopt-dev and "
                               "pkg-config, then reinstall the package")
        st, why = ffi.new("poe_status *"), ffi.new("char **")
        nlp = lib.poe_nlp_create(self._pb, st, ffi.cast("const char **", why))
        if nlp == ffi.NULL:
            raise ProblemError(f"{self.source}: {ffi.string(why[0]).decode()} (poe_status "
                               f"{st[0]})")
        x = np.zeros(lib.poe_nlp_num_variables(nlp))
        lib.poe_nlp_initial(nlp, ffi.from_buffer(_DOUBLES, x))
        return nlp, x

    def _flight_samples(self, x: Array) -> Tuple[Array, ...]:
        """The integrated motion at the integration grid (poe_opt_flight_samples)."""
        rows, n = self._pb.integrated.steps + 1, self.model.nq
        t, out = np.empty(rows), [np.empty((rows, n)) for _ in range(4)]
        count = ffi.new("int *")
        st = lib.poe_opt_flight_samples(self._pb, ffi.from_buffer(_DOUBLES, x), rows, count,
                                        ffi.from_buffer(_DOUBLES, t),
                                        *[ffi.from_buffer(_DOUBLES, a) for a in out])
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: integrating the passive joints")
        return (t, *out)

    def _closed_samples(self, x: Array, t: Array) -> Tuple[Array, ...]:
        """The closed chain's motion at t (poe_opt_closed_samples): q, qd,
        qdd, tau (N, n) and the internal wrench (N, 3)."""
        N, n = t.size, self.model.nq
        out = [np.empty((N, n)) for _ in range(4)] + [np.empty((N, 3))]
        st = lib.poe_opt_closed_samples(self._pb, ffi.from_buffer(_DOUBLES, x), N,
                                        ffi.from_buffer(_DOUBLES, t),
                                        *[ffi.from_buffer(_DOUBLES, a) for a in out])
        if st != lib.POE_OK:
            raise_status(st, f"{self.source}: sampling the closed chain")
        return tuple(out)

    @property
    def passive(self) -> Tuple[bool, ...]:
        """Which joints are passive (unactuated)."""
        return tuple(bool(self.model._m.passive[j]) for j in range(self.model.nq))

    def loaded_model(self, payload: float = 0.0) -> Model:
        """The model with a payload of the given mass [kg] on its link (the
        model itself when there is none)."""
        pb = self._pb
        if pb is None or pb.payload.link < 0 or payload == 0:
            return self.model
        model = self.model.copy()
        G, U = model._m.G[pb.payload.link], pb.payload.unit
        G.m += payload * U.m
        for k in range(3):
            G.h[k] += payload * U.h[k]
        for k in range(6):
            G.I[k] += payload * U.I[k]
        return model

    def _drive_terms(self, qd: Array, qdd: Array) -> Array:
        """armature qdd + viscous qd + coulomb tanh(qd / eps), or 0."""
        pb = self._pb
        if pb is None or not pb.drives.enabled:
            return np.zeros_like(qd)
        d = self._settings.drives
        return d["armature"] * qdd + d["viscous"] * qd + \
            d["coulomb"] * np.tanh(qd / pb.drives.coulomb_speed)

    def torque(self, q: Array, qd: Array, qdd: Array, payload: float = 0.0) -> Array:
        """The drive torques of the problem along sampled states (N, n): RNEA
        with the payload of the given mass [kg] on its link, plus the drive
        terms (armature, viscous and smoothed Coulomb friction) if any."""
        return self.loaded_model(payload).inverse_dynamics(q, qd, qdd) + \
            self._drive_terms(qd, qdd)

    def simulate(self, result: Result, dt: float = 1e-3) -> Tuple[Array, Array, Array]:
        """Plays the planned torques back on the model: RK4 with step dt
        (shortened to divide T) from the planned initial state (q(0),
        qd(0)), the planned torques on the actuated joints and zero torque on
        the passive ones. Forward dynamics by ABA, or, with drives, by the
        mass matrix with the armature added and the friction moved to the
        torque side. Returns the step times t and the simulated q, qd.
        Not for closed chains (their loop needs constrained dynamics)."""
        if self.closed:
            raise ProblemError(f"{self.source}: a closed chain cannot be replayed open loop "
                               "(simulate and verify are for open chains)")
        model = self.loaded_model(result.payload)
        spline = result.spline()
        T = result.duration
        if self.integrated:
            # the plan is known at its grid: step a divisor of its spacing,
            # torques between samples by cubic Hermite interpolation
            sub = max(1, int(math.ceil((result.t[1] - result.t[0]) / dt - 1e-9)))
            steps = sub * (result.t.size - 1)
        else:
            steps = max(1, int(math.ceil(T / dt)))
        h = T / steps
        th = np.linspace(0.0, T, 2 * steps + 1)  # every half step
        if self.integrated:
            tau_plan = _hermite(result.t, result.tau, th)
            q, qd = result.q[0], result.qd[0]
        else:
            tau_plan = self.torque(*spline.sample(th), payload=result.payload)
            q, qd = spline.sample(0.0)[:2]
        tau_plan[:, np.array(self.passive, dtype=bool)] = 0.0
        pb = self._pb
        arm = self._settings.drives["armature"] if pb is not None and pb.drives.enabled else None

        def accel(q: Array, qd: Array, tau: Array) -> Array:
            if arm is None:
                return model.forward_dynamics(q, qd, tau)
            rhs = tau - model.inverse_dynamics(q, qd, np.zeros_like(q)) - \
                self._drive_terms(qd, np.zeros_like(q))
            return np.linalg.solve(model.mass_matrix(q) + np.diag(arm), rhs)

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
        if self.integrated:  # compare at the plan's grid
            pick = np.round(np.interp(result.t, t, np.arange(t.size))).astype(int)
            q, plan = q[pick], result.q
            t = result.t
        else:
            plan = result.spline().sample(t)[0]
        dev = np.abs(q - plan)
        return {"t": t, "q": q, "max_deviation": dev.max(axis=0), "final_deviation": dev[-1],
                "joint_names": self.model.joint_names}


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


if HAVE_OPTIMIZER:
    @ffi.def_extern()
    def poepy_progress(user: Any, it: int, cost: float, violation: float) -> int:
        """Ipopt's iteration callback, forwarded to Problem.solve's closure."""
        try:
            return 1 if ffi.from_handle(user)(it, cost, violation) else 0
        except Exception:  # an exception cannot cross C: stop the solve
            return 0
