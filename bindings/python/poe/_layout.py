"""How a problem's planned joints and variables sit in the C problem
(poe/opt.h). The C problem is the model's whole tree; a model with mimic
joints (_coupled.py) plans its independent joints only. Tree is the one
map between the two: what the settings give per joint goes to its tree
joint, a mimic follows its master (positions G q + b, velocities G v), and
what comes back from C (control points, torques, rows) is read at the
independent joints (the torques there are G^T tau of the tree's,
libpoe/opt/mimic.c). The passive flags live on the model's C struct; the
trajectory variables are the free control points (poe/trajectory.h)."""
from __future__ import annotations

from typing import Any, List, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from ._model import Model

__all__ = ["Tree", "mark_passive", "passive", "repeated", "trajectory_variables"]

Array = NDArray[np.float64]


class Tree:
    """The tree joints of a model's planned joints: G (tree x planned), b,
    and `joints`, the tree index of each planned joint (the identity for a
    model without mimic joints)."""

    def __init__(self, model: Model) -> None:
        n = model.nq
        if model.mimic_joints:
            G, b = model.coupling
            self.G, self.b = np.asarray(G), np.asarray(b)
        else:
            self.G, self.b = np.eye(n), np.zeros(n)
        self.n = self.G.shape[0]
        names = getattr(model, "tree_joint_names", model.joint_names)
        self.joints = [names.index(name) for name in model.joint_names]
        # (tree joint, its master's tree joint or -1 for a fixed one, multiplier, offset)
        self.mimic: List[Tuple[int, int, float, float]] = []
        for name, (master, a, offset) in model.mimic_joints.items():
            self.mimic.append((names.index(name), names.index(master) if master else -1, a,
                               offset))
        # the planned joint of each tree joint: its own, a mimic's master's (-1: none)
        self.planned = [-1] * self.n
        for k, i in enumerate(self.joints):
            self.planned[i] = k
        for i, master, _, _ in self.mimic:
            self.planned[i] = self.planned[master] if master >= 0 else -1

    def spread(self, values: Sequence[float]) -> Array:
        """Per planned joint -> per tree joint, 0 at the mimics (no weight, no limit)."""
        out = np.zeros(self.n)
        out[self.joints] = values
        return out

    def positions(self, q: Any) -> Array:
        """Planned positions (..., planned) -> the tree's, G q + b."""
        return np.asarray(q, dtype=float) @ self.G.T + self.b

    def velocities(self, v: Any) -> Array:
        return np.asarray(v, dtype=float) @ self.G.T

    def pick(self, a: Array) -> Array:
        """The planned joints' columns of a tree array (..., tree)."""
        return np.ascontiguousarray(a[..., self.joints])


def mark_passive(model: Model, joints: Sequence[int]) -> None:
    """Marks the joints of the model unactuated (poe_model.passive)."""
    tree = Tree(model)
    for i in joints:
        model._m.passive[tree.joints[i]] = 1


def passive(model: Model) -> Tuple[bool, ...]:
    """Which joints of the model are passive (unactuated)."""
    return tuple(bool(model._m.passive[i]) for i in Tree(model).joints)


def repeated(s: Any) -> Tuple[int, int]:
    """How many control points repeat the start and the end (poe/
    trajectory.h) for the Settings s: (degree + 1) / 2 at an end at rest."""
    k = (s.degree + 1) // 2
    return (k if s.rest_start else 1), (k if s.rest_end else 1)


def trajectory_variables(s: Any, P: Array) -> List[float]:
    """The trajectory variables of control points P (m, n) for the
    Settings s: the free start, the interior points, the free end."""
    a, b = repeated(s)
    m = P.shape[0]
    rows = ([P[0]] if s.free_start else []) + list(P[a:m - b]) + ([P[-1]] if s.free_end else [])
    return [float(v) for row in rows for v in row]
