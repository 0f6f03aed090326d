"""Sweep files (docs/sweeps.md): a base problem, fixed changes to it
([set]) and parameter axes ([[axis]]) of dotted problem keys; every
combination of the axes is a case."""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from . import _schema
from ._dotted import get_key, set_key, split_key, type_error
from ._errors import ProblemError, SweepError
from ._model import Model
from ._problem import Problem
from ._schema import FILE_KEYS, Joints, read_toml

__all__ = ["Axis", "Sweep", "Scalar", "case_spec"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

_SWEEP_KEYS = ("problem", "samples", "seed", "warm_start", "rate")
_AXIS_KEYS = ("key", "values", "linspace", "uniform", "choice")
_GRID_KINDS, _RANDOM_KINDS = ("values", "linspace"), ("uniform", "choice")
Scalar = Union[float, int, bool, str]


def _flatten(table: Mapping[str, Any], prefix: str = "") -> List[Tuple[str, Any]]:
    """A [set] table as (dotted key, value) leaves: tables are merged into
    the problem's key by key (a per-joint table joint by joint), lists and
    values replace."""
    out: List[Tuple[str, Any]] = []
    for k, v in table.items():
        path = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out += _flatten(v, path + ".")
        else:
            out.append((path, v))
    return out


@dataclass
class Axis:
    """One parameter: a key and its grid values, or its random law."""
    key: str
    kind: str                 # values, linspace, uniform, choice
    values: List[Scalar]      # the grid (values, linspace) or the choices
    low: float = 0.0          # uniform
    high: float = 0.0

    @property
    def random(self) -> bool:
        return self.kind in _RANDOM_KINDS


@dataclass
class Sweep:
    """A parsed sweep file: the base problem (with [set] applied and file
    paths absolute), the axes and the cases, each a dict key -> value."""
    base: Dict[str, Any]
    base_dir: Path
    joints: Tuple[str, ...]
    axes: List[Axis]
    cases: List[Dict[str, Scalar]]
    warm_start: bool = True
    rate: float = 200.0
    seed: int = 0
    samples: int = 0
    source: str = "<dict>"
    text: str = ""            # the sweep file, copied into the data set

    @property
    def keys(self) -> Tuple[str, ...]:
        return tuple(a.key for a in self.axes)

    @classmethod
    def from_toml(cls, path: PathLike) -> "Sweep":
        """The sweep of a TOML file; paths in it are relative to the file."""
        path = Path(path)
        try:
            spec, text = read_toml(path)
        except ProblemError as e:
            raise SweepError(str(e)) from None
        sweep = cls.from_dict(spec, path.parent, str(path))
        sweep.text = text
        return sweep

    @classmethod
    def from_dict(cls, spec: Mapping[str, Any], base: PathLike = ".",
                  source: str = "<dict>") -> "Sweep":
        """The sweep of a dict shaped like the TOML file; [sweep] problem and
        file paths in [set] and the axes are relative to `base`."""
        try:
            return cls._from_dict(spec, Path(base), source)
        except SweepError as e:
            if str(e).startswith(source):
                raise
            raise SweepError(f"{source}: {e}") from None

    @classmethod
    def _from_dict(cls, spec: Mapping[str, Any], here: Path, source: str) -> "Sweep":
        for table in spec:
            if table not in ("sweep", "set", "axis"):
                raise SweepError(f"{source}: unknown table [{table}] (known: [sweep], [set], "
                                 "[[axis]])")
        head = spec.get("sweep", {})
        _known(head, _SWEEP_KEYS, f"{source}: [sweep]")
        if "problem" not in head or not isinstance(head["problem"], str):
            raise SweepError(f"{source}: [sweep] problem (the base problem file) is required")
        problem_path = here / head["problem"]
        try:
            problem, _ = read_toml(problem_path)
        except ProblemError as e:
            raise SweepError(f"{source}: [sweep] problem: {e}") from None
        _absolute_files(problem, problem_path.parent)
        try:
            urdf = Path(problem["model"]["urdf"])
            model = Model.from_urdf(urdf)
            joints = Joints(model.joint_names, model.mimic_joints)
        except (KeyError, TypeError):
            raise SweepError(f"{source}: the base problem {problem_path} has no [model] urdf") \
                from None
        except (OSError, ValueError) as e:
            raise SweepError(f"{source}: the base problem's model: {e}") from None
        where = f"{source}: [set]"
        sets = spec.get("set", {})
        if not isinstance(sets, Mapping):
            raise SweepError(f"{where} must be a table")
        for key, value in _flatten(sets):
            try:
                _check_value(key, value, f"{where} {key}", joints, scalar=False)
                set_key(problem, key, _absolute(key, value, here), joints)
            except SweepError as e:
                raise SweepError(e.args[0] if str(e).startswith(where) else f"{where}: {e}") \
                    from None
        try:
            Problem.from_dict(problem, problem_path.parent, str(problem_path))
        except (ProblemError, ValueError) as e:
            raise SweepError(f"{source}: the base problem with [set] applied: {e}") from None
        axes = [_axis(item, i, source, joints, problem, here)
                for i, item in enumerate(_items(spec.get("axis", []), source))]
        keys = [a.key for a in axes]
        for k in keys:
            if keys.count(k) > 1:
                raise SweepError(f"{source}: [[axis]] key '{k}' appears twice")
        samples = _int(head.get("samples", 0), f"{source}: [sweep] samples", 0)
        seed = _int(head.get("seed", 0), f"{source}: [sweep] seed", 0)
        warm = head.get("warm_start", True)
        if not isinstance(warm, bool):
            raise SweepError(f"{source}: [sweep] warm_start: {warm!r}, expected true or false")
        rate = head.get("rate", 200.0)
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not rate > 0:
            raise SweepError(f"{source}: [sweep] rate: {rate!r}, expected a positive number [Hz]")
        if any(a.random for a in axes) and samples < 1:
            raise SweepError(f"{source}: random axes (uniform, choice) need [sweep] samples >= 1")
        if samples and not any(a.random for a in axes):
            raise SweepError(f"{source}: [sweep] samples = {samples} but no axis is random "
                             "(uniform, choice)")
        return cls(base=problem, base_dir=problem_path.parent.resolve(), joints=joints,
                   axes=axes, cases=_cases(axes, samples, seed), warm_start=warm,
                   rate=float(rate), seed=seed, samples=samples, source=source)

    def case(self, i: int) -> Dict[str, Any]:
        """The problem dict of case i: the base with its parameters set."""
        return case_spec(self.base, self.cases[i], self.joints)

    def features(self) -> Array:
        """The cases in normalized parameter space (N, d): numeric axes
        scaled to [0, 1] over the cases, others one-hot over 1/sqrt 2, so
        that two different values of one are 1 apart."""
        cols: List[Array] = []
        for axis in self.axes:
            v = [c[axis.key] for c in self.cases]
            if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                x = np.array(v, dtype=np.float64)
                span = x.max() - x.min() if x.size else 0.0
                cols.append(((x - x.min()) / span if span > 0 else 0 * x)[:, None])
            else:
                labels = sorted({json.dumps(x) for x in v})
                onehot = np.zeros((len(v), len(labels)))
                for i, x in enumerate(v):
                    onehot[i, labels.index(json.dumps(x))] = math.sqrt(0.5)
                cols.append(onehot)
        return np.hstack(cols) if cols else np.zeros((len(self.cases), 0))

    def groups(self) -> NDArray[np.int64]:
        """Cases whose control points can warm start each other (the same
        degree, count and end conditions) share a group number."""
        seen: Dict[str, int] = {}
        out = np.empty(len(self.cases), dtype=np.int64)
        shape_keys = ("trajectory.degree", "trajectory.control_points",
                      "trajectory.rest_start", "trajectory.rest_end")
        varying = [k for k in shape_keys if k in self.keys]
        for i, c in enumerate(self.cases):
            key = json.dumps([c[k] for k in varying])
            out[i] = seen.setdefault(key, len(seen))
        return out

    def fingerprint(self) -> str:
        """What makes two sweeps the same cases: the base problem (file
        contents, not paths) and every case's parameters."""
        base = copy.deepcopy(self.base)
        for path in FILE_KEYS:
            p = get_key(base, path)
            if isinstance(p, str):
                set_key(base, path, _file_hash(Path(p)))
        blob = json.dumps({"base": base, "cases": self.cases}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()


def case_spec(base: Mapping[str, Any], params: Mapping[str, Scalar],
              joints: Sequence[str]) -> Dict[str, Any]:
    """The problem dict of one case: `base` (deep-copied) with `params`
    (dotted key -> value) set."""
    spec = copy.deepcopy(dict(base))
    for key, value in params.items():
        set_key(spec, key, value, joints)
    return spec


def _items(value: Any, source: str) -> List[Mapping[str, Any]]:
    items = [value] if isinstance(value, Mapping) else value
    if not isinstance(items, list) or not all(isinstance(i, Mapping) for i in items):
        raise SweepError(f"{source}: [[axis]] must be an array of tables")
    return items


def _known(table: Any, keys: Sequence[str], where: str) -> None:
    if not isinstance(table, Mapping):
        raise SweepError(f"{where} must be a table")
    for k in table:
        if k not in keys:
            raise SweepError(f"{where}: unknown key '{k}' (known: {', '.join(keys)})")


def _int(v: Any, where: str, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < low:
        raise SweepError(f"{where}: {v!r}, expected an integer >= {low}")
    return v


def _number(v: Any, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SweepError(f"{where}: {v!r} is not a finite number")
    return float(v)


def _check_value(path: str, value: Any, where: str, joints: Sequence[str], scalar: bool) -> None:
    """The value fits the key: a string, a bool, an integer or a number as
    the key needs; an axis value is a scalar."""
    wrong = type_error(path, value, joints, scalar)
    if wrong:
        raise SweepError(f"{where}: {wrong}")


def _absolute(path: str, value: Any, here: Path) -> Any:
    """File paths (model.urdf, initial.primitives) relative to `here`."""
    table, name, _ = split_key(path)
    if _schema.key(table, name).kind == _schema.FILE and isinstance(value, str):
        return str((here / value).resolve())
    return value


def _absolute_files(problem: Dict[str, Any], here: Path) -> None:
    for path in FILE_KEYS:
        p = get_key(problem, path)
        if isinstance(p, str):
            set_key(problem, path, str((here / p).resolve()))


def _axis(item: Mapping[str, Any], i: int, source: str, joints: Sequence[str],
          problem: Dict[str, Any], here: Path) -> Axis:
    where = f"{source}: [[axis]] {i + 1}"
    _known(item, _AXIS_KEYS, where)
    path = item.get("key")
    if not isinstance(path, str):
        raise SweepError(f"{where}: key (a dotted problem key, e.g. trajectory.duration) is "
                         "required")
    where = f"{where} ({path})"
    try:
        table, name, _ = split_key(path)
    except SweepError as e:
        raise SweepError(f"{where}: {e}") from None
    kinds = [k for k in _GRID_KINDS + _RANDOM_KINDS if k in item]
    if len(kinds) != 1:
        raise SweepError(f"{where}: give exactly one of values, linspace, uniform, choice")
    kind, v = kinds[0], item[kinds[0]]
    integer = _schema.key(table, name).kind in (_schema.INTEGER, _schema.COUNT)
    axis = Axis(path, kind, [])
    if kind in ("values", "choice"):
        if not isinstance(v, list) or not v:
            raise SweepError(f"{where}: {kind} must be a non-empty list")
        axis.values = [_absolute(path, x, here) for x in v]
    elif kind == "linspace":
        if not isinstance(v, list) or len(v) != 3:
            raise SweepError(f"{where}: linspace = [first, last, count]")
        lo, hi = _number(v[0], f"{where}: linspace first"), _number(v[1], f"{where}: linspace "
                                                                           "last")
        n = _int(v[2], f"{where}: linspace count", 1)
        grid = np.linspace(lo, hi, n)
        if integer:
            if not np.allclose(grid, np.round(grid)):
                raise SweepError(f"{where}: {path} takes integers; linspace gives {grid}")
            axis.values = [int(round(x)) for x in grid]
        else:
            axis.values = [float(x) for x in grid]
    else:  # uniform
        if not isinstance(v, list) or len(v) != 2:
            raise SweepError(f"{where}: uniform = [low, high]")
        if integer:
            raise SweepError(f"{where}: {path} takes integers: use choice")
        axis.low, axis.high = (_number(x, f"{where}: uniform") for x in v)
        if not axis.low <= axis.high:
            raise SweepError(f"{where}: uniform = [low, high] needs low <= high")
        axis.values = [axis.low, axis.high]
    for x in axis.values:
        _check_value(path, x, where, joints, scalar=True)
        try:
            set_key(copy.deepcopy(problem), path, x, joints)  # the path exists
        except (TypeError, KeyError, IndexError) as e:
            raise SweepError(f"{where}: cannot set it in the base problem ({e})") from None
    return axis


def _cases(axes: List[Axis], samples: int, seed: int) -> List[Dict[str, Scalar]]:
    """The grid (first axis slowest), and at each grid point `samples`
    draws of the random axes (numpy's default generator, `seed`)."""
    grid = [a for a in axes if not a.random]
    rand = [a for a in axes if a.random]
    rng = np.random.default_rng(seed)
    out: List[Dict[str, Scalar]] = []
    for point in itertools.product(*[a.values for a in grid]):
        base = dict(zip([a.key for a in grid], point))
        for _ in range(max(1, samples) if rand else 1):
            case = dict(base)
            for a in rand:
                if a.kind == "uniform":
                    case[a.key] = float(rng.uniform(a.low, a.high))
                else:
                    case[a.key] = a.values[int(rng.integers(len(a.values)))]
            out.append({a.key: case[a.key] for a in axes})
    return out


def _file_hash(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return f"missing:{path}"
