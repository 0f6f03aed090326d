"""poe sweep: many optimal motions from one problem file (issue 8/8).

A sweep file names a base problem (docs/problems.md), fixed changes to it
([set]) and parameter axes ([[axis]]): grids and seeded random samples of
any problem key, addressed by a dotted path such as `trajectory.duration`,
`payload.mass` or `start.q.knee`. Every combination is a case; the cases are
solved in parallel (a local process pool, or a Dask cluster), each warm
started from the solution of its nearest solved neighbour in normalized
parameter space, and written one by one, atomically, into a data set
directory, so that an interrupted sweep resumes where it stopped. A failed
or non-converged case is recorded with its status; the others go on.
docs/sweeps.md has the file format and the data set layout.

>>> spec = {"trajectory": {"duration": 1.5}, "start": {"q": {"knee": -0.25}}}
>>> set_key(spec, "start.q.hip", 1.3, ("ankle", "knee", "hip"))
>>> set_key(spec, "trajectory.duration", 2.0)
>>> spec["start"]["q"], get_key(spec, "trajectory.duration")
({'knee': -0.25, 'hip': 1.3}, 2.0)
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import signal
import socket
import tempfile
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Set, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._problem import _SCHEMA, ProblemError

__all__ = ["Sweep", "SweepError", "SweepSummary", "run_sweep", "collect", "set_key", "get_key",
           "case_spec"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

# Per-joint keys: a list in joint order, a table by joint name or one number.
PER_JOINT = {("start", "q"), ("start", "qd"), ("goal", "q"), ("goal", "qd"), ("cost", "weights"),
             ("cost", "terminal_weight"), ("cost", "terminal_target"), ("drives", "armature"),
             ("drives", "viscous"), ("drives", "coulomb")}
STRING_KEYS = {("model", "urdf"), ("trajectory", "passive"), ("payload", "link"),
               ("payload", "shape"), ("solver", "gradient"), ("cartesian", "link"),
               ("cartesian", "axes"), ("cartesian", "rotation_axes"), ("cartesian", "at"),
               ("initial", "primitives")}
BOOL_KEYS = {("trajectory", "free_start"), ("trajectory", "free_end"),
             ("trajectory", "rest_start"), ("trajectory", "rest_end"), ("limits", "position"),
             ("limits", "velocity"), ("limits", "torque"), ("solver", "derivative_test")}
INT_KEYS = {("trajectory", "degree"), ("trajectory", "control_points"),
            ("limits", "check_points"), ("solver", "max_iter"), ("solver", "print_level"),
            ("solver", "quadrature_points"), ("solver", "lbfgs_history")}
FILE_KEYS = {("model", "urdf"), ("initial", "primitives")}  # paths: resolved, shipped to workers

_SWEEP_KEYS = ("problem", "samples", "seed", "warm_start", "rate")
_AXIS_KEYS = ("key", "values", "linspace", "uniform", "choice")
_GRID_KINDS, _RANDOM_KINDS = ("values", "linspace"), ("uniform", "choice")
Scalar = Union[float, int, bool, str]


class SweepError(ValueError):
    """A sweep file or data set poe cannot use; the message says where and why."""


# ---------------------------------------------------------------- dotted keys

def _table_key(path: str) -> Tuple[str, str, List[str]]:
    """'start.q.knee' -> ('start', 'q', ['knee']), checked against the
    problem schema; 'cartesian.0.position' -> ('cartesian', 'position',
    ['0'] + rest) with the index first."""
    parts = path.split(".")
    if any(not p for p in parts) or len(parts) < 2:
        raise SweepError(f"key '{path}': expected TABLE.KEY[.ELEMENT...], e.g. "
                         "trajectory.duration or start.q.knee")
    table = parts[0]
    if table not in _SCHEMA:
        raise SweepError(f"key '{path}': unknown table [{table}] (known: {', '.join(_SCHEMA)})")
    if table == "cartesian":
        if len(parts) < 3 or not parts[1].isdigit():
            raise SweepError(f"key '{path}': [[cartesian]] entries are numbered from 0, e.g. "
                             "cartesian.0.position.2")
        key, rest = parts[2], [parts[1]] + parts[3:]
    else:
        key, rest = parts[1], parts[2:]
    if key not in _SCHEMA[table]:
        raise SweepError(f"key '{path}': unknown key '{key}' in [{table}] (known: "
                         f"{', '.join(_SCHEMA[table])})")
    return table, key, rest


def _index(path: str, seg: str, size: int) -> int:
    if not seg.isdigit() or int(seg) >= size:
        raise SweepError(f"key '{path}': '{seg}' is not an index below {size}")
    return int(seg)


def _joint(path: str, seg: str, joints: Optional[Sequence[str]]) -> int:
    """A joint by name or index."""
    if joints is None:
        raise SweepError(f"key '{path}': joint names need the model")
    if seg.isdigit() and int(seg) < len(joints):
        return int(seg)
    if seg not in joints:
        raise SweepError(f"key '{path}': no joint named '{seg}' (joints: {', '.join(joints)})")
    return list(joints).index(seg)


def _container(spec: Dict[str, Any], path: str, create: bool) -> Tuple[Any, str, str, List[str]]:
    """The table holding the key of `path` (created if missing and
    `create`), the table and key names, and the element segments."""
    table, key, rest = _table_key(path)
    if table == "cartesian":
        items = spec.get("cartesian", [])
        if isinstance(items, Mapping):
            items = spec["cartesian"] = [items]
        return items[_index(path, rest[0], len(items))], table, key, rest[1:]
    if table not in spec:
        if not create:
            return None, table, key, rest
        spec[table] = {}
    return spec[table], table, key, rest


def set_key(spec: Dict[str, Any], path: str, value: Any,
            joints: Optional[Sequence[str]] = None) -> None:
    """Sets the problem key `path` (dotted: TABLE.KEY, then elements: a joint
    name or index of a per-joint key, an index into a list, a key of a table)
    in the problem dict `spec`, in place. Missing tables are created; a
    per-joint value given as one number becomes a list before one joint of
    it is set; `cost.terminal_target.J` on a problem without one starts from
    the goal. `joints` (the model's joint names) is needed for joint names."""
    where, table, key, rest = _container(spec, path, create=True)
    if not rest:
        where[key] = value
        return
    if (table, key) in PER_JOINT:
        if len(rest) != 1:
            raise SweepError(f"key '{path}': {table}.{key} takes one joint")
        j = _joint(path, rest[0], joints)
        names = list(joints or ())
        cur = where.get(key)
        if cur is None and key == "terminal_target":
            cur = [get_key(spec, f"goal.q.{n}", joints, 0.0) for n in names]
        if cur is None:
            where[key] = {names[j]: value}
        elif isinstance(cur, Mapping):
            cur[names[j]] = value
        else:
            cur = list(cur) if isinstance(cur, list) else [cur] * len(names)
            if len(cur) != len(names):
                raise SweepError(f"key '{path}': the problem's {table}.{key} has {len(cur)} "
                                 f"values, the model {len(names)} joints")
            cur[j] = value
            where[key] = cur
        return
    cur, seg = where, key
    for nxt in rest:
        child = cur.get(seg) if isinstance(cur, Mapping) else cur[seg]
        if child is None and (table, key) == ("solver", "ipopt"):
            child = cur[seg] = {}
        if isinstance(child, list):
            seg = _index(path, nxt, len(child))
        elif isinstance(child, Mapping):
            seg = nxt
        else:
            raise SweepError(f"key '{path}': the problem has no list or table there to "
                             f"address '{nxt}' in")
        cur = child
    cur[seg] = value


def get_key(spec: Mapping[str, Any], path: str, joints: Optional[Sequence[str]] = None,
            default: Any = None) -> Any:
    """The value of the problem key `path` in `spec` (as set_key addresses
    it), or `default` where the problem does not give it."""
    try:
        where, table, key, rest = _container(dict(spec), path, create=False)
    except (IndexError, SweepError):
        return default
    if where is None or key not in where:
        return default
    cur = where[key]
    if (table, key) in PER_JOINT and rest:
        j = _joint(path, rest[0], joints)
        if isinstance(cur, Mapping):
            return cur.get(list(joints or ())[j], default)
        return cur[j] if isinstance(cur, list) else cur
    for seg in rest:
        if isinstance(cur, list) and seg.isdigit() and int(seg) < len(cur):
            cur = cur[int(seg)]
        elif isinstance(cur, Mapping) and seg in cur:
            cur = cur[seg]
        else:
            return default
    return cur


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


# ---------------------------------------------------------------- sweep files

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
            text = path.read_text()
            spec = tomllib.loads(text)
        except OSError as e:
            raise SweepError(f"{path}: cannot read it ({e.strerror})") from None
        except tomllib.TOMLDecodeError as e:
            raise SweepError(f"{path}: not valid TOML: {e}") from None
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
        from ._model import Model
        from ._problem import Problem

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
            with open(problem_path, "rb") as f:
                problem = tomllib.load(f)
        except OSError as e:
            raise SweepError(f"{source}: [sweep] problem: cannot read {problem_path} "
                             f"({e.strerror})") from None
        except tomllib.TOMLDecodeError as e:
            raise SweepError(f"{source}: [sweep] problem {problem_path}: not valid TOML: {e}") \
                from None
        _absolute_files(problem, problem_path.parent)
        try:
            urdf = Path(problem["model"]["urdf"])
            joints = Model.from_urdf(urdf).joint_names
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
        for key in ("model.urdf", "initial.primitives"):
            p = get_key(base, key)
            if isinstance(p, str):
                set_key(base, key, _file_hash(Path(p)))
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


def _kind(key: str) -> Tuple[str, str, bool]:
    """(table, key, is an element of a per-joint or list key)."""
    table, k, rest = _table_key(key)
    return table, k, bool(rest)


def _check_value(key: str, value: Any, where: str, joints: Sequence[str], scalar: bool) -> None:
    """The value fits the key: a string, a bool, an integer or a number as
    the key needs; an axis value is a scalar."""
    table, k, element = _kind(key)
    if (table, k) in STRING_KEYS:
        ok, what = isinstance(value, str), "a string"
    elif (table, k) in BOOL_KEYS:
        ok, what = isinstance(value, bool), "true or false"
    elif (table, k) in INT_KEYS:
        ok, what = isinstance(value, int) and not isinstance(value, bool), "an integer"
    elif scalar:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and \
            math.isfinite(value)
        what = "a finite number"
        if not ok and isinstance(value, (list, Mapping)):
            what += (" (an axis sets one value: address an element, e.g. "
                     f"{key}.{joints[0] if (table, k) in PER_JOINT else 0})")
    else:
        return  # lists and tables in [set]: Problem.from_dict checks them
    if not ok:
        raise SweepError(f"{where}: {value!r}, expected {what}")


def _absolute(key: str, value: Any, here: Path) -> Any:
    """File paths (model.urdf, initial.primitives) relative to `here`."""
    table, k, _ = _kind(key)
    if (table, k) in FILE_KEYS and isinstance(value, str):
        return str((here / value).resolve())
    return value


def _absolute_files(problem: Dict[str, Any], here: Path) -> None:
    for key in ("model.urdf", "initial.primitives"):
        p = get_key(problem, key)
        if isinstance(p, str):
            set_key(problem, key, str((here / p).resolve()))


def _axis(item: Mapping[str, Any], i: int, source: str, joints: Sequence[str],
          problem: Dict[str, Any], here: Path) -> Axis:
    where = f"{source}: [[axis]] {i + 1}"
    _known(item, _AXIS_KEYS, where)
    key = item.get("key")
    if not isinstance(key, str):
        raise SweepError(f"{where}: key (a dotted problem key, e.g. trajectory.duration) is "
                         "required")
    where = f"{where} ({key})"
    try:
        _table_key(key)
    except SweepError as e:
        raise SweepError(f"{where}: {e}") from None
    kinds = [k for k in _GRID_KINDS + _RANDOM_KINDS if k in item]
    if len(kinds) != 1:
        raise SweepError(f"{where}: give exactly one of values, linspace, uniform, choice")
    kind, v = kinds[0], item[kinds[0]]
    table, k, _ = _kind(key)
    integer = (table, k) in INT_KEYS
    axis = Axis(key, kind, [])
    if kind in ("values", "choice"):
        if not isinstance(v, list) or not v:
            raise SweepError(f"{where}: {kind} must be a non-empty list")
        axis.values = [_absolute(key, x, here) for x in v]
    elif kind == "linspace":
        if not isinstance(v, list) or len(v) != 3:
            raise SweepError(f"{where}: linspace = [first, last, count]")
        lo, hi = _number(v[0], f"{where}: linspace first"), _number(v[1], f"{where}: linspace "
                                                                           "last")
        n = _int(v[2], f"{where}: linspace count", 1)
        grid = np.linspace(lo, hi, n)
        if integer:
            if not np.allclose(grid, np.round(grid)):
                raise SweepError(f"{where}: {key} takes integers; linspace gives {grid}")
            axis.values = [int(round(x)) for x in grid]
        else:
            axis.values = [float(x) for x in grid]
    else:  # uniform
        if not isinstance(v, list) or len(v) != 2:
            raise SweepError(f"{where}: uniform = [low, high]")
        if integer:
            raise SweepError(f"{where}: {key} takes integers: use choice")
        axis.low, axis.high = (_number(x, f"{where}: uniform") for x in v)
        if not axis.low <= axis.high:
            raise SweepError(f"{where}: uniform = [low, high] needs low <= high")
        axis.values = [axis.low, axis.high]
    for x in axis.values:
        _check_value(key, x, where, joints, scalar=True)
        try:
            set_key(copy.deepcopy(problem), key, x, joints)  # the path exists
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


# ---------------------------------------------------------------- one case (in a worker)

def _straight_line_blend(m: int, a: int, b: int) -> Array:
    """f (m,) of poe_trajectory_straight_line: row i of the straight line is
    q0 + f_i (q1 - q0); the first a rows are 0, the last b rows 1."""
    k = np.clip(np.arange(m) - a + 1, 0, m - a - b + 1)
    return k / (m - a - b + 1)


def _end_rows(spec: Mapping[str, Any], degree: int) -> Tuple[int, int]:
    """Rows tied to the start and to the end (rest conditions)."""
    traj = spec.get("trajectory", {})
    r = (degree + 1) // 2
    return (r if traj.get("rest_start", True) else 1), (r if traj.get("rest_end", True) else 1)


def shifted_control_points(P: Array, q0: Array, q1: Array, spec: Mapping[str, Any],
                           degree: int) -> Array:
    """A neighbour's control points P (m, n) moved to the fixed ends q0, q1
    of another problem: P + the straight-line blend of the end differences
    (a free end keeps the neighbour's). The tied rows stay tied."""
    traj = spec.get("trajectory", {})
    a, b = _end_rows(spec, degree)
    f = _straight_line_blend(P.shape[0], a, b)[:, None]
    d0 = 0 * q0 if traj.get("free_start", False) else q0 - P[0]
    d1 = 0 * q1 if traj.get("free_end", False) else q1 - P[-1]
    return P + (1 - f) * d0[None, :] + f * d1[None, :]


def within_limits(P: Array, problem: Any) -> Array:
    """Control points (m, n) for a poe.Problem's [initial]: the rows not tied
    to an end clipped into the joint limits when the problem bounds them
    (the optimizer rejects an initial guess outside its bounds)."""
    if not problem.spec.get("limits", {}).get("position", True):
        return P
    a, b = _end_rows(problem.spec, problem.degree)
    out = np.array(P, dtype=np.float64)
    out[a:out.shape[0] - b] = np.clip(out[a:out.shape[0] - b], problem.model.lower,
                                      problem.model.upper)
    return out


_CACHE: Dict[str, str] = {}


def _materialize(files: Mapping[str, Tuple[str, bytes]]) -> Dict[str, str]:
    """The shipped files (token -> (name, bytes)) as local paths, written
    once per process into the temporary directory (workers need not share a
    file system with the client)."""
    out = {}
    for token, (name, data) in files.items():
        if token not in _CACHE:
            d = Path(tempfile.gettempdir()) / "poe-sweep" / token
            d.mkdir(parents=True, exist_ok=True)
            p = d / name
            if not p.exists() or p.read_bytes() != data:
                tmp = d / f".{name}.{os.getpid()}.tmp"
                tmp.write_bytes(data)
                os.replace(tmp, p)
            _CACHE[token] = str(p)
        out[token] = _CACHE[token]
    return out


def _solve_case(task: Dict[str, Any]) -> Dict[str, Any]:
    """Solves one case; never raises: a failure is a row with status
    'error' and the message. Returns {'row': dict, 'result': Result|None}.
    (The environment variable POE_SWEEP_CRASH_CASES, a comma-separated list
    of case numbers, kills the worker on those: the tests' lost worker.)"""
    from ._problem import Problem

    t0 = time.perf_counter()
    row: Dict[str, Any] = {"case": task["case"], "params": task["params"],
                           "worker": f"{socket.gethostname()}:{os.getpid()}",
                           "warm_start": task["warm_kind"], "warm_case": -1,
                           "warm_distance": None, "error": ""}
    result = None
    if str(task["case"]) in os.environ.get("POE_SWEEP_CRASH_CASES", "").split(","):
        os._exit(70)  # fault injection for the tests: this worker dies on this case
    try:
        paths = _materialize(task["files"])
        spec = copy.deepcopy(task["spec"])
        for key in ("model.urdf", "initial.primitives"):
            token = get_key(spec, key)
            if isinstance(token, str) and token in paths:
                set_key(spec, key, paths[token])
        problem = Problem.from_dict(spec, ".", task["source"])
        warm = task.get("warm")
        if warm is not None:
            P = within_limits(shifted_control_points(np.asarray(warm["control_points"]),
                                                     problem.q_start, problem.q_end, spec,
                                                     problem.degree), problem)
            spec.setdefault("initial", {})["control_points"] = P.tolist()
            try:
                problem = Problem.from_dict(spec, ".", task["source"])
                row.update(warm_start="neighbour", warm_case=warm["case"],
                           warm_distance=warm["distance"])
            except ProblemError as e:  # e.g. another control point count: start cold
                row["warm_start"] = "none"
                row["error"] = f"warm start from case {warm['case']} not usable: {e}"
                spec.pop("initial")
        result = problem.solve(rate=task["rate"])
        result.problem = task["problem_file"]
        row.update(status=result.status, status_code=int(result.status_code),
                   success=bool(result.success), cost=float(result.cost),
                   effort=float(result.effort), initial_cost=float(result.initial_cost),
                   iterations=int(result.iterations), solve_time=float(result.solve_time),
                   violation=float(result.violation), duration=float(result.duration),
                   payload=float(result.payload), control_points=result.control_points.tolist(),
                   q_start=problem.q_start.tolist(), q_end=problem.q_end.tolist())
    except Exception as e:  # noqa: BLE001 - one case's failure is its row
        row.update(status="error", error=f"{type(e).__name__}: {e}")
    row["wall_time"] = time.perf_counter() - t0
    return {"row": _complete(row), "result": result}


_ROW_DEFAULTS: Dict[str, Any] = {
    "status": "error", "status_code": -1000, "success": False, "cost": None, "effort": None,
    "initial_cost": None, "iterations": None, "solve_time": None, "violation": None,
    "duration": None, "payload": None, "control_points": None, "q_start": None, "q_end": None,
    "wall_time": None}


def _complete(row: Dict[str, Any]) -> Dict[str, Any]:
    for k, v in _ROW_DEFAULTS.items():
        row.setdefault(k, v)
    return row


def _probe() -> str:
    """What a Dask worker runs first: poe importable, with the optimizer."""
    from ._problem import HAVE_OPTIMIZER
    from . import __version__
    if not HAVE_OPTIMIZER:
        raise RuntimeError("poe on this worker was built without Ipopt")
    return __version__


def _worker_init() -> None:
    """A pool worker: Ctrl-C is the parent's to handle, and the worker dies
    with its parent (Linux: prctl PR_SET_PDEATHSIG)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


# ---------------------------------------------------------------- scheduling

class _Scheduler:
    """Which case next. With warm starts: the pending case nearest to a
    solved one of its group (its warm start); when none is near a solved
    case (the start, or a region of failures), a seed: the pending case
    farthest from every case started so far (the first: the one nearest the
    centre). Without: the cases in order."""

    def __init__(self, X: Array, groups: NDArray[np.int64], todo: Sequence[int],
                 warm: bool) -> None:
        n = X.shape[0]
        self.X, self.groups, self.warm = X, groups, warm
        self.pending = np.zeros(n, dtype=bool)
        self.pending[list(todo)] = True
        self.order = list(todo)
        self.best_d = np.full(n, np.inf)      # distance to the nearest solved case
        self.best = np.full(n, -1, dtype=np.int64)
        self.started_d = np.full(n, np.inf)   # distance to the nearest started case
        self.P: Dict[int, Any] = {}

    def __bool__(self) -> bool:
        return bool(self.pending.any())

    def _dist(self, i: int) -> Array:
        return np.sqrt(((self.X - self.X[i]) ** 2).sum(axis=1))

    def solved(self, i: int, control_points: Any) -> None:
        self.P[i] = control_points
        d = np.where(self.groups == self.groups[i], self._dist(i), np.inf)
        closer = d < self.best_d
        self.best_d[closer], self.best[closer] = d[closer], i

    def has_warm(self) -> bool:
        """Whether a pending case has a converged neighbour."""
        return self.warm and bool(np.isfinite(self.best_d[self.pending]).any())

    def started(self, i: int) -> None:
        self.started_d = np.minimum(self.started_d, self._dist(i))

    def next(self) -> int:
        if not self.warm:
            while not self.pending[self.order[0]]:
                self.order.pop(0)
            i = self.order.pop(0)
        else:
            idx = np.flatnonzero(self.pending)
            near = idx[np.isfinite(self.best_d[idx])]
            if near.size:
                i = int(near[np.argmin(self.best_d[near])])
            elif np.isfinite(self.started_d[idx]).any():
                i = int(idx[np.argmax(self.started_d[idx])])
            else:
                centre = self.X[idx].mean(axis=0) if idx.size else 0
                i = int(idx[np.argmin(((self.X[idx] - centre) ** 2).sum(axis=1))])
        self.pending[i] = False
        self.started(i)
        return i

    def warm_start(self, i: int) -> Optional[Dict[str, Any]]:
        j = int(self.best[i])
        if not self.warm or j < 0:
            return None
        return {"case": j, "distance": float(self.best_d[i]), "control_points": self.P[j]}


# ---------------------------------------------------------------- backends

class _WorkerLost(Exception):
    """The process running a case died (a crash in C, killed)."""


class _Pool:
    """A local process pool (spawned processes: no forked threads)."""
    retries = False  # a lost worker fails every case in flight: isolate them

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._start()

    def _start(self) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        self.pool = ProcessPoolExecutor(self.workers, multiprocessing.get_context("spawn"),
                                        initializer=_worker_init)

    queued = 0  # the pool's own queue hides the hand-over

    @property
    def capacity(self) -> int:
        return self.workers

    def submit(self, task: Dict[str, Any]) -> Any:
        from concurrent.futures import Future
        from concurrent.futures.process import BrokenProcessPool
        try:
            return self.pool.submit(_solve_case, task)
        except BrokenProcessPool as e:  # broke since the last wait: a suspect too
            lost: Future = Future()
            lost.set_exception(e)
            return lost

    def wait(self, futures: Sequence[Any]) -> Set[Any]:
        from concurrent.futures import FIRST_COMPLETED, wait
        return set(wait(futures, return_when=FIRST_COMPLETED)[0])

    def result(self, future: Any) -> Dict[str, Any]:
        from concurrent.futures.process import BrokenProcessPool
        try:
            return future.result()
        except BrokenProcessPool as e:
            raise _WorkerLost(str(e)) from None

    def restart(self) -> None:
        self.close(abandon=True)
        self._start()

    def close(self, abandon: bool = False) -> None:
        if not abandon:
            self.pool.shutdown(wait=True)
            return
        procs = list((getattr(self.pool, "_processes", None) or {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:  # cases still running are abandoned (resumed next time)
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(5)


class _Dask:
    """A Dask cluster (dask.distributed): the scheduler at `address`, or a
    Client given. The scheduler retries a case whose worker died on another
    worker (distributed's allowed-failures) before it reports KilledWorker."""
    retries = True

    def __init__(self, address: Optional[str] = None, client: Any = None) -> None:
        try:
            import distributed
        except ImportError:
            raise SweepError("--scheduler needs dask.distributed: pip install "
                             "'dask[distributed]'") from None
        self.distributed = distributed
        self.own = client is None
        try:
            self.client = client if client is not None else distributed.Client(address,
                                                                               timeout=30)
        except (OSError, TimeoutError) as e:
            raise SweepError(f"--scheduler {address}: cannot connect ({e})") from None
        try:
            self.client.submit(_probe, pure=False).result(timeout=120)
        except Exception as e:  # noqa: BLE001
            self.close()
            raise SweepError(f"the Dask workers cannot run poe: {type(e).__name__}: {e}") \
                from None

    _threads, _asked = 1, -1e9

    @property
    def capacity(self) -> int:
        """Worker threads of the cluster (asked again every few seconds:
        workers may come and go)."""
        if time.monotonic() - self._asked > 5.0:
            self._threads = max(1, sum(self.client.nthreads().values()))
            self._asked = time.monotonic()
        return self._threads

    @property
    def queued(self) -> int:
        """Warm-started cases sent beyond the threads, one per thread: a
        thread finds its next case waiting (the round trip to the scheduler
        hidden)."""
        return self.capacity

    def submit(self, task: Dict[str, Any]) -> Any:
        return self.client.submit(_solve_case, task, pure=False,
                                  key=f"poe-case-{task['case']}-{os.urandom(4).hex()}")

    def wait(self, futures: Sequence[Any]) -> Set[Any]:
        return set(self.distributed.wait(futures, return_when="FIRST_COMPLETED").done)

    def result(self, future: Any) -> Dict[str, Any]:
        try:
            return future.result()
        except self.distributed.KilledWorker as e:
            raise _WorkerLost(str(e)) from None

    def restart(self) -> None:  # pragma: no cover - the scheduler restarts workers
        pass

    def close(self, abandon: bool = False) -> None:
        if self.own:
            self.client.close()


# ---------------------------------------------------------------- the data set

def _atomic_write(path: Path, write: Callable[[Any], None], mode: str = "wb") -> None:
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


class _Store:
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
        _atomic_write(self.out / "model.urdf", lambda f: f.write(urdf.read_bytes()))
        _atomic_write(self.out / "problem.toml", lambda f: f.write(toml_dumps(problem)), "w")
        if sweep.text:
            _atomic_write(self.out / "sweep.toml", lambda f: f.write(sweep.text), "w")
        meta = {"version": 1, "fingerprint": fp, "source": sweep.source,
                "keys": list(sweep.keys), "joints": list(sweep.joints),
                "kinds": {a.key: a.kind for a in sweep.axes}, "seed": sweep.seed,
                "samples": sweep.samples, "warm_start": sweep.warm_start, "rate": sweep.rate,
                "base": problem, "cases": sweep.cases}
        _atomic_write(self.out / "sweep.json", lambda f: f.write(json.dumps(meta, indent=1)),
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
            _atomic_write(npz, result.save)
            row["trajectory"] = f"cases/{npz.name}"
        else:
            npz.unlink(missing_ok=True)
            row["trajectory"] = None
        _atomic_write(self.row_path(i), lambda f: f.write(json.dumps(row)), "w")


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
    try:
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
    _atomic_write(path, lambda f: pq.write_table(table, f))
    return path


# ---------------------------------------------------------------- running

@dataclass
class SweepSummary:
    """What one run of a sweep did: cases in the sweep, skipped (done
    before), solved now, of which converged; wall time [s] of the solving
    and cases per second; whether it was interrupted."""
    cases: int
    skipped: int
    solved: int
    converged: int
    failed: int
    wall_time: float
    interrupted: bool = False
    iterations: List[int] = field(default_factory=list)
    table: Optional[Path] = None

    @property
    def rate(self) -> float:
        """Cases solved per second of wall time."""
        return self.solved / self.wall_time if self.wall_time > 0 else 0.0

    @property
    def complete(self) -> bool:
        return not self.interrupted and self.skipped + self.solved == self.cases


Progress = Callable[[Dict[str, Any], int, int], None]


def run_sweep(sweep: Union[Sweep, PathLike], out: PathLike, *, workers: Optional[int] = None,
              scheduler: Optional[str] = None, client: Any = None,
              warm_start: Optional[bool] = None, retry_failed: bool = False,
              progress: Optional[Progress] = None) -> SweepSummary:
    """Solves every case of `sweep` (a Sweep or a sweep file) not already in
    the data set directory `out`, and rebuilds out/dataset.parquet.

    Local process pool of `workers` processes (default: the CPU count), or
    the Dask cluster of `scheduler` (an address, e.g. tcp://host:8786) or of
    a distributed.Client `client`. `warm_start` overrides the file's;
    `retry_failed` solves failed and non-converged cases again.
    `progress(row, done, total)` is called after each case. Ctrl-C (or
    SIGTERM in `poe sweep`) stops it: the cases written so far stay, and
    running it again goes on from there (summary.interrupted)."""
    try:
        import pyarrow  # noqa: F401 - collect() needs it: fail before solving
    except ImportError:
        raise SweepError("poe sweep needs pyarrow for the data set: pip install pyarrow") \
            from None
    sweep = sweep if isinstance(sweep, Sweep) else Sweep.from_toml(sweep)
    out = Path(out)
    store = _Store(out, sweep)
    warm = sweep.warm_start if warm_start is None else warm_start
    done = store.rows()
    redo = {i for i, r in done.items() if retry_failed and not r.get("success")}
    todo = [i for i in range(len(sweep.cases)) if i not in done or i in redo]
    sched = _Scheduler(sweep.features(), sweep.groups(), todo, warm)
    for i, r in done.items():
        if i not in redo and r.get("success") and r.get("control_points") is not None:
            sched.solved(i, r["control_points"])
            sched.started(i)
    summary = SweepSummary(cases=len(sweep.cases), skipped=len(sweep.cases) - len(todo),
                           solved=0, converged=0, failed=0, wall_time=0.0)
    if not todo:
        summary.table = collect(out)
        return summary
    files, spec_files = _shipped_files(sweep)
    problem_file = str((out / "problem.toml").resolve())
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # inherited by the workers: one thread each
    if scheduler is not None or client is not None:
        backend: Any = _Dask(scheduler, client)
    else:
        backend = _Pool(workers or os.cpu_count() or 1)

    def task(i: int) -> Dict[str, Any]:
        spec = sweep.case(i)
        for key, token in spec_files.items():
            if isinstance(get_key(spec, key), str):
                set_key(spec, key, token[get_key(spec, key)])
        given = "initial" in spec
        kind = ("primitives" if "primitives" in spec["initial"] else "given") if given else "none"
        return {"case": i, "params": sweep.cases[i], "spec": spec, "files": files,
                "warm": None if given else sched.warm_start(i), "warm_kind": kind,
                "rate": sweep.rate, "source": f"{sweep.source} case {i}",
                "problem_file": problem_file}

    t0 = time.perf_counter()
    inflight: Dict[Any, Tuple[int, bool]] = {}
    suspects: List[int] = []
    broken = False

    def record(i: int, row: Dict[str, Any], result: Any) -> None:
        store.write(i, row, result)
        summary.solved += 1
        if row["success"]:
            summary.converged += 1
            summary.iterations.append(int(row["iterations"]))
            sched.solved(i, row["control_points"])
        else:
            summary.failed += 1
        if progress is not None:
            progress(row, summary.skipped + summary.solved, summary.cases)

    try:
        while sched or inflight or suspects:
            if broken and not inflight:
                backend.restart()
                broken = False
            cap = 1 if suspects else backend.capacity
            while not broken and (suspects or sched) and (
                    len(inflight) < cap or (not suspects and sched.has_warm() and
                                            len(inflight) < cap + backend.queued)):
                isolated = bool(suspects)
                i = suspects.pop(0) if isolated else sched.next()
                inflight[backend.submit(task(i))] = (i, isolated)
            for fut in backend.wait(list(inflight)):
                i, isolated = inflight.pop(fut)
                try:
                    outcome = backend.result(fut)
                except _WorkerLost as e:
                    broken = not backend.retries  # a local pool is unusable now
                    if backend.retries or isolated:
                        record(i, _complete({"case": i, "params": sweep.cases[i],
                                             "status": "worker_lost", "warm_start": "none",
                                             "warm_case": -1, "warm_distance": None,
                                             "worker": "", "error": f"the worker died: {e}"}),
                               None)
                    else:  # which of the cases in flight killed it? one at a time
                        suspects.append(i)
                    continue
                except Exception as e:  # noqa: BLE001 - e.g. a task that failed to pickle
                    outcome = {"result": None, "row": _complete({
                        "case": i, "params": sweep.cases[i], "warm_start": "none",
                        "warm_case": -1, "warm_distance": None, "worker": "",
                        "error": f"{type(e).__name__}: {e}"})}
                record(i, outcome["row"], outcome["result"])
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        summary.wall_time = time.perf_counter() - t0
        backend.close(abandon=summary.interrupted or bool(inflight))
        summary.table = collect(out)
    return summary


def _shipped_files(sweep: Sweep) -> Tuple[Dict[str, Tuple[str, bytes]], Dict[str, Dict[str, str]]]:
    """The files the cases name (URDF, primitives), read once: token ->
    (file name, bytes), and per file key the map from path to token."""
    files: Dict[str, Tuple[str, bytes]] = {}
    tokens: Dict[str, Dict[str, str]] = {k: {} for k in ("model.urdf", "initial.primitives")}
    paths = {k: {get_key(sweep.base, k)} | {c.get(k) for c in sweep.cases}
             for k in tokens}
    for key, found in paths.items():
        for p in found:
            if not isinstance(p, str):
                continue
            try:
                data = Path(p).read_bytes()
            except OSError as e:
                raise SweepError(f"{sweep.source}: {key} {p}: cannot read it ({e.strerror})") \
                    from None
            token = hashlib.sha256(data).hexdigest()[:24]
            files[token] = (Path(p).name, data)
            tokens[key][p] = token
    return files, tokens
