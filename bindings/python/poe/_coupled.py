"""A Model whose URDF has mimic joints: the dynamics of the independent
joints, computed on the whole tree.

The C model is the whole tree, every revolute, continuous and prismatic
joint a degree of freedom. A mimic joint follows the joint it names,
q_mimic = multiplier q_master + offset (chains resolved to a master that
mimics nothing), so the tree's coordinates are

    q_tree = Gc q + b,   qd_tree = Gc qd,   qdd_tree = Gc qdd,

Gc (tree joints x independent joints) the coupling matrix: 1 where a tree
joint is the independent one, the multiplier at its master's column for a
mimic, and b its offsets. By virtual work the torques on the independent
joints are tau = Gc^T tau_tree (the mimic's torque lands on its master,
times the multiplier), so inverse dynamics is Gc^T RNEA(q_tree, qd_tree,
qdd_tree), its derivatives Gc^T D Gc, the mass matrix Gc^T M Gc, and
forward dynamics solves Gc^T M Gc qdd = tau - Gc^T RNEA(q_tree, qd_tree, 0)
(ABA, which runs on a tree, does not apply). Jacobians are J_tree Gc.
Pinocchio's mimic joints (pin.buildModelFromUrdf(..., mimic=True)) are
the same model.
"""
from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import _urdf
from ._errors import ModelError
from ._args import as_states
from ._model import Array, Model

__all__ = ["CoupledModel"]


class CoupledModel(Model, coupled=True):
    """A Model with mimic joints (see the module docstring); built by
    Model.from_urdf for a URDF that has them. Its joints are the
    independent ones, in tree order; its limits are the joint's own,
    narrowed to what its mimics' limits allow (position, velocity); its
    damping and friction include its mimics' (d + multiplier^2 d_mimic,
    f + |multiplier| f_mimic)."""

    _Gc: Array
    _b: Array

    def _build(self, robot: _urdf.Robot) -> None:
        super()._build(robot)
        coupling = _urdf.couplings(robot)
        tree = self._joint_names
        ind = [i for i, name in enumerate(tree) if name not in coupling]
        column = {tree[i]: k for k, i in enumerate(ind)}
        Gc, b = np.zeros((len(tree), len(ind))), np.zeros(len(tree))
        for k, i in enumerate(ind):
            Gc[i, k] = 1.0
        for i, name in enumerate(tree):
            if name in coupling:
                master, a, b[i] = coupling[name]
                if master:  # else it follows a fixed joint: it stays at b
                    Gc[i, column[master]] = a
        self._Gc, self._b = self._readonly(Gc), self._readonly(b)
        self._ind = tuple(ind)
        self._nind = len(ind)
        self._mimic = {name: coupling[name] for name in tree if name in coupling}
        self._reduced_limits()

    def _reduced_limits(self) -> None:
        """Each independent joint's limits narrowed by those of its mimics."""
        m, ind = self._m, self._ind
        lower = np.array([m.lower[i] for i in ind])
        upper = np.array([m.upper[i] for i in ind])
        velocity = np.array([m.velocity[i] for i in ind])
        tree_damping, tree_friction = self._damping, self._friction
        damping, friction = tree_damping[list(ind)], tree_friction[list(ind)]
        for i, name in enumerate(self._joint_names):
            if name not in self._mimic:
                continue
            master, a, b = self._mimic[name]
            lo, hi = m.lower[i], m.upper[i]
            if a == 0:
                if not lo <= b <= hi:
                    raise ModelError(f"{self._source}: mimic joint '{name}' stays at {b:g} (its "
                                     "master is fixed or its multiplier 0), outside its limits "
                                     f"[{lo:g}, {hi:g}]")
                continue
            k = ind.index(self._joint_names.index(master))
            bounds = sorted(((lo - b) / a, (hi - b) / a))
            lower[k], upper[k] = max(lower[k], bounds[0]), min(upper[k], bounds[1])
            if lower[k] > upper[k]:
                raise ModelError(f"{self._source}: joint '{name}' mimics '{master}' "
                                 f"(q = {a:g} q_{master} + {b:g}): its limits [{lo:g}, {hi:g}] "
                                 f"leave no position within the master's limits")
            velocity[k] = min(velocity[k], m.velocity[i] / abs(a))
            damping[k] += a * a * tree_damping[i]
            friction[k] += abs(a) * tree_friction[i]
        self._lower, self._upper = self._readonly(lower), self._readonly(upper)
        self._velocity = self._readonly(velocity)
        self._effort = self._readonly(np.array([m.effort[i] for i in ind]))
        self._damping, self._friction = self._readonly(damping), self._readonly(friction)

    # --------------------------------------------------------- properties

    @property
    def nq(self) -> int:
        return self._nind

    @property
    def joint_names(self) -> Tuple[str, ...]:
        return tuple(self._joint_names[i] for i in self._ind)

    @property
    def joint_types(self) -> Tuple[str, ...]:
        return tuple(self._joint_types[i] for i in self._ind)

    @property
    def mimic_joints(self) -> Dict[str, Tuple[str, float, float]]:
        return dict(self._mimic)

    @property
    def tree_joint_names(self) -> Tuple[str, ...]:
        """Every moving joint of the tree, mimic joints included, in tree
        order: the rows of `coupling`."""
        return self._joint_names

    @property
    def coupling(self) -> Tuple[Array, Array]:
        """(Gc, b): the tree's positions are q_tree = Gc q + b, Gc of shape
        (tree joints, nq); read-only arrays."""
        return self._Gc, self._b

    # ---------------------------------------------------------- the tree

    def _tree(self, *named: Tuple[str, Any], offset: Tuple[bool, ...]) -> Tuple[List[Array], int]:
        """The arguments checked as states of the independent joints and
        mapped to the tree (with the offset b where `offset` says so)."""
        arrays, rows = as_states(self._nind, *named)
        out = []
        for (name, _), a, with_b in zip(named, arrays, offset):
            bad = np.argwhere(~np.isfinite(a))
            if bad.size:
                at = "".join(f"[{i}]" for i in bad[0])
                raise ValueError(f"{name}{at} is not finite")
            t = a @ self._Gc.T
            out.append(np.ascontiguousarray(t + self._b if with_b else t))
        return out, rows

    def _down(self, tau: Array) -> Array:
        """Tree torques (..., n_tree) -> the independent joints' Gc^T tau."""
        return np.ascontiguousarray(tau @ self._Gc)

    def _down2(self, D: Array) -> Array:
        """A tree matrix (..., n_tree, n_tree) -> Gc^T D Gc."""
        return np.ascontiguousarray(self._Gc.T @ D @ self._Gc)

    # -------------------------------------------------------- algorithms

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                         fext: Optional[ArrayLike] = None) -> Array:
        (qt, qdt, qddt), _ = self._tree(("q", q), ("qd", qd), ("qdd", qdd),
                                        offset=(True, False, False))
        return self._down(super().inverse_dynamics(qt, qdt, qddt, fext=fext))

    def gravity_torque(self, q: ArrayLike) -> Array:
        (qt,), _ = self._tree(("q", q), offset=(True,))
        return self._down(super().gravity_torque(qt))

    def inverse_dynamics_derivatives(self, q: ArrayLike, qd: ArrayLike,
                                     qdd: ArrayLike) -> Tuple[Array, Array, Array]:
        (qt, qdt, qddt), _ = self._tree(("q", q), ("qd", qd), ("qdd", qdd),
                                        offset=(True, False, False))
        dq, dqd, dqdd = super().inverse_dynamics_derivatives(qt, qdt, qddt)
        return self._down2(dq), self._down2(dqd), self._down2(dqdd)

    def mass_matrix(self, q: ArrayLike) -> Array:
        (qt,), _ = self._tree(("q", q), offset=(True,))
        return self._down2(super().mass_matrix(qt))

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array:
        (qt, qdt), _ = self._tree(("q", q), ("qd", qd), offset=(True, False))
        (tau_a,), _ = as_states(self._nind, ("tau", tau))
        if tau_a.shape[:-1] != qt.shape[:-1]:
            raise ValueError(f"tau: shape {tau_a.shape} differs from q's "
                             f"{qt.shape[:-1] + (self._nind,)}")
        M = self._down2(super().mass_matrix(qt))
        bias = self._down(super().inverse_dynamics(qt, qdt, np.zeros_like(qdt)))
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ModelError("forward_dynamics: the mass matrix of the independent joints is "
                             "not positive definite: a joint moves no mass") from None
        return np.linalg.solve(M, (tau_a - bias)[..., None])[..., 0]

    def forward_dynamics_derivatives(self, q: ArrayLike, qd: ArrayLike,
                                     tau: ArrayLike) -> Tuple[Array, Array, Array]:
        # RNEA(q, qd, qdd(q, qd, tau)) = tau: dqdd/dx = -M^-1 dtau/dx at qdd
        qdd = self.forward_dynamics(q, qd, tau)
        dq, dqd, M = self.inverse_dynamics_derivatives(q, qd, qdd)
        Minv = np.linalg.inv(M)
        return -Minv @ dq, -Minv @ dqd, Minv

    def frame_pose(self, q: ArrayLike, link_name: str) -> Array:
        (qt,), _ = self._tree(("q", q), offset=(True,))
        return super().frame_pose(qt, link_name)

    def jacobian(self, q: ArrayLike, link_name: str, point: Optional[ArrayLike] = None,
                 frame: str = "world") -> Array:
        (qt,), _ = self._tree(("q", q), offset=(True,))
        return np.ascontiguousarray(super().jacobian(qt, link_name, point, frame) @ self._Gc)

    def center_of_mass(self, q: ArrayLike) -> Array:
        (qt,), _ = self._tree(("q", q), offset=(True,))
        return super().center_of_mass(qt)

    def center_of_mass_jacobian(self, q: ArrayLike) -> Array:
        (qt,), _ = self._tree(("q", q), offset=(True,))
        return np.ascontiguousarray(super().center_of_mass_jacobian(qt) @ self._Gc)
