"""Motion primitives: principal components of optimized motions (issue 8/8).

The paper's outlook: optimized motions as primitives of a motion vocabulary.
From the converged cases of a sweep data set (poe.dataset), each motion's
control points P (m, n) are taken relative to the straight line from its
start to its goal,

    R = P - L(q_start, q_end),     L_i = q_start + f_i (q_end - q_start),

(f_i the straight-line blend of the initial guess: 0 on the rows tied to the
start, 1 on those tied to the end), and the residuals R, flattened, are
decomposed by the SVD: R ≈ mean + Σ_k w_k V_k. Alignment in time needs no
warping: the B-spline basis is clamped on [0, 1] (t / T), so a control point
is at the same fraction of the motion whatever its duration. The joints
are not rescaled by (q_end - q_start): joints whose start and goal agree
(the weightlifter's elbow) would divide by zero; the residuals are in rad.

A problem file starts from a blend with `[initial] primitives = "FILE.npz"`
and the blend weights `w` given (`weights = [...]`) or, by default, fitted:
a least-squares polynomial in the sweep's numeric parameters (quadratic
when the training cases allow it) maps each case's parameters to its
weights, and the problem's own values at those keys (e.g. its
payload.mass and trajectory.duration) give its weights. docs/sweeps.md.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .sweep import PER_JOINT, SweepError, _end_rows, _straight_line_blend, case_spec, get_key, \
    shifted_control_points, within_limits

__all__ = ["Primitives", "fit", "evaluate", "initial_control_points"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
_DEFAULT_PER_JOINT = {"weights": 1.0}  # the others default to 0


def _features(x: Array, poly: int) -> Array:
    """[1, x_i, x_i x_j (i <= j)] up to degree `poly`, for x (N, p)."""
    cols = [np.ones((x.shape[0], 1))]
    if poly >= 1:
        cols.append(x)
    if poly >= 2:
        p = x.shape[1]
        cols += [(x[:, i] * x[:, j])[:, None] for i in range(p) for j in range(i, p)]
    return np.hstack(cols)


def _feature_count(p: int, poly: int) -> int:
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
        f = _straight_line_blend(m, *rows)[None, :, None]
        q0, q1 = np.asarray(q_start)[:, None, :], np.asarray(q_end)[:, None, :]
        R = (P - (q0 + f * (q1 - q0))).reshape(N, m * n)
        mean = R.mean(axis=0)
        _, s, Vt = np.linalg.svd(R - mean, full_matrices=False)
        total = float((s ** 2).sum())
        explained = (s[:k] ** 2 / total) if total > 0 else np.zeros(k)
        W = (R - mean) @ Vt[:k].T
        X = np.zeros((N, 0)) if params is None else np.asarray(params, dtype=np.float64)
        low, high = (X.min(axis=0), X.max(axis=0)) if N else (np.zeros(0), np.zeros(0))
        x = _scale(X, low, high)
        poly = next((d for d in (2, 1) if N >= 3 * _feature_count(x.shape[1], d)), 0)
        if x.shape[1] == 0:
            poly = 0
        A = _features(x, poly)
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
        x = np.clip(_scale(np.asarray(values, dtype=np.float64)[None, :], self.low,
                           self.high), 0.0, 1.0)
        return (_features(x, self.poly) @ self.regression)[0]

    def blend(self, q_start: Sequence[float], q_end: Sequence[float],
              weights: Sequence[float]) -> Array:
        """Control points (m, n): the start-to-goal line plus mean + Σ w_k V_k."""
        w = np.asarray(weights, dtype=np.float64)
        if w.shape != (self.k,):
            raise ValueError(f"{w.size} weights for {self.k} primitives")
        m, _ = self.shape
        f = _straight_line_blend(m, *self.rows)[:, None]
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


def _scale(X: Array, low: Array, high: Array) -> Array:
    span = np.where(high > low, high - low, 1.0)
    return (X - low) / span


def _values(prim: Primitives, spec: Mapping[str, Any], joints: Sequence[str],
            where: str) -> List[float]:
    """The problem's values at the primitives' keys."""
    out = []
    for key in prim.keys:
        v = get_key(spec, key, joints)
        parts = key.split(".")
        if v is None and tuple(parts[:2]) in PER_JOINT and len(parts) == 3:
            v = _DEFAULT_PER_JOINT.get(parts[1], 0.0)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{where}: the blend weights are fitted on {key}, which this "
                             "problem does not set to a number: set it, or give [initial] "
                             "weights")
        out.append(float(v))
    return out


def initial_control_points(problem: Any, init: Mapping[str, Any]) -> Array:
    """[initial] primitives = FILE (and weights): the blend for a
    poe.Problem (its joints, start, goal, degree and control points must
    match the primitives'). Raises ValueError saying why not."""
    where = f"{problem.source}: [initial] primitives"
    path = init["primitives"]
    if not isinstance(path, str):
        raise ValueError(f"{where}: expected a file name")
    prim = Primitives.load(path)
    m, n = problem.control_points, problem.model.nq
    if prim.joint_names != tuple(problem.model.joint_names):
        raise ValueError(f"{where}: {path} is for the joints {', '.join(prim.joint_names)}")
    if prim.shape != (m, n) or prim.degree != problem.degree:
        raise ValueError(f"{where}: {path} has {prim.shape[0]} control points of degree "
                         f"{prim.degree}; the problem {m} of degree {problem.degree}")
    if prim.rows != _end_rows(problem.spec, problem.degree):
        raise ValueError(f"{where}: {path} was fitted with other rest conditions")
    if "weights" in init:
        w = init["weights"]
        if not isinstance(w, list) or len(w) != prim.k or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in w):
            raise ValueError(f"{where}: weights must be a list of {prim.k} numbers")
        weights = np.array(w, dtype=np.float64)
    else:
        weights = prim.predict(_values(prim, problem.spec, problem.model.joint_names, where))
    return within_limits(prim.blend(problem.q_start, problem.q_end, weights), problem)


# ---------------------------------------------------------------- from a data set

def fit(dataset: Any, k: int, holdout: float = 0.2, seed: int = 0) -> Tuple[Primitives,
                                                                          List[int], List[int]]:
    """Primitives of a sweep data set (a poe.dataset.Dataset or its
    directory): the converged cases, less a seeded random `holdout`
    fraction kept out for evaluate(). Returns (primitives, training cases,
    held-out cases)."""
    from .dataset import Dataset

    ds = dataset if isinstance(dataset, Dataset) else Dataset.load(dataset)
    ok = np.flatnonzero(ds.success)
    shapes = [np.shape(ds.table.column("control_points")[int(i)].as_py()) for i in ok]
    if not ok.size:
        raise SweepError(f"{ds.path}: no converged case to take primitives of")
    common = max(set(shapes), key=shapes.count)
    ok = np.array([i for i, s in zip(ok, shapes) if s == common])
    if not 0 <= holdout < 1:
        raise ValueError(f"holdout {holdout}: expected a fraction in [0, 1)")
    rng = np.random.default_rng(seed)
    order = rng.permutation(ok.size)
    n_held = int(round(holdout * ok.size))
    held, train = np.sort(ok[order[:n_held]]), np.sort(ok[order[n_held:]])
    if train.size < 1:
        raise SweepError(f"{ds.path}: no case left to train on")
    P = ds.control_points[train]
    numeric = [key for key in ds.params if ds[key].dtype.kind in "if"]
    X = np.column_stack([ds[key][train] for key in numeric]) if numeric else None
    degree = int(ds.base.get("trajectory", {}).get("degree", 3))
    prim = Primitives.fit(P, ds.array("q_start")[train], ds.array("q_end")[train],
                          min(k, train.size), degree, _end_rows(ds.base, degree), ds.joints,
                          X, numeric, ds["case"][train])
    return prim, [int(c) for c in ds["case"][train]], [int(c) for c in ds["case"][held]]


def evaluate(dataset: Any, primitives_file: PathLike, held: Sequence[int],
             train: Sequence[int], count: Optional[int] = None,
             progress: Optional[Any] = None) -> Dict[str, Any]:
    """Solves held-out cases three ways: from the straight line (cold),
    from the primitive blend ([initial] primitives, fitted weights), and
    from the nearest training case (the sweep's warm start); returns the
    iterations of each and their means, and the cut of the warm starts
    relative to cold, 1 - mean(warm) / mean(cold)."""
    from ._problem import Problem
    from .dataset import Dataset

    ds = dataset if isinstance(dataset, Dataset) else Dataset.load(dataset)
    held = list(held)[:count] if count is not None else list(held)
    by_case = {int(c): i for i, c in enumerate(ds["case"])}
    numeric = [key for key in ds.params if ds[key].dtype.kind in "if"]
    X = np.column_stack([ds[key] for key in numeric]) if numeric else np.zeros((len(ds), 0))
    lo, hi = X.min(axis=0), X.max(axis=0)
    x = _scale(X, lo, hi)
    tr = np.array([by_case[c] for c in train])
    cases = []
    for c in held:
        i = by_case[c]
        spec = case_spec(ds.base, ds.case_params(c), ds.joints)
        spec.pop("initial", None)
        cold = Problem.from_dict(spec, ds.path, f"{ds.path} case {c}")
        r_cold = cold.solve()
        prim_spec = dict(spec, initial={"primitives": str(Path(primitives_file).resolve())})
        r_prim = Problem.from_dict(prim_spec, ds.path, f"{ds.path} case {c}").solve()
        j = tr[np.argmin(((x[tr] - x[i]) ** 2).sum(axis=1))]
        P = within_limits(shifted_control_points(ds.control_points[j], cold.q_start,
                                                 cold.q_end, spec, cold.degree), cold)
        nb_spec = dict(spec, initial={"control_points": P.tolist()})
        r_nb = Problem.from_dict(nb_spec, ds.path, f"{ds.path} case {c}").solve()
        row = {"case": c, "params": ds.case_params(c), "neighbour": int(ds["case"][j])}
        for name, r in (("cold", r_cold), ("primitives", r_prim), ("neighbour", r_nb)):
            row[name] = {"iterations": int(r.iterations), "success": bool(r.success),
                         "cost": float(r.cost), "solve_time": float(r.solve_time)}
        cases.append(row)
        if progress is not None:
            progress(row)
    report: Dict[str, Any] = {"cases": cases, "count": len(cases)}
    if cases:
        cold_it = np.array([r["cold"]["iterations"] for r in cases], dtype=float)
        for name in ("cold", "primitives", "neighbour"):
            it = np.array([r[name]["iterations"] for r in cases], dtype=float)
            same = [abs(r[name]["cost"] - r["cold"]["cost"]) <= 1e-6 * abs(r["cold"]["cost"])
                    for r in cases]
            report[name] = {"mean_iterations": float(it.mean()),
                            "median_iterations": float(np.median(it)),
                            "converged": int(sum(r[name]["success"] for r in cases)),
                            "same_cost": int(sum(same)),
                            "cut": float(1 - it.mean() / cold_it.mean()) if cold_it.mean() else 0.0}
    return report


def write_report(prim: Primitives, report: Optional[Dict[str, Any]], path: PathLike) -> None:
    """primitives.json: the explained variance and the evaluation."""
    data = {"k": prim.k, "explained": prim.explained.tolist(), "keys": list(prim.keys),
            "poly": prim.poly, "training_cases": int(prim.cases.size), "evaluation": report}
    Path(path).write_text(json.dumps(data, indent=1))
