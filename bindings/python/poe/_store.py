"""A sweep's data set directory (docs/sweeps.md): its layout, the case
rows written one by one, atomically, and the table of them
(dataset.parquet, pyarrow)."""
from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Union

from ._errors import SweepError
from ._sweep_file import Sweep

__all__ = ["Store", "atomic_write", "collect", "read_meta", "toml_dumps"]

PathLike = Union[str, "os.PathLike[str]"]


def atomic_write(path: Path, write: Callable[[Any], None], mode: str = "wb") -> None:
    """Writes through a temporary file in the same directory, renamed into
    place: a reader (or a resumed sweep) sees the whole file or none."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, mode) as f:
        write(f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}"
                                for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if v != v else
                                                  ("inf" if v > 0 else "-inf"))
    return str(v)


def toml_dumps(spec: Mapping[str, Any]) -> str:
    """A problem dict as TOML (tables of values; [[cartesian]] arrays of
    tables); tomllib.loads gives the dict back."""
    out = []
    for table, body in spec.items():
        for item in body if isinstance(body, list) else [body]:
            out.append(f"[[{table}]]" if isinstance(body, list) else f"[{table}]")
            out += [f"{json.dumps(str(k))} = {_toml_value(v)}" for k, v in item.items()]
            out.append("")
    return "\n".join(out)


class Store:
    """The data set directory: sweep.json (the sweep and its cases),
    sweep.toml, problem.toml + model.urdf (the base problem, self-contained),
    cases/NNNNNN.json (a case's row) and cases/NNNNNN.npz (its Result), and
    dataset.parquet (collect()). A case is done once its row exists."""

    def __init__(self, out: Path, sweep: Sweep) -> None:
        self.out, self.cases_dir = out, out / "cases"
        self.cases_dir.mkdir(parents=True, exist_ok=True)
        meta = out / "sweep.json"
        fp = sweep.fingerprint()
        if meta.exists():
            try:
                old = json.loads(meta.read_text())
            except (OSError, ValueError) as e:
                raise SweepError(f"{meta}: unreadable ({e})") from None
            if old.get("fingerprint") != fp:
                raise SweepError(f"{out} holds another sweep (its sweep.json differs: base "
                                 "problem or cases): use a new directory, or delete it")
        else:
            self._write_layout(sweep, fp)
        for tmp in self.cases_dir.glob(".*.tmp"):  # left by an interrupted write
            tmp.unlink(missing_ok=True)

    def _write_layout(self, sweep: Sweep, fp: str) -> None:
        urdf = Path(sweep.base["model"]["urdf"])
        problem = copy.deepcopy(sweep.base)
        problem["model"]["urdf"] = "model.urdf"
        atomic_write(self.out / "model.urdf", lambda f: f.write(urdf.read_bytes()))
        atomic_write(self.out / "problem.toml", lambda f: f.write(toml_dumps(problem)), "w")
        if sweep.text:
            atomic_write(self.out / "sweep.toml", lambda f: f.write(sweep.text), "w")
        meta = {"version": 1, "fingerprint": fp, "source": sweep.source,
                "keys": list(sweep.keys), "joints": list(sweep.joints),
                "kinds": {a.key: a.kind for a in sweep.axes}, "seed": sweep.seed,
                "samples": sweep.samples, "warm_start": sweep.warm_start, "rate": sweep.rate,
                "base": problem, "cases": sweep.cases}
        atomic_write(self.out / "sweep.json", lambda f: f.write(json.dumps(meta, indent=1)),
                      "w")

    def row_path(self, i: int) -> Path:
        return self.cases_dir / f"{i:06d}.json"

    def rows(self) -> Dict[int, Dict[str, Any]]:
        out = {}
        for p in sorted(self.cases_dir.glob("[0-9]*.json")):
            try:
                row = json.loads(p.read_text())
                out[int(row["case"])] = row
            except (OSError, ValueError, KeyError):
                continue  # not a finished row: the case runs again
        return out

    def write(self, i: int, row: Dict[str, Any], result: Any) -> None:
        npz = self.cases_dir / f"{i:06d}.npz"
        if result is not None:
            atomic_write(npz, result.save)
            row["trajectory"] = f"cases/{npz.name}"
        else:
            npz.unlink(missing_ok=True)
            row["trajectory"] = None
        atomic_write(self.row_path(i), lambda f: f.write(json.dumps(row)), "w")


def read_meta(out: PathLike) -> Dict[str, Any]:
    """DATASET/sweep.json: the sweep and its cases (SweepError if it is
    missing or not JSON)."""
    try:
        return json.loads((Path(out) / "sweep.json").read_text())
    except (OSError, ValueError) as e:
        raise SweepError(f"{out}: not a sweep data set (sweep.json: {e})") from None


def collect(out: PathLike) -> Path:
    """Rebuilds DATASET/dataset.parquet from the rows in DATASET/cases/ (one
    row per finished case; docs/sweeps.md lists the columns). Returns its
    path. Needs pyarrow."""
    try:  # pyarrow is optional (pip install 'poe[sweep]'): imported where needed
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise SweepError("the data set table needs pyarrow: pip install pyarrow") from None
    out = Path(out)
    meta = read_meta(out)
    rows = [json.loads(p.read_text()) for p in sorted((out / "cases").glob("[0-9]*.json"))]
    keys = meta["keys"]
    cols: Dict[str, Any] = {"case": pa.array([r["case"] for r in rows], pa.int64())}
    for k in keys:
        v = [r["params"][k] for r in rows]
        if v and all(isinstance(x, bool) for x in v):
            cols[k] = pa.array(v, pa.bool_())
        elif v and all(isinstance(x, int) and not isinstance(x, bool) for x in v):
            cols[k] = pa.array(v, pa.int64())
        elif all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            cols[k] = pa.array([float(x) for x in v], pa.float64())
        else:
            cols[k] = pa.array([x if isinstance(x, str) else json.dumps(x) for x in v],
                               pa.string())
    types = {"status": pa.string(), "status_code": pa.int32(), "success": pa.bool_(),
             "cost": pa.float64(), "effort": pa.float64(), "initial_cost": pa.float64(),
             "iterations": pa.int32(), "solve_time": pa.float64(), "wall_time": pa.float64(),
             "violation": pa.float64(), "duration": pa.float64(), "payload": pa.float64(),
             "warm_start": pa.string(), "warm_case": pa.int64(), "warm_distance": pa.float64(),
             "error": pa.string(), "worker": pa.string(), "trajectory": pa.string(),
             "control_points": pa.list_(pa.list_(pa.float64())),
             "q_start": pa.list_(pa.float64()), "q_end": pa.list_(pa.float64())}
    for name, t in types.items():
        cols[name] = pa.array([r.get(name) for r in rows], t)
    schema_meta = {"poe.sweep": json.dumps({"version": 1, "keys": keys,
                                            "joints": meta["joints"], "cases": len(meta["cases"])})}
    table = pa.table(cols).replace_schema_metadata(schema_meta)
    path = out / "dataset.parquet"
    atomic_write(path, lambda f: pq.write_table(table, f))
    return path
