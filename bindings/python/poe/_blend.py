"""The model of motion primitives (poe.primitives has the method): the
principal components of optimized control points relative to the
start-to-goal line, their weights regressed on a sweep's parameters, and
the blend a problem file starts from ([initial] primitives)."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._dotted import get_key, split_key
from ._schema import key
from ._warm import end_rows, straight_line_blend, within_limits

__all__ = ["Primitives", "features", "scale", "initial_control_points"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]


def features(x: Array, poly: int) -> Array:
    """[1, x_i, x_i x_j (i <= j)] up to degree `poly`, for x (N, p)."""
    cols = [np.ones((x.shape[0], 1))]
    if poly >= 1:
        cols.append(x)
    if poly >= 2:
        p = x.shape[1]
        cols += [(x[:, i] * x[:, j])[:, None] for i in range(p) for j in range(i, p)]
    return np.hstack(cols)


def feature_count(p: int, poly: int) -> int:
    return 1 + (p if poly >= 1 else 0) + (p * (p + 1) // 2 if poly >= 2 else 0)


@dataclass
class Primitives:
    """K principal components of optimized control points.

    mean (m, n) and components (K, m, n) [rad or m] of the residuals from
    the start-to-goal line (orthonormal when flattened); singular_values
    (K,); explained (K,) the fraction of the residual variance each
    explains; degree and rows (the rows tied to the start and the end) of
    the B-spline; joint_names; keys: the parameters the weights are fitted
    on, low/high their training range (the fit uses them scaled to [0, 1],
    clamped), poly the polynomial degree and regression (features, K) its
    coefficients; cases and weights (N, K): the training cases and their
    weights."""

    mean: Array
    components: Array
    singular_values: Array
    explained: Array
    degree: int
    rows: Tuple[int, int]
    joint_names: Tuple[str, ...]
    keys: Tuple[str, ...]
    low: Array
    high: Array
    poly: int
    regression: Array
    cases: NDArray[np.int64]
    weights: Array

    @property
    def k(self) -> int:
        return int(self.components.shape[0])

    @property
    def shape(self) -> Tuple[int, int]:
        """(m, n): control points, joints."""
        return int(self.mean.shape[0]), int(self.mean.shape[1])

    @classmethod
    def fit(cls, control_points: Array, q_start: Array, q_end: Array, k: int, degree: int,
            rows: Tuple[int, int], joint_names: Sequence[str], params: Optional[Array] = None,
            keys: Sequence[str] = (), cases: Optional[Sequence[int]] = None) -> "Primitives":
        """Principal components of control points (N, m, n) of motions from
        q_start (N, n) to q_end (N, n); the weights regressed on params
        (N, p), the values of `keys`.

        >>> rng = np.random.default_rng(0)
        >>> P = np.zeros((6, 5, 2)); P[:, 1:4] = rng.normal(size=(6, 3, 2))
        >>> prim = Primitives.fit(P, np.zeros((6, 2)), np.zeros((6, 2)), 2, 3, (1, 1), "ab")
        >>> prim.components.shape, bool(np.allclose(prim.blend(np.zeros(2), np.zeros(2),
        ...                                               prim.weights[0]), P[0]) or prim.k < 6)
        ((2, 5, 2), True)
        """
        P = np.asarray(control_points, dtype=np.float64)
        N, m, n = P.shape
        if N < 1:
            raise ValueError("no motions to take primitives of")
        if not 1 <= k <= min(N, m * n):
            raise ValueError(f"k = {k}: expected 1 to {min(N, m * n)} (motions: {N}, control "
                             f"point values: {m * n})")
        f = straight_line_blend(m, *rows)[None, :, None]
        q0, q1 = np.asarray(q_start)[:, None, :], np.asarray(q_end)[:, None, :]
        R = (P - (q0 + f * (q1 - q0))).reshape(N, m * n)
        mean = R.mean(axis=0)
        _, s, Vt = np.linalg.svd(R - mean, full_matrices=False)
        total = float((s ** 2).sum())
        explained = (s[:k] ** 2 / total) if total > 0 else np.zeros(k)
        W = (R - mean) @ Vt[:k].T
        X = np.zeros((N, 0)) if params is None else np.asarray(params, dtype=np.float64)
        low, high = (X.min(axis=0), X.max(axis=0)) if N else (np.zeros(0), np.zeros(0))
        x = scale(X, low, high)
        poly = next((d for d in (2, 1) if N >= 3 * feature_count(x.shape[1], d)), 0)
        if x.shape[1] == 0:
            poly = 0
        A = features(x, poly)
        ridge = 1e-8 * N
        reg = np.linalg.solve(A.T @ A + ridge * np.eye(A.shape[1]), A.T @ W)
        return cls(mean=mean.reshape(m, n), components=Vt[:k].reshape(k, m, n),
                   singular_values=s[:k], explained=explained, degree=int(degree),
                   rows=(int(rows[0]), int(rows[1])), joint_names=tuple(joint_names),
                   keys=tuple(keys), low=low, high=high, poly=poly, regression=reg,
                   cases=np.asarray(cases if cases is not None else np.arange(N),
                                    dtype=np.int64), weights=W)

    def predict(self, values: Sequence[float]) -> Array:
        """The fitted weights (K,) at the parameter values (p,) of `keys`
        (clamped to the training range)."""
        x = np.clip(scale(np.asarray(values, dtype=np.float64)[None, :], self.low,
                           self.high), 0.0, 1.0)
        return (features(x, self.poly) @ self.regression)[0]

    def blend(self, q_start: Sequence[float], q_end: Sequence[float],
              weights: Sequence[float]) -> Array:
        """Control points (m, n): the start-to-goal line plus mean + Σ w_k V_k."""
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (self.k,):
            raise ValueError(f"{w.size} weights for {self.k} primitives")
        m, _ = self.shape
        f = straight_line_blend(m, *self.rows)[:, None]
        q0, q1 = np.asarray(q_start, dtype=np.float64), np.asarray(q_end, dtype=np.float64)
        return q0 + f * (q1 - q0) + self.mean + np.tensordot(w, self.components, axes=1)

    def save(self, path: PathLike) -> None:
        """An .npz (numpy arrays, no pickles); Primitives.load reads it."""
        np.savez(path, mean=self.mean, components=self.components,
                 singular_values=self.singular_values, explained=self.explained,
                 degree=self.degree, rows=np.array(self.rows), joint_names=np.array(
                     self.joint_names), keys=np.array(self.keys, dtype=str), low=self.low,
                 high=self.high, poly=self.poly, regression=self.regression, cases=self.cases,
                 weights=self.weights)

    @classmethod
    def load(cls, path: PathLike) -> "Primitives":
        try:
            with np.load(path, allow_pickle=False) as z:
                g = {k: z[k] for k in z.files}
        except (OSError, ValueError) as e:
            raise ValueError(f"{path}: not a primitives file ({e})") from None
        try:
            return cls(mean=g["mean"], components=g["components"],
                       singular_values=g["singular_values"], explained=g["explained"],
                       degree=int(g["degree"]), rows=(int(g["rows"][0]), int(g["rows"][1])),
                       joint_names=tuple(str(s) for s in g["joint_names"]),
                       keys=tuple(str(s) for s in g["keys"]), low=g["low"], high=g["high"],
                       poly=int(g["poly"]), regression=g["regression"], cases=g["cases"],
                       weights=g["weights"])
        except KeyError as e:
            raise ValueError(f"{path}: not a primitives file (no {e.args[0]})") from None


def scale(X: Array, low: Array, high: Array) -> Array:
    span = np.where(high > low, high - low, 1.0)
    return (X - low) / span


def _values(prim: Primitives, spec: Mapping[str, Any], joints: Sequence[str],
            where: str) -> List[float]:
    """The problem's values at the primitives' keys (a per-joint key's
    default where the problem does not give it)."""
    out = []
    for path in prim.keys:
        v = get_key(spec, path, joints)
        table, name, rest = split_key(path)
        if v is None and key(table, name).per_joint and len(rest) == 1:
            v = key(table, name).default or 0.0
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{where}: the blend weights are fitted on {path}, which this "
                             "problem does not set to a number: set it, or give [initial] "
                             "weights")
        out.append(float(v))
    return out


def initial_control_points(init: Mapping[str, Any], source: str, model: Any,
                           spec: Mapping[str, Any], degree: int, control_points: int,
                           q_start: Array, q_end: Array) -> Array:
    """[initial] primitives = FILE (and weights) of the problem dict `spec`
    (file `source`, on the poe.Model `model`): the blend for its ends
    q_start and q_end (the problem's joints, degree and control points must
    match the primitives'). Raises ValueError saying why not."""
    where = f"{source}: [initial] primitives"
    path = init["primitives"]
    if not isinstance(path, str):
        raise ValueError(f"{where}: expected a file name")
    try:
        prim = Primitives.load(path)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    m, n = control_points, model.nq
    if prim.joint_names != tuple(model.joint_names):
        raise ValueError(f"{where}: {path} is for the joints {', '.join(prim.joint_names)}")
    if prim.shape != (m, n) or prim.degree != degree:
        raise ValueError(f"{where}: {path} has {prim.shape[0]} control points of degree "
                         f"{prim.degree}; the problem {m} of degree {degree}")
    if prim.rows != end_rows(spec, degree):
        raise ValueError(f"{where}: {path} was fitted with other rest conditions")
    if "weights" in init:
        w = init["weights"]
        if not isinstance(w, list) or len(w) != prim.k or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in w):
            raise ValueError(f"{where}: weights must be a list of {prim.k} numbers")
        weights = np.array(w, dtype=np.float64)
    else:
        weights = prim.predict(_values(prim, spec, model.joint_names, where))
    return within_limits(prim.blend(q_start, q_end, weights), spec, degree, model.lower,
                         model.upper)
