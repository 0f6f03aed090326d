"""The data set of a sweep (poe sweep): one row per case in
DATASET/dataset.parquet (pyarrow), the sampled motions in
DATASET/cases/NNNNNN.npz (poe.Result files). docs/sweeps.md has the
columns.

    ds = poe.dataset.load("DATASET/")
    ds["payload.mass"], ds["cost"], ds.success        # numpy arrays, one entry per case
    ds.control_points                                 # (N, m, n), NaN where a case failed
    ds.result(12)                                     # case 12's poe.Result (t, q, qd, qdd, tau)
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._errors import SweepError
from ._problem import Problem
from ._result import Result
from ._store import collect, read_meta
from ._sweep_file import Scalar, case_spec

__all__ = ["Dataset", "load"]

PathLike = Union[str, "os.PathLike[str]"]


class Dataset:
    """A sweep data set: `table` (a pyarrow.Table, one row per finished
    case, ordered by case number), `params` (the parameter columns, dotted
    problem keys), `joints`, `base` (the base problem dict, [set] applied)
    and the directory `path`."""

    def __init__(self, path: Path, table: Any, meta: Mapping[str, Any]) -> None:
        self.path = path
        self.table = table
        self.params: Tuple[str, ...] = tuple(meta["keys"])
        self.joints: Tuple[str, ...] = tuple(meta["joints"])
        self.base: Dict[str, Any] = meta["base"]
        self.cases_total = len(meta["cases"])
        self._cases: List[Dict[str, Scalar]] = meta["cases"]

    @classmethod
    def load(cls, path: PathLike) -> "Dataset":
        """The data set in directory `path` (its dataset.parquet, rebuilt
        from the case rows if it is missing or older than they are)."""
        try:  # pyarrow is optional (pip install 'poe[sweep]'): imported where needed
            import pyarrow.parquet as pq
        except ImportError:
            raise SweepError("reading a data set needs pyarrow: pip install pyarrow") from None
        path = Path(path)
        meta = read_meta(path)
        table_path = path / "dataset.parquet"
        rows = list((path / "cases").glob("[0-9]*.json"))
        newest = max((p.stat().st_mtime for p in rows), default=0.0)
        if not table_path.exists() or table_path.stat().st_mtime < newest:
            collect(path)
        return cls(path, pq.read_table(table_path), meta)

    def __len__(self) -> int:
        return int(self.table.num_rows)

    def __getitem__(self, column: str) -> NDArray[Any]:
        """A column as a numpy array (None -> NaN in float columns)."""
        if column not in self.table.column_names:
            raise KeyError(f"no column {column!r} (columns: {', '.join(self.table.column_names)})")
        col = self.table.column(column)
        import pyarrow as pa  # optional, as in load (a Dataset exists only with it)
        if pa.types.is_floating(col.type) or (pa.types.is_integer(col.type) and col.null_count):
            return np.array([np.nan if v is None else v for v in col.to_pylist()], dtype=float)
        if pa.types.is_integer(col.type) or pa.types.is_boolean(col.type):
            return col.to_numpy()
        return np.array(col.to_pylist(), dtype=object)

    @property
    def success(self) -> NDArray[np.bool_]:
        """Which cases converged."""
        return self["success"].astype(bool)

    def array(self, column: str) -> NDArray[np.float64]:
        """A list column (control_points, q_start, q_end) stacked, NaN for
        cases without one (failed) or of another shape."""
        values = self.table.column(column).to_pylist()
        shapes = [np.shape(v) for v in values if v is not None]
        if not shapes:
            return np.zeros((len(values), 0))
        shape = max(set(shapes), key=shapes.count)
        out = np.full((len(values),) + shape, np.nan)
        for i, v in enumerate(values):
            if v is not None and np.shape(v) == shape:
                out[i] = v
        return out

    @property
    def control_points(self) -> NDArray[np.float64]:
        """(N, m, n): the optimized control points of each case."""
        return self.array("control_points")

    def case_params(self, case: int) -> Dict[str, Scalar]:
        """The parameters of case number `case`."""
        return dict(self._cases[case])

    def problem(self, case: int) -> Any:
        """Case `case` as a poe.Problem (the base problem, its parameters set)."""
        return Problem.from_dict(case_spec(self.base, self._cases[case], self.joints),
                                 self.path, f"{self.path} case {case}")

    def result(self, case: int) -> Result:
        """The poe.Result of case number `case` (its sampled motion)."""
        p = self.path / "cases" / f"{case:06d}.npz"
        if not p.exists():
            raise KeyError(f"case {case} has no motion in {self.path} (failed, or not solved yet)")
        return Result.load(p)

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (needs pandas)."""
        return self.table.to_pandas()


def load(path: PathLike) -> Dataset:
    """The data set in directory `path` (Dataset.load)."""
    return Dataset.load(path)
