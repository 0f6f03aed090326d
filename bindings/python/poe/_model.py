"""poe.Model: a fixed-base robot model and the C core's algorithms on it."""
from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _fastcall, _urdf
from ._args import as_states, link_wrenches, real_array
from ._cmodel import build
from ._errors import ModelError, raise_status, status_string
from ._export import export_c
from ._ik import IKResult, inverse_kinematics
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


def _check_config() -> None:
    st = lib.poe_config_check(lib.POE_MAX_JOINTS, ffi.sizeof("poe_real"))
    if st != lib.POE_OK:  # pragma: no cover - a broken build
        raise ImportError(f"poe extension built inconsistently: {status_string(st)}")


_check_config()


def _address(x: Any) -> int:
    return int(ffi.cast("uintptr_t", x))


# The fast path of one state (fastcall/fastcall.c): the glue's loops.
_fastcall.setup(np.empty, _address(ffi.addressof(lib, "poepy_rnea")),
                _address(ffi.addressof(lib, "poepy_aba")),
                _address(ffi.addressof(lib, "poepy_crba")))
_fast_rnea, _fast_aba, _fast_crba = _fastcall.rnea, _fastcall.aba, _fastcall.crba


def _new_lock() -> Any:
    """A C mutex for one Model (freed with it)."""
    lock = lib.poepy_lock_new()
    if lock == ffi.NULL:  # pragma: no cover
        raise MemoryError("poe: cannot initialize a mutex")
    return ffi.gc(lock, lib.poepy_lock_free)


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
    Inputs are real numbers of any dtype and memory layout (sequences too),
    converted once to float64 C-contiguous arrays (a float64 C-contiguous
    state goes to C as it is); a single state (n,) is broadcast against
    the (N, n) batches among the other arguments.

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

        An inertia tensor that no rigid body has (not positive semidefinite,
        or principal moments against the triangle inequality, or a tensor on
        a massless link; common on sensor links) is replaced by the nearest
        physical one, with a ModelWarning naming the link and the change
        (`regularized_inertias` lists them); the base link's inertia, and
        that of links fixed to it, is not used. A <mimic> joint follows its
        master, q = multiplier q_master + offset: the model's joints are the
        independent ones (`mimic_joints`).

        Raises ModelError for bad XML, unknown links, cycles, several roots,
        unsupported joint types (floating, planar), negative masses, bad
        numbers, more than POE_MAX_JOINTS (64) joints.

        >>> import poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.upper, arm.effort_limit
        (array([3. , 2.5]), array([40., 20.]))
        """
        return cls._from_robot(_urdf.parse(text, source))

    #: The subclass for URDFs with mimic joints (_coupled.py registers it).
    _coupled: Optional[type] = None

    def __init_subclass__(cls, coupled: bool = False, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if coupled:
            Model._coupled = cls

    @classmethod
    def _from_robot(cls, robot: _urdf.Robot) -> "Model":
        kind = Model._coupled if any(j.mimic for j in robot.joints) else cls
        assert kind is not None, "poe._coupled is imported by the package"
        self: Model = kind.__new__(kind)
        self._build(robot)
        return self

    def _build(self, robot: _urdf.Robot) -> None:
        c = build(robot)
        self._m = c.model
        self._d = ffi.new("poe_data *")
        self._mu = _new_lock()
        self._n = len(c.dofs)
        self._shape = (self._n,)
        self._bind()
        self._name = robot.name
        self._source = robot.source
        self._joint_names = tuple(j.name for j in c.dofs)
        self._joint_types = tuple(j.type for j in c.dofs)
        self._link_names = tuple(link.name for link in robot.links)
        self._frames = c.frames
        self._regularized = c.regularized
        self._damping = self._readonly(np.array([j.damping for j in c.dofs]))
        self._friction = self._readonly(np.array([j.friction for j in c.dofs]))
        self._values()

    @staticmethod
    def _readonly(a: Array) -> Array:
        a.flags.writeable = False
        return a

    def _values(self) -> None:
        """The limits and gravity as read-only copies of the C model's: a
        value read from the Model stays what it was."""
        m, n = self._m, self._n

        def value(field: Any, count: int) -> Array:
            return self._readonly(np.array(ffi.unpack(field, count), dtype=F64))

        self._lower = value(m.lower, n)
        self._upper = value(m.upper, n)
        self._velocity = value(m.velocity, n)
        self._effort = value(m.effort, n)
        self._gravity = value(m.gravity, 3)

    def copy(self) -> "Model":
        """An independent copy (its own C model and scratch space), e.g. one
        per thread."""
        other = type(self).__new__(type(self))
        other.__dict__.update(self.__dict__)
        other._m = ffi.new("poe_model *", self._m[0])
        other._d = ffi.new("poe_data *")
        other._mu = _new_lock()
        other._bind()
        return other

    def _bind(self) -> None:
        """The C objects for the fast path of one state (_fastcall)."""
        self._fast = _fastcall.bind(_address(self._mu), _address(self._m), _address(self._d),
                                    self._n)

    def __repr__(self) -> str:
        mimic = len(self.mimic_joints)
        return (f"<poe.Model '{self._name}' from {self._source}: {self.nq} joints"
                f"{f' (and {mimic} mimic joints)' if mimic else ''}, "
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
    def regularized_inertias(self) -> Dict[str, Tuple[float, ...]]:
        """The links whose URDF inertia no rigid body has, each with the
        inertia used in its place (ixx, ixy, ixz, iyy, iyz, izz) [kg m^2],
        about the centre of mass in the <inertial>'s axes (mass and centre
        of mass as in the URDF); empty for most URDFs. A new dict each time."""
        return dict(self._regularized)

    @property
    def mimic_joints(self) -> Dict[str, Tuple[str, float, float]]:
        """The URDF's <mimic> joints, each following an independent joint:
        name -> (master, multiplier, offset), q = multiplier q_master +
        offset; empty without mimic joints (see the coupled model's
        documentation in Model.from_urdf_string)."""
        return {}

    @property
    def gravity(self) -> Array:
        """Gravity acceleration in the base frame [m/s^2], shape (3,);
        default (0, 0, -9.81). Settable (writes the C model); the array
        returned is read-only and keeps its value."""
        return self._gravity

    @gravity.setter
    def gravity(self, g: ArrayLike) -> None:
        a = real_array(g, "gravity")
        if a.shape != (3,):
            raise ValueError(f"gravity: shape {a.shape}, expected (3,)")
        if not np.isfinite(a).all():
            raise ValueError(f"gravity: not finite: {a}")
        lib.poepy_set_gravity(self._mu, self._m, _fb(_DOUBLES, a))
        self._gravity = self._readonly(a.copy())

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
    # _states, which converts any real dtype and memory layout (once),
    # broadcasts a single state against a batch and raises the ValueError
    # that names the argument and the problem. Finiteness is checked in C
    # by the glue loop, which reports argument, row and column.

    def _states(self, *named: Tuple[str, Any]) -> Tuple[List[Array], int]:
        """The (name, value) pairs as states of this model (_args.as_states):
        float64 C-contiguous arrays of one shape, and N (1: one state)."""
        return as_states(self._n, *named)

    def _q(self, q: Any) -> Tuple[Array, int, Any]:
        """The one-state-argument case: q checked, N, and q's C buffer."""
        if type(q) is _ND and q.dtype is F64 and q.shape == self._shape:
            try:
                return q, 1, _fb(_DOUBLES, q)
            except ValueError:  # a strided view: converted below
                pass
        (q,), rows = self._states(("q", q))
        return q, rows, _fb(_DOUBLES, q)

    def _fail(self, code: int, what: str, names: Sequence[str], batch: bool) -> None:
        """Raises the exception for a glue failure code (bindings/python/
        glue/poepy.h): status, non-finite argument, row and column."""
        st, arg, col, row = (code & 0xFF, ((code >> 8) & 0xFF) - 1, ((code >> 16) & 0xFFFF) - 1,
                             (code >> 32) - 1)
        if st == lib.POE_ERR_NONFINITE and arg >= 0:
            raise ValueError(f"{what}: {names[arg]}{f'[{row}]' if batch else ''}[{col}] is not "
                             "finite")
        at = f" at row {row}" if batch else ""
        if st == lib.POE_ERR_NONFINITE:
            raise ValueError(f"{what}: the result is not finite{at}, an overflow: are the inputs "
                             "huge?")
        if st == lib.POE_ERR_SINGULAR:
            massless = [self._joint_names[i] for i in range(self._n)
                        if self._subtree_massless(i)]
            hint = (f"; joints carrying no mass: {', '.join(massless)}" if massless else "")
            raise ModelError(f"{what}{at}: an articulated inertia about a joint axis is not "
                             f"positive{hint}")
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

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                         fext: Optional[Mapping[str, ArrayLike]] = None) -> Array:
        """Joint torques tau [N m or N] that produce the accelerations qdd
        [rad/s^2 or m/s^2] at positions q [rad or m] and velocities qd
        [rad/s or m/s] under `gravity`: tau = M(q) qdd + C(q, qd) qd + g(q)
        (recursive Newton-Euler, poe_rnea). Rigid-body torque only: URDF
        damping and friction are not added.

        q, qd, qdd: (n,) -> tau (n,); or (N, n) each -> (N, n), loop in C.

        fext: external wrenches, link name -> (n, f) [N m, N], shape (6,)
        or (N, 6): the wrench the environment applies to that URDF link
        (any link, those attached by fixed joints included), expressed in
        the link's frame, the moment about its origin (Pinocchio's fext,
        which is per joint, in the joint's frame, ordered (f, n)). Then
        tau = M qdd + C qd + g - sum_k J_k^T fext_k, J_k the link's body
        Jacobian (poe_rnea_fext): the torque that holds the robot against
        a push is smaller. A wrench on the base or a link fixed to it
        moves no joint.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.inverse_dynamics([0.0, 0.0], [0.0, 0.0], [1.0, 0.0]).round(4)
        array([-9.1434, -2.2442])
        >>> arm.inverse_dynamics(np.zeros((5, 2)), np.zeros((5, 2)), np.zeros((5, 2))).shape
        (5, 2)
        """
        if fext is not None:
            return self._rnea_fext(q, qd, qdd, fext)
        tau = _fast_rnea(self._fast, q, qd, qdd)  # one float64 state: all in C
        if tau is not None:
            return tau
        (q, qd, qdd), rows = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        bq, bqd, bqdd = _fb(_DOUBLES, q), _fb(_DOUBLES, qd), _fb(_DOUBLES, qdd)
        tau = np.empty(q.shape)
        code = lib.poepy_rnea(self._mu, self._m, self._d, rows, bq, bqd, bqdd, _fb(_DOUBLES, tau))
        if code:
            self._fail(code, "inverse_dynamics", ("q", "qd", "qdd"), q.ndim == 2)
        return tau

    def _rnea_fext(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                   fext: Mapping[str, ArrayLike]) -> Array:
        """inverse_dynamics with external wrenches (_args.link_wrenches)."""
        (q, qd, qdd), rows = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        F = link_wrenches(fext, self._frame, rows, self._n, q.ndim == 2)
        tau = np.empty(q.shape)
        code = lib.poepy_rnea_fext(self._mu, self._m, self._d, rows, _fb(_DOUBLES, q),
                                   _fb(_DOUBLES, qd), _fb(_DOUBLES, qdd), _fb(_DOUBLES, F),
                                   _fb(_DOUBLES, tau))
        if code:
            self._fail(code, "inverse_dynamics", ("q", "qd", "qdd", "fext"), q.ndim == 2)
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
        return self._matrices(lib.poepy_rnea_derivatives, "inverse_dynamics_derivatives",
                              ("q", q), ("qd", qd), ("qdd", qdd))

    def _matrices(self, loop: Any, what: str, *named: Tuple[str, Any]) -> Tuple[Array, Array,
                                                                                 Array]:
        """The glue loop `loop` on the three named states, giving three n x n
        matrices per state."""
        (a, b, c), rows = self._states(*named)
        shape = a.shape + (self._n,)
        out = np.empty(shape), np.empty(shape), np.empty(shape)
        code = loop(self._mu, self._m, self._d, rows, *(_fb(_DOUBLES, x) for x in (a, b, c)),
                    *(_fb(_DOUBLES, x) for x in out))
        if code:
            self._fail(code, what, tuple(name for name, _ in named), a.ndim == 2)
        return out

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
        M = _fast_crba(self._fast, q)  # one float64 state: all in C
        if M is not None:
            return M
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
        qdd = _fast_aba(self._fast, q, qd, tau)  # one float64 state: all in C
        if qdd is not None:
            return qdd
        (q, qd, tau), rows = self._states(("q", q), ("qd", qd), ("tau", tau))
        bq, bqd, btau = _fb(_DOUBLES, q), _fb(_DOUBLES, qd), _fb(_DOUBLES, tau)
        qdd = np.empty(q.shape)
        code = lib.poepy_aba(self._mu, self._m, self._d, rows, bq, bqd, btau, _fb(_DOUBLES, qdd))
        if code:
            self._fail(code, "forward_dynamics", ("q", "qd", "tau"), q.ndim == 2)
        return qdd

    def forward_dynamics_derivatives(self, q: ArrayLike, qd: ArrayLike,
                                     tau: ArrayLike) -> Tuple[Array, Array, Array]:
        """The partial derivatives (dqdd_dq, dqdd_dqd, Minv) of
        forward_dynamics, exact (poe_aba_derivatives); entry [i, j] is
        d qdd_i / d x_j, and Minv = M(q)^-1 = dqdd/dtau. Each (n, n), or
        (N, n, n) for (N, n) inputs. Raises ModelError where
        forward_dynamics does.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> q, qd, tau = np.array([0.3, -0.2]), np.array([1.0, 2.0]), np.array([0.5, -1.0])
        >>> dq, dqd, Minv = arm.forward_dynamics_derivatives(q, qd, tau)
        >>> np.allclose(Minv @ arm.mass_matrix(q), np.eye(2))
        True
        """
        return self._matrices(lib.poepy_aba_derivatives, "forward_dynamics_derivatives",
                              ("q", q), ("qd", qd), ("tau", tau))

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
            p = real_array(point, "point")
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

    def frame_velocity(self, q: ArrayLike, qd: ArrayLike, link_name: str,
                       frame: str = "world") -> Array:
        """The twist (w, v) [rad/s, m/s] of URDF link `link_name`'s frame at
        (q, qd), J(q) qd, in the frames of `jacobian` (Pinocchio's
        LOCAL_WORLD_ALIGNED, LOCAL, WORLD). (n,) -> (6,); (N, n) -> (N, 6).

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.frame_velocity(np.zeros(2), [1.0, 0.0], "tool").round(6) + 0.0
        array([ 0.,  1.,  0.,  0.,  0., -1.])
        """
        (q, qd), _ = as_states(self.nq, ("q", q), ("qd", qd))
        J = self.jacobian(q, link_name, frame=frame)
        return np.einsum("...ij,...j->...i", J, qd)

    def center_of_mass(self, q: ArrayLike) -> Array:
        """The centre of mass [m] of the moving links (those a joint
        carries, with what is fixed to them) at q, in the base frame
        (poe_center_of_mass); the base link and links fixed to it are not
        counted, as in Pinocchio's centerOfMass. (n,) -> (3,); (N, n) ->
        (N, 3). ModelError if nothing moves any mass.

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> arm.center_of_mass(np.zeros(2)).round(4) + 0.0
        array([0.5, 0. , 0. ])
        """
        return self._com(q, False)[0]

    def center_of_mass_jacobian(self, q: ArrayLike) -> Array:
        """d center_of_mass / dq, (3, n) [m/rad or 1]; (N, n) -> (N, 3, n):
        the velocity of the centre of mass is Jc qd (Pinocchio's
        jacobianCenterOfMass)."""
        return self._com(q, True)[1]

    def _com(self, q: ArrayLike, jacobian: bool) -> Tuple[Array, Array]:
        (q,), rows = self._states(("q", q))
        c = np.empty(q.shape[:-1] + (3,))
        Jc = np.empty(q.shape[:-1] + (3, self._n)) if jacobian else np.empty(0)
        code = lib.poepy_center_of_mass(self._mu, self._m, self._d, rows, _fb(_DOUBLES, q),
                                        _fb(_DOUBLES, c),
                                        _fb(_DOUBLES, Jc) if jacobian else ffi.NULL)
        if code and code & 0xFF == lib.POE_ERR_SINGULAR:
            raise ModelError(f"center_of_mass: the links of model '{self._name}' have no mass")
        if code:
            self._fail(code, "center_of_mass", ("q",), q.ndim == 2)
        return c, Jc

    def inverse_kinematics(self, link_name: str, pose: ArrayLike, q0: ArrayLike,
                           point: Optional[ArrayLike] = None, tol: float = 1e-10,
                           max_iterations: int = 200, restarts: int = 20) -> IKResult:
        """Joint positions q within the limits that put URDF link
        `link_name`'s frame at `pose` (4x4 [R p; 0 0 0 1] in the base frame)
        or, for a position (3,), put the point `point` [m] of the link
        (None: its origin) there, starting from q0: damped least squares
        on the Jacobian (bindings/python/poe/_ik.py), each descent at most
        max_iterations steps, started again from up to `restarts` random
        positions when one ends in a local minimum. Returns an IKResult
        (q, success, status, position and rotation errors, iterations);
        success when both errors are within tol [m, rad].

        >>> import numpy as np, poe
        >>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
        >>> target = arm.frame_pose([0.4, -0.7], "tool")
        >>> r = arm.inverse_kinematics("tool", target, q0=[0.0, 0.0])
        >>> r.success, np.round(r.q, 6) + 0.0
        (True, array([ 0.4, -0.7]))
        """
        return inverse_kinematics(self, link_name, pose, q0, point, tol, max_iterations,
                                  restarts)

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
