"""Motion primitives: principal components of optimized motions.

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
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._blend import Primitives, initial_control_points, scale
from ._errors import SweepError
from ._problem import Problem
from ._schema import value
from ._sweep_file import case_spec
from ._warm import end_rows, shifted_control_points, within_limits
from .dataset import Dataset

__all__ = ["Primitives", "fit", "evaluate", "initial_control_points", "write_report"]

PathLike = Union[str, "os.PathLike[str]"]


# ---------------------------------------------------------------- from a data set

def fit(dataset: Any, k: int, holdout: float = 0.2, seed: int = 0) -> Tuple[Primitives,
                                                                          List[int], List[int]]:
    """Primitives of a sweep data set (a poe.dataset.Dataset or its
    directory): the converged cases, less a seeded random `holdout`
    fraction kept out for evaluate(). Returns (primitives, training cases,
    held-out cases)."""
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
    degree = int(value(ds.base, "trajectory", "degree"))
    prim = Primitives.fit(P, ds.array("q_start")[train], ds.array("q_end")[train],
                          min(k, train.size), degree, end_rows(ds.base, degree), ds.joints,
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
    ds = dataset if isinstance(dataset, Dataset) else Dataset.load(dataset)
    held = list(held)[:count] if count is not None else list(held)
    by_case = {int(c): i for i, c in enumerate(ds["case"])}
    numeric = [key for key in ds.params if ds[key].dtype.kind in "if"]
    X = np.column_stack([ds[key] for key in numeric]) if numeric else np.zeros((len(ds), 0))
    lo, hi = X.min(axis=0), X.max(axis=0)
    x = scale(X, lo, hi)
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
                                                 cold.q_end, spec, cold.degree), spec,
                          cold.degree, cold.model.lower, cold.model.upper)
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
