"""Rotations and rigid transforms shared by the package: URDF's roll,
pitch, yaw, and the C core's poe_transform (R, p) to and from numpy."""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["rpy_matrix", "set_transform", "store_transform", "transform_matrix"]

Array = NDArray[np.float64]


def rpy_matrix(rpy: Sequence[float]) -> Array:
    """URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).

    >>> rpy_matrix([0.0, 0.0, math.pi / 2]).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def set_transform(T: Any, xyz: Sequence[float], rpy: Sequence[float]) -> None:
    """The poe_transform T (cffi) of a URDF origin xyz [m], rpy [rad]."""
    R = rpy_matrix(rpy)
    for i in range(3):
        for j in range(3):
            T.R[i][j] = float(R[i, j])
        T.p[i] = float(xyz[i])


def store_transform(T: Any, H: Array) -> None:
    """The poe_transform T (cffi) of the 4x4 homogeneous matrix H."""
    for i in range(3):
        for j in range(3):
            T.R[i][j] = float(H[i, j])
        T.p[i] = float(H[i, 3])


def transform_matrix(T: Any) -> Array:
    """The 4x4 homogeneous matrix of the poe_transform T (cffi)."""
    H = np.eye(4)
    H[:3, :3] = [[T.R[i][j] for j in range(3)] for i in range(3)]
    H[:3, 3] = [T.p[i] for i in range(3)]
    return H
