"""poe.Model: a fixed-base robot model and the C core's algorithms on it."""
from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _urdf
from ._errors import ModelError, raise_status, status_string
from ._export import export_c
from ._geometry import set_transform
from ._loops import LoopDynamics
from ._poe_cffi import ffi, lib

__all__ = ["Model"]

F64 = np.dtype(np.float64)
_ND = np.ndarray
_DOUBLES = ffi.typeof("double[]")
_fb = ffi.from_buffer
Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

_FRAMES = {"world": lib.POE_FRAME_WORLD, "body": lib.POE_FRAME_BODY,
           "spatial": lib.POE_FRAME_SPATIAL}
_JOINT_TYPE = {"revolute": lib.POE_JOINT_REVOLUTE, "continuous": lib.POE_JOINT_REVOLUTE,
               "prismatic": lib.POE_JOINT_PRISMATIC, "fixed": lib.POE_JOINT_FIXED}


def _check_config() -> None:
    st = lib.poe_config_check(lib.POE_MAX_JOINTS, ffi.sizeof("poe_real"))
    if st != lib.POE_OK:  # pragma: no cover - a broken build
        raise ImportError(f"poe extension built inconsistently: {status_string(st)}")


_check_config()


def _new_lock() -> Any:
    """A C mutex for one Model (freed with it)."""
    lock = lib.poepy_lock_new()
    if lock == ffi.NULL:  # pragma: no cover
        raise MemoryError("poe: cannot initialize a mutex")
    return ffi.gc(lock, lib.poepy_lock_free)


def _array(x: Any, name: str) -> Array:
    """x as a float64 C-contiguous ndarray, without a copy: a Python
    sequence is converted, an ndarray of another dtype or layout is refused
    (converting it silently would hide a copy in every call)."""
    if not isinstance(x, np.ndarray):
        try:
            return np.asarray(x, dtype=F64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}: cannot be read as an array of floats ({e})") from None
    if x.dtype is not F64 and x.dtype != F64:
        raise ValueError(f"{name}: dtype {x.dtype}, expected float64 (convert it with "
                         f"np.asarray({name}, dtype=np.float64))")
    if not x.flags.c_contiguous:
        raise ValueError(f"{name}: array is not C-contiguous (strides {x.strides}); pass "
                         f"np.ascontiguousarray({name})")
    return x


class Model(LoopDynamics):
    """A fixed-base tree of rigid links (the C core's poe_model) and the
    scratch space (poe_data) its algorithms run in.

    Degrees of freedom are the URDF's revolute, continuous and prismatic
    joints, in `joint_names` order (depth-first from the root, in document
    order, so every joint comes after its parent). Positions are in rad or m
    (a continuous joint takes an angle), velocities in rad/s or m/s,
    accelerations in rad/s^2 or m/s^2, torques and forces in N m or N.
    Every state argument is an array of shape (n,), or (N, n) for N states
    at once (the loop then runs in C); n x n results are (n, n) or (N, n, n).
    Inputs are float64 and C-contiguous (Python sequences are converted).

    Threads may share a Model: its calls take the Model's lock (in C, with
    the GIL released), so they run one at a time; give each thread its own
    `copy()` to run them in parallel.

    >>> import numpy as np, poe
    >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
    >>> arm.nq, arm.joint_names, arm.link_names
    (2, ('shoulder', 'elbow'), ('base', 'upper_arm', 'forearm', 'tool'))
    >>> tau = arm.inverse_dynamics(np.zeros(2), np.zeros(2), np.zeros(2))
    >>> np.round(tau, 4)  # holding the arm horizontal against gravity
    array([-9.81  , -2.4525])
    """

    _m: Any
    _d: Any

    def __init__(self) -> None:
        raise TypeError("build a Model with Model.from_urdf(path) or Model.from_urdf_string(text)")

    # ---------------------------------------------------------------- loading

    @classmethod
    def from_urdf(cls, path: PathLike) -> "Model":
        """The model of the URDF file at `path` (see from_urdf_string).

        Raises ModelError if the file cannot be read or is not a URDF poe can
        use; the message names the file, the line and the problem.
        """
        source = os.fspath(path)
        try:
            with open(source, "rb") as f:
                text = f.read()
        except OSError as e:
            raise ModelError(f"cannot read URDF file {source}: {e.strerror or e}") from e
        return cls._from_robot(_urdf.parse(text, source))

    @classmethod
    def from_urdf_string(cls, text: Union[str, bytes], source: str = "<string>") -> "Model":
        """The model of a URDF document (`source` names it in messages).

        Fixed base (the root link is the base frame); revolute, continuous
        and prismatic joints are degrees of freedom; fixed joints merge their
        child into the parent link (inertia added, the link kept as a frame);
        visual and collision elements are ignored. Joint origin xyz/rpy
        (R = Rz(y) Ry(p) Rx(r)), any axis (normalized), the inertial origin
        xyz/rpy, mass and full inertia tensor, and limit lower/upper/velocity/
        effort are honoured; <dynamics damping friction> is kept as data
        (`damping`, `friction`). A missing limit is infinite, and a velocity
        or effort limit of 0 (URDF's "unspecified") too. Gravity starts as
        (0, 0, -9.81) m/s^2.

        Raises ModelError for bad XML, unknown links, cycles, several roots,
        unsupported joint types (floating, planar), negative or non-physical
        inertias, bad numbers, more than POE_MAX_JOINTS (64) joints.

        >>> import poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.upper, arm.effort_limit
        (array([3. , 2.5]), array([40., 20.]))
        """
        return cls._from_robot(_urdf.parse(text, source))

    @classmethod
    def _from_robot(cls, robot: _urdf.Robot) -> "Model":
        self = cls.__new__(cls)
        self._build(robot)
        return self

    def _build(self, robot: _urdf.Robot) -> None:
        src = robot.source
        dofs = [j for j in robot.joints if j.type in _urdf.DOF_TYPES]
        if not dofs:
            raise ModelError(f"{src}: the URDF has no revolute, continuous or prismatic joint")
        if len(dofs) > lib.POE_MAX_JOINTS:
            raise ModelError(f"{src}: {len(dofs)} joints, more than POE_MAX_JOINTS = "
                             f"{lib.POE_MAX_JOINTS} (rebuild the package with POE_MAX_JOINTS=N "
                             "in the environment of pip install)")
        if len(robot.links) > lib.POE_MAX_BODIES:
            raise ModelError(f"{src}: {len(robot.links)} links, more than POE_MAX_BODIES = "
                             f"{lib.POE_MAX_BODIES}")
        m = ffi.new("poe_model *")
        b = ffi.new("poe_builder *")
        st = lib.poe_builder_init(b, m, ffi.NULL)
        if st != lib.POE_OK:  # pragma: no cover
            raise_status(st, f"{src}: poe_builder_init", model_error=True)
        M = ffi.new("poe_transform *")
        G = ffi.new("poe_inertia *")
        axis = ffi.new("double[3]")
        body = ffi.new("int *")
        links = {link.name: link for link in robot.links}
        self._inertia(links[robot.root], G, src)  # checked, then ignored: the base is fixed
        body_of = {robot.root: 0}
        for joint in robot.joints:
            child = links[joint.child]
            where = f"{src}, line {joint.line}: joint '{joint.name}'"
            set_transform(M, joint.xyz, joint.rpy)
            for k in range(3):
                axis[k] = joint.axis[k]
            has_mass = self._inertia(child, G, src)
            st = lib.poe_builder_add(b, body_of[joint.parent], _JOINT_TYPE[joint.type], M, axis,
                                     G if has_mass else ffi.NULL, body)
            if st != lib.POE_OK:
                raise_status(st, f"{where}: cannot add it to the model", model_error=True)
            if joint.type != "fixed":
                st = lib.poe_builder_set_limits(b, body[0], joint.lower, joint.upper,
                                                joint.velocity, joint.effort)
                if st != lib.POE_OK:
                    raise_status(st, f"{where}: limits [{joint.lower:g}, {joint.upper:g}], "
                                     f"velocity {joint.velocity:g}, effort {joint.effort:g}",
                                 model_error=True)
            body_of[joint.child] = body[0]
        st = lib.poe_builder_finish(b)
        if st != lib.POE_OK:
            i = lib.poe_model_first_invalid_joint(m)
            where = f"joint '{dofs[i].name}'" if 0 <= i < len(dofs) else "the model"
            raise_status(st, f"{src}: {where} is invalid", model_error=True)

        frames: Dict[str, Tuple[int, Any]] = {}
        link = ffi.new("int *")
        for name, bi in body_of.items():
            T = ffi.new("poe_transform *")
            st = lib.poe_builder_frame(b, bi, link, T)
            if st != lib.POE_OK:  # pragma: no cover
                raise_status(st, f"{src}: frame of link '{name}'", model_error=True)
            frames[name] = (link[0], T)

        self._m = m
        self._d = ffi.new("poe_data *")
        self._mu = _new_lock()
        self._n = len(dofs)
        self._shape = (self._n,)
        self._name = robot.name
        self._source = src
        self._joint_names = tuple(j.name for j in dofs)
        self._joint_types = tuple(j.type for j in dofs)
        self._link_names = tuple(link.name for link in robot.links)
        self._frames = frames
        self._damping = self._readonly(np.array([j.damping for j in dofs]))
        self._friction = self._readonly(np.array([j.friction for j in dofs]))
        self._views()

    @staticmethod
    def _inertia(link: _urdf.Link, G: Any, src: str) -> bool:
        """Fills G from the link's <inertial> (False: massless, no inertial)."""
        ine = link.inertial
        if ine is None:
            return False
        com = ffi.new("poe_transform *")
        set_transform(com, ine.xyz, ine.rpy)
        Ic = ffi.new("double[6]", list(ine.inertia))
        st = lib.poe_inertia_from_com(ine.mass, com, Ic, G)
        if st != lib.POE_OK:
            ixx, ixy, ixz, iyy, iyz, izz = ine.inertia
            if st == lib.POE_ERR_INERTIA and ine.mass == 0:
                why = "a massless link must have a zero inertia tensor"
            elif st == lib.POE_ERR_INERTIA:
                why = "the inertia tensor is not positive semidefinite"
            elif st == lib.POE_ERR_TRIANGLE:
                why = ("its principal moments violate the triangle inequality (each must be at "
                       "most the sum of the other two), which no rigid body can have")
            else:
                why = status_string(st)
            raise ModelError(
                f"{src}, line {link.line}: link '{link.name}': non-physical inertia: {why} "
                f"(mass {ine.mass:g} kg; ixx {ixx:g}, ixy {ixy:g}, ixz {ixz:g}, iyy {iyy:g}, "
                f"iyz {iyz:g}, izz {izz:g} kg m^2; poe_status {st}: {status_string(st)})")
        return True

    @staticmethod
    def _readonly(a: Array) -> Array:
        a.flags.writeable = False
        return a

    def _views(self) -> None:
        """Read-only numpy views of the C model's arrays."""
        m, n = self._m, self._n

        def view(field: Any, count: int) -> Array:
            a: Array = np.frombuffer(ffi.buffer(field), dtype=F64, count=count)
            a.flags.writeable = False
            return a

        self._lower = view(m.lower, n)
        self._upper = view(m.upper, n)
        self._velocity = view(m.velocity, n)
        self._effort = view(m.effort, n)
        self._gravity = view(m.gravity, 3)

    def copy(self) -> "Model":
        """An independent copy (its own C model and scratch space), e.g. one
        per thread."""
        other = type(self).__new__(type(self))
        other.__dict__.update(self.__dict__)
        other._m = ffi.new("poe_model *", self._m[0])
        other._d = ffi.new("poe_data *")
        other._mu = _new_lock()
        other._views()
        return other

    def __repr__(self) -> str:
        return (f"<poe.Model '{self._name}' from {self._source}: {self._n} joints, "
                f"{len(self._link_names)} links>")

    # ------------------------------------------------------------- properties

    @property
    def nq(self) -> int:
        """Number of joints (degrees of freedom) n; q, qd, qdd, tau have n entries."""
        return self._n

    @property
    def name(self) -> str:
        """The URDF's robot name."""
        return self._name

    @property
    def joint_names(self) -> Tuple[str, ...]:
        """Names of the n joints, in DOF order."""
        return self._joint_names

    @property
    def joint_types(self) -> Tuple[str, ...]:
        """URDF type of each joint ("revolute", "continuous" or "prismatic")."""
        return self._joint_types

    @property
    def link_names(self) -> Tuple[str, ...]:
        """Every URDF link (root first, then depth-first), those attached by
        fixed joints included: the names frame_pose and jacobian accept."""
        return self._link_names

    @property
    def gravity(self) -> Array:
        """Gravity acceleration in the base frame [m/s^2], shape (3,);
        default (0, 0, -9.81). Settable (writes the C model); the array
        returned is a read-only view."""
        return self._gravity

    @gravity.setter
    def gravity(self, g: ArrayLike) -> None:
        a = _array(g, "gravity")
        if a.shape != (3,):
            raise ValueError(f"gravity: shape {a.shape}, expected (3,)")
        if not np.isfinite(a).all():
            raise ValueError(f"gravity: not finite: {a}")
        lib.poepy_set_gravity(self._mu, self._m, _fb(_DOUBLES, a))

    @property
    def lower(self) -> Array:
        """Lower position limits [rad or m], (n,); -inf where none."""
        return self._lower

    @property
    def upper(self) -> Array:
        """Upper position limits [rad or m], (n,); +inf where none."""
        return self._upper

    @property
    def velocity_limit(self) -> Array:
        """Speed limits [rad/s or m/s], (n,); inf where none."""
        return self._velocity

    @property
    def effort_limit(self) -> Array:
        """Torque or force limits [N m or N], (n,); inf where none."""
        return self._effort

    @property
    def damping(self) -> Array:
        """URDF <dynamics damping> [N m s/rad or N s/m], (n,): data only, not
        in inverse_dynamics."""
        return self._damping

    @property
    def friction(self) -> Array:
        """URDF <dynamics friction> [N m or N], (n,): data only, not in
        inverse_dynamics."""
        return self._friction

    # -------------------------------------------------------------- arguments
    #
    # The methods check their arguments in two steps: a fast test that each
    # is a float64 ndarray of shape (n,) (one state), then ffi.from_buffer,
    # which refuses non-contiguous arrays; anything else goes through
    # _states, which accepts (N, n) batches and Python sequences and raises
    # the ValueError that names the argument and the problem. Finiteness is
    # checked in C by the glue loop, which reports argument, row and column.

    def _state(self, x: Any, name: str, like: Optional[Array] = None) -> Array:
        """x checked as a state argument: (n,) or (N, n), same shape as `like`."""
        a = _array(x, name)
        shape = a.shape
        if like is not None:
            if shape != like.shape:
                raise ValueError(f"{name}: shape {shape} differs from the first argument's "
                                 f"{like.shape}")
        elif not (shape == (self._n,) or (len(shape) == 2 and shape[1] == self._n)):
            raise ValueError(f"{name}: shape {shape}, expected ({self._n},) or (N, {self._n}) "
                             f"for this {self._n}-joint model")
        return a

    def _states(self, *named: Tuple[str, Any]) -> Tuple[List[Array], int]:
        """Every (name, value) checked with _state against the first; returns
        the arrays and the number of states N (1 for a single state)."""
        arrays: List[Array] = []
        for name, x in named:
            arrays.append(self._state(x, name, arrays[0] if arrays else None))
        first = arrays[0]
        return arrays, (first.shape[0] if first.ndim == 2 else 1)

    def _buffer(self, x: Array, name: str) -> Any:
        try:
            return _fb(_DOUBLES, x)
        except ValueError:
            self._states((name, x))  # raises the named error
            raise

    def _q(self, q: Any) -> Tuple[Array, int, Any]:
        """The one-state-argument case: q checked, N, and q's C buffer."""
        if type(q) is _ND and q.dtype is F64 and q.shape == self._shape:
            rows = 1
        else:
            (q,), rows = self._states(("q", q))
        return q, rows, self._buffer(q, "q")

    def _fail(self, code: int, what: str, names: Sequence[str], batch: bool) -> None:
        """Raises the exception for a glue failure code (bindings/python/
        glue/poepy.h): status, non-finite argument, row and column."""
        st, arg, col, row = (code & 0xFF, ((code >> 8) & 0xFF) - 1, ((code >> 16) & 0xFFFF) - 1,
                             (code >> 32) - 1)
        if st == lib.POE_ERR_NONFINITE and arg >= 0:
            raise ValueError(f"{what}: {names[arg]}{f'[{row}]' if batch else ''}[{col}] is not "
                             f"finite (poe_status {st}: {status_string(st)})")
        at = f" at row {row}" if batch else ""
        if st == lib.POE_ERR_NONFINITE:
            raise ValueError(f"{what}: the result is not finite{at}, an overflow: are the inputs "
                             f"huge? (poe_status {st}: {status_string(st)})")
        if st == lib.POE_ERR_SINGULAR:
            massless = [self._joint_names[i] for i in range(self._n)
                        if self._subtree_massless(i)]
            hint = (f"; joints carrying no mass: {', '.join(massless)}" if massless else "")
            raise ModelError(f"{what}{at}: an articulated inertia about a joint axis is not "
                             f"positive{hint} (poe_status {st}: {status_string(st)})")
        raise_status(st, f"{what}{at}")

    def _subtree_massless(self, i: int) -> bool:
        m = self._m
        total = 0.0
        for j in range(i, self._n):
            k = j
            while k > i:
                k = m.parent[k]
            if k == i:
                total += m.G[j].m
        return total == 0.0

    # ------------------------------------------------------------- algorithms

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """Joint torques tau [N m or N] that produce the accelerations qdd
        [rad/s^2 or m/s^2] at positions q [rad or m] and velocities qd
        [rad/s or m/s] under `gravity`: tau = M(q) qdd + C(q, qd) qd + g(q)
        (recursive Newton-Euler, poe_rnea). Rigid-body torque only: URDF
        damping and friction are not added.

        q, qd, qdd: (n,) -> tau (n,); or (N, n) each -> (N, n), loop in C.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.inverse_dynamics([0.0, 0.0], [0.0, 0.0], [1.0, 0.0]).round(4)
        array([-9.1434, -2.2442])
        >>> arm.inverse_dynamics(np.zeros((5, 2)), np.zeros((5, 2)), np.zeros((5, 2))).shape
        (5, 2)
        """
        s = self._shape
        if (type(q) is _ND and type(qd) is _ND and type(qdd) is _ND and q.dtype is F64
                and qd.dtype is F64 and qdd.dtype is F64 and q.shape == s and qd.shape == s
                and qdd.shape == s):
            rows = 1
        else:
            (q, qd, qdd), rows = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        tau = np.empty(q.shape)
        try:
            bq, bqd, bqdd = _fb(_DOUBLES, q), _fb(_DOUBLES, qd), _fb(_DOUBLES, qdd)
        except ValueError:  # not C-contiguous
            self._states(("q", q), ("qd", qd), ("qdd", qdd))  # raises the named error
            raise
        code = lib.poepy_rnea(self._mu, self._m, self._d, rows, bq, bqd, bqdd, _fb(_DOUBLES, tau))
        if code:
            self._fail(code, "inverse_dynamics", ("q", "qd", "qdd"), q.ndim == 2)
        return tau

    def gravity_torque(self, q: ArrayLike) -> Array:
        """g(q) [N m or N]: the torques that hold the robot still at q
        against `gravity` (poe_gravity_torque). q (n,) -> (n,); (N, n) -> (N, n).

        >>> import poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.gravity_torque([0.0, 0.0]).round(4)
        array([-9.81  , -2.4525])
        """
        q, rows, bq = self._q(q)
        tau = np.empty(q.shape)
        code = lib.poepy_gravity_torque(self._mu, self._m, self._d, rows, bq, _fb(_DOUBLES, tau))
        if code:
            self._fail(code, "gravity_torque", ("q",), q.ndim == 2)
        return tau

    def inverse_dynamics_derivatives(self, q: ArrayLike, qd: ArrayLike,
                                     qdd: ArrayLike) -> Tuple[Array, Array, Array]:
        """The partial derivatives (dtau_dq, dtau_dqd, dtau_dqdd) of
        inverse_dynamics, exact (poe_rnea_derivatives); entry [i, j] is
        d tau_i / d x_j; dtau_dqdd is the mass matrix. Each (n, n), or
        (N, n, n) for (N, n) inputs.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> dq, dqd, M = arm.inverse_dynamics_derivatives(np.zeros(2), np.zeros(2), np.zeros(2))
        >>> np.allclose(M, arm.mass_matrix(np.zeros(2)))
        True
        """
        (q, qd, qdd), rows = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        shape = q.shape + (self._n,)
        dq, dqd, dqdd = np.empty(shape), np.empty(shape), np.empty(shape)
        b = [self._buffer(x, name) for x, name in ((q, "q"), (qd, "qd"), (qdd, "qdd"))]
        code = lib.poepy_rnea_derivatives(self._mu, self._m, self._d, rows, *b,
                                          _fb(_DOUBLES, dq), _fb(_DOUBLES, dqd),
                                          _fb(_DOUBLES, dqdd))
        if code:
            self._fail(code, "inverse_dynamics_derivatives", ("q", "qd", "qdd"), q.ndim == 2)
        return dq, dqd, dqdd

    def mass_matrix(self, q: ArrayLike) -> Array:
        """The joint-space mass matrix M(q) [kg m^2, kg m or kg], symmetric
        positive definite (composite rigid body algorithm, poe_crba).
        q (n,) -> (n, n); (N, n) -> (N, n, n).

        >>> import poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.mass_matrix([0.0, 0.0]).round(4)
        array([[0.6666, 0.2083],
               [0.2083, 0.0833]])
        """
        q, rows, bq = self._q(q)
        M = np.empty(q.shape + (self._n,))
        code = lib.poepy_crba(self._mu, self._m, self._d, rows, bq, _fb(_DOUBLES, M))
        if code:
            self._fail(code, "mass_matrix", ("q",), q.ndim == 2)
        return M

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array:
        """The accelerations qdd [rad/s^2 or m/s^2] that the torques tau
        [N m or N] produce at (q, qd): qdd = M^-1 (tau - C qd - g)
        (articulated body algorithm, poe_aba). (n,) -> (n,); (N, n) -> (N, n).
        Raises ModelError if the model has a joint that moves no mass.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> q, qd, qdd = np.array([0.3, -0.2]), np.array([1.0, 2.0]), np.array([0.5, -1.0])
        >>> tau = arm.inverse_dynamics(q, qd, qdd)
        >>> np.allclose(arm.forward_dynamics(q, qd, tau), qdd)
        True
        """
        s = self._shape
        if (type(q) is _ND and type(qd) is _ND and type(tau) is _ND and q.dtype is F64
                and qd.dtype is F64 and tau.dtype is F64 and q.shape == s and qd.shape == s
                and tau.shape == s):
            rows = 1
        else:
            (q, qd, tau), rows = self._states(("q", q), ("qd", qd), ("tau", tau))
        qdd = np.empty(q.shape)
        try:
            bq, bqd, btau = _fb(_DOUBLES, q), _fb(_DOUBLES, qd), _fb(_DOUBLES, tau)
        except ValueError:  # not C-contiguous
            self._states(("q", q), ("qd", qd), ("tau", tau))  # raises the named error
            raise
        code = lib.poepy_aba(self._mu, self._m, self._d, rows, bq, bqd, btau, _fb(_DOUBLES, qdd))
        if code:
            self._fail(code, "forward_dynamics", ("q", "qd", "tau"), q.ndim == 2)
        return qdd

    def _frame(self, link_name: str) -> Tuple[int, Any]:
        try:
            return self._frames[link_name]
        except (KeyError, TypeError):
            raise KeyError(f"no link named {link_name!r} in model '{self._name}' (links: "
                           f"{', '.join(self._link_names)})") from None

    def frame_pose(self, q: ArrayLike, link_name: str) -> Array:
        """Pose of URDF link `link_name`'s frame in the base (root link)
        frame at q: the 4x4 homogeneous matrix [R p; 0 0 0 1], p in m. Any
        URDF link, those attached by fixed joints included. q (n,) -> (4, 4);
        (N, n) -> (N, 4, 4). Unknown names raise KeyError.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.frame_pose([0.0, np.pi / 2], "tool")[:3, 3].round(6) + 0.0
        array([ 0.5,  0. , -0.5])
        """
        link, offset = self._frame(link_name)
        q, rows, bq = self._q(q)
        H = np.empty(q.shape[:-1] + (4, 4))
        code = lib.poepy_frame_pose(self._mu, self._m, self._d, rows, bq, link, offset,
                                    _fb(_DOUBLES, H))
        if code:
            self._fail(code, f"frame_pose of '{link_name}'", ("q",), q.ndim == 2)
        return H

    def jacobian(self, q: ArrayLike, link_name: str, point: Optional[ArrayLike] = None,
                 frame: str = "world") -> Array:
        """The Jacobian J (6, n) mapping qd to the twist (w, v) [rad/s, m/s]
        of a point fixed on URDF link `link_name`: `point` [m] in that link's
        frame (None: its origin). Rows are (w, v), angular first, in

        - "world": w and the velocity v of the point, both in base axes;
        - "body": the same twist in the link frame's axes (at the point);
        - "spatial": the twist in base coordinates, v the velocity of the
          body point at the base origin (the point is not used).

        Column j is zero unless joint j moves the link. q (n,) -> (6, n);
        (N, n) -> (N, 6, n). Unknown names raise KeyError.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.jacobian(np.zeros(2), "tool").round(6) + 0.0
        array([[ 0. ,  0. ],
               [ 1. ,  1. ],
               [ 0. ,  0. ],
               [ 0. ,  0. ],
               [ 0. ,  0. ],
               [-1. , -0.5]])
        """
        link, offset = self._frame(link_name)
        try:
            code = _FRAMES[frame]
        except (KeyError, TypeError):
            raise ValueError(f"jacobian: frame {frame!r}, expected one of "
                             f"{', '.join(map(repr, _FRAMES))}") from None
        q, rows, bq = self._q(q)
        pt = ffi.NULL
        if point is not None:
            p = _array(point, "point")
            if p.shape != (3,):
                raise ValueError(f"point: shape {p.shape}, expected (3,)")
            if not np.isfinite(p).all():
                raise ValueError(f"point: not finite: {p}")
            pt = _fb(_DOUBLES, p)
        J = np.empty(q.shape[:-1] + (6, self._n))
        err = lib.poepy_jacobian(self._mu, self._m, self._d, rows, bq, link, offset, pt, code,
                                 _fb(_DOUBLES, J))
        if err:
            self._fail(err, f"jacobian of '{link_name}'", ("q",), q.ndim == 2)
        return J

    # ----------------------------------------------------------- code export

    def export_c(self, name: str) -> str:
        """C99 source text defining the model as `static const poe_model
        <name>` (every value printed with %.17g, so a double build gets the
        very model this object holds), for a firmware build of the C core:
        #include it in the one source file that uses the model, and run
        poe_model_validate(&<name>) once at start-up. A comment header names
        the source URDF and lists the joints in DOF order with their limits.

        >>> import poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> print(arm.export_c("arm").splitlines()[0])
        /* arm: poe model of URDF robot 'two_link' (<string>), generated by poe export-c.
        """
        return export_c(self, name)
