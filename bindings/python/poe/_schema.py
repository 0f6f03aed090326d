"""The problem file (docs/problems.md): its tables and keys, each key's type
and default, the per-joint and file keys, the one TOML reader, and the checks of
values (dotted keys that address one key: _dotted).

Defaults the C optimizer has come from its defaults functions
(poe_opt_problem_defaults, poe_opt_options_defaults; _cproblem.defaults);
the others are the file format's own, stated here.

>>> key("trajectory", "degree").kind, key("start", "q").per_joint, FILE_KEYS
('integer', True, ('model.urdf', 'initial.primitives'))
"""
from __future__ import annotations

import json
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from . import _cproblem
from ._errors import ProblemError

__all__ = ["Joints", "Key", "TABLES", "FILE_KEYS", "REFINE", "Values", "key", "default", "check",
           "shown", "no_joint_text", "read_toml", "check_tables"]

PathLike = Union[str, "os.PathLike[str]"]

# The kinds of value a key takes; each has one checker (_CHECKERS, below).
NUMBER = "number"          # a finite number (an integer is one too), within the key's range
INTEGER = "integer"        # an integer (10, not 10.0), within the range or one of `choices`
BOOLEAN = "boolean"        # true or false
STRING = "string"          # a name, a link or one of `choices`
FILE = "file"              # a path, relative to the problem file
JOINTS = "per-joint"       # a list in joint order, a table by joint name, or one number
LIMITS = "limits"          # true (the URDF's), false, or per joint as JOINTS
NAMES = "joint names"      # a list of joint names
NUMBERS = "numbers"        # a list of `size` numbers (size 0: one or more)
BOUNDS = "bounds"          # [min, max] with min <= max
LINKS = "link names"       # a list of URDF link names
ROWS = "rows"              # a list of lists of numbers (control points)
TABLE = "table"            # a table of strings, numbers and booleans (Ipopt's options)
COUNT = "count"            # an integer within the range, or "auto"
REFINEMENT = "refinement"  # { tol = number >= 0, max_points = integer }, defaults REFINE
INSTANT = "instant"        # one of `choices` ("start", "end") or a time [s] >= 0
INTERVAL = "interval"      # one of `choices` ("all") or [t0, t1] [s] with 0 <= t0 < t1
AXIS_BOUNDS = "axis bounds"  # a table of numbers by axis x, y, z, e.g. { z = 0.3 }


@dataclass(frozen=True)
class Key:
    """One key of a problem file: its table, name and kind; `size` the
    length of a NUMBERS list; `choices` the values a STRING (or an INTEGER)
    may take; the range of a number, or of each number of a list, per-joint
    value or bounds: `low` <= x (or `above` < x) and x <= `high` (or x <
    `below`); `form` how a list of numbers reads, e.g. "[x, y, z]"; `c`
    when its default is the C optimizer's, else `fallback` (None: the key
    has no default, it is absent unless given)."""

    table: str
    name: str
    kind: str
    size: int = 0
    choices: Tuple[Any, ...] = ()
    c: bool = False
    fallback: Any = None
    low: Optional[float] = None
    above: Optional[float] = None
    high: Optional[float] = None
    below: Optional[float] = None
    form: str = ""

    @property
    def per_joint(self) -> bool:
        return self.kind in (JOINTS, LIMITS)

    @property
    def path(self) -> str:
        return f"{self.table}.{self.name}"

    @property
    def default(self) -> Any:
        """The value a problem has where its file does not give the key."""
        return _cproblem.defaults()[(self.table, self.name)] if self.c else self.fallback


def _tables(*keys: Key) -> Dict[str, Dict[str, Key]]:
    out: Dict[str, Dict[str, Key]] = {}
    for k in keys:
        out.setdefault(k.table, {})[k.name] = k
    return out


#: Every key a problem file may hold, by table (anything else is a typo).
#: [[cartesian]] and [[loop]] are arrays of tables; the others are tables.
TABLES: Dict[str, Dict[str, Key]] = _tables(
    Key("model", "urdf", FILE),
    # gravity's default: the model's, (0, 0, -9.81)
    Key("model", "gravity", NUMBERS, size=3, form="[gx, gy, gz]"),
    Key("model", "passive", NAMES),
    Key("trajectory", "degree", INTEGER, choices=(3, 5), c=True),
    # at least degree + 1 (+ 1 when quintic); "auto": the coarsest level of refine
    Key("trajectory", "control_points", COUNT, c=True, low=4,
        high=_cproblem.MAX_CONTROL_POINTS),
    Key("trajectory", "refine", REFINEMENT),
    Key("trajectory", "duration", NUMBER, c=True, above=0),
    Key("trajectory", "duration_bounds", BOUNDS, above=0),  # default: the duration, fixed
    Key("trajectory", "free_start", BOOLEAN, c=True),
    Key("trajectory", "free_end", BOOLEAN, c=True),
    Key("trajectory", "locked", NAMES),
    Key("trajectory", "rest_start", BOOLEAN, c=True),
    Key("trajectory", "rest_end", BOOLEAN, c=True),
    Key("trajectory", "passive", STRING, choices=("integrate", "constrain"),
        fallback="integrate"),
    # the C optimizer's default grid (flight_steps 0) has this step too, but
    # the samples of the motion need the number of steps
    Key("trajectory", "integration_step", NUMBER, fallback=0.005, above=0),
    Key("start", "q", JOINTS, fallback=0.0),
    Key("start", "qd", JOINTS),
    Key("goal", "q", JOINTS, fallback=0.0),
    Key("goal", "qd", JOINTS),
    Key("cost", "effort", NUMBER, c=True, low=0),
    Key("cost", "weights", JOINTS, c=True),
    Key("cost", "terminal_weight", JOINTS, c=True, low=0),
    Key("cost", "terminal_target", JOINTS),  # default: the goal's q
    Key("cost", "payload", NUMBER, c=True),
    Key("cost", "passive", NUMBER, c=True, low=0),
    Key("cost", "velocity", JOINTS, c=True, low=0),
    Key("cost", "acceleration", JOINTS, c=True, low=0),
    Key("cost", "jerk", JOINTS, c=True, low=0),
    Key("cost", "duration", NUMBER, c=True, low=0),
    Key("limits", "position", BOOLEAN, c=True),
    # the limits: a given one must be positive; acceleration and jerk have no URDF source
    Key("limits", "velocity", LIMITS, fallback=False, above=0),
    Key("limits", "acceleration", LIMITS, fallback=False, above=0),
    Key("limits", "jerk", LIMITS, fallback=False, above=0),
    Key("limits", "torque", LIMITS, fallback=False, above=0),
    Key("limits", "velocity_scale", NUMBER, fallback=1.0, above=0),
    Key("limits", "acceleration_scale", NUMBER, fallback=1.0, above=0),
    Key("limits", "torque_scale", NUMBER, fallback=1.0, above=0),
    Key("limits", "method", STRING, choices=("hull", "sampled"), c=True),
    Key("limits", "check_points", INTEGER, c=True, low=2, high=100000),
    Key("limits", "refine", BOOLEAN, c=True),
    Key("payload", "link", STRING),
    Key("payload", "mass", NUMBER, c=True, low=0),
    Key("payload", "bounds", BOUNDS, low=0),  # default: [mass, mass], a fixed mass
    Key("payload", "shape", STRING, choices=("point", "plate", "box"), fallback="point"),
    Key("payload", "size", NUMBERS, size=3, low=0, form="[a, b, c]"),
    Key("payload", "offset", NUMBERS, size=3, fallback=(0.0, 0.0, 0.0), form="[x, y, z]"),
    Key("drives", "armature", JOINTS, c=True, low=0),
    Key("drives", "viscous", JOINTS, c=True, low=0),
    Key("drives", "coulomb", JOINTS, c=True, low=0),
    Key("drives", "coulomb_speed", NUMBER, c=True, above=0),
    Key("cartesian", "link", STRING),
    Key("cartesian", "point", NUMBERS, size=3, fallback=(0.0, 0.0, 0.0), form="[x, y, z]"),
    Key("cartesian", "position", NUMBERS, size=3, form="[x, y, z]"),
    Key("cartesian", "rpy", NUMBERS, size=3, form="[roll, pitch, yaw]"),
    Key("cartesian", "axes", STRING, fallback="xyz"),
    Key("cartesian", "rotation_axes", STRING, fallback="xyz"),
    Key("cartesian", "at", INSTANT, choices=("start", "end"), fallback="start", low=0),
    Key("cartesian", "at_fraction", NUMBER, low=0, high=1),
    Key("cartesian", "during", INTERVAL, choices=("all",), fallback="all", low=0),
    Key("cartesian", "during_fraction", INTERVAL, low=0, high=1),
    Key("cartesian", "lower", AXIS_BOUNDS),
    Key("cartesian", "upper", AXIS_BOUNDS),
    Key("cartesian", "tilt", NUMBER, above=0, below=math.pi),
    Key("cartesian", "axis", NUMBERS, size=3, fallback=(0.0, 0.0, 1.0), form="[x, y, z]"),
    Key("cartesian", "up", NUMBERS, size=3, fallback=(0.0, 0.0, 1.0), form="[x, y, z]"),
    Key("loop", "frames", LINKS),
    Key("loop", "axes", STRING, fallback="xyz"),
    Key("loop", "rotation_axes", STRING, fallback="xyz"),
    Key("loop", "tolerance", NUMBER, fallback=1e-6, above=0),
    Key("initial", "control_points", ROWS),
    Key("initial", "primitives", FILE),
    Key("initial", "weights", NUMBERS),
    Key("solver", "tol", NUMBER, c=True, above=0),
    Key("solver", "max_iter", INTEGER, c=True, low=0),
    Key("solver", "max_time", NUMBER, c=True, above=0),
    Key("solver", "print_level", INTEGER, c=True, low=0, high=12),
    Key("solver", "gradient", STRING, choices=("exact", "finite-difference"), c=True),
    Key("solver", "quadrature_points", INTEGER, c=True, low=1,
        high=_cproblem.MAX_GAUSS_POINTS),
    Key("solver", "derivative_test", BOOLEAN, c=True),
    Key("solver", "lbfgs_history", INTEGER, c=True, low=0),
    Key("solver", "hessian", STRING, choices=tuple(_cproblem.HESSIANS), c=True),
    Key("solver", "ipopt", TABLE),
    Key("solver", "starts", INTEGER, fallback=1, low=1),
    Key("solver", "seed", INTEGER, fallback=0, low=0),
    Key("solver", "workers", INTEGER, fallback=0, low=0),  # 0: one per CPU (at most per start)
)
#: [trajectory] refine's keys and their defaults: the relative change of the
#: cost that ends the refinement, the most control points.
REFINE: Dict[str, Any] = {"tol": 0.005, "max_points": _cproblem.MAX_CONTROL_POINTS}
ARRAY_TABLES = ("cartesian", "loop")
#: The keys that name files: paths relative to the problem file.
FILE_KEYS: Tuple[str, ...] = tuple(k.path for keys in TABLES.values() for k in keys.values()
                                   if k.kind == FILE)


def key(table: str, name: str) -> Key:
    """The Key of [table] name (KeyError if there is none)."""
    return TABLES[table][name]


def default(table: str, name: str) -> Any:
    """The default of [table] name (None: none, the key is absent unless given)."""
    return TABLES[table][name].default


def value(spec: Mapping[str, Any], table: str, name: str) -> Any:
    """[table] name of the problem dict `spec`, or its default."""
    return spec.get(table, {}).get(name, default(table, name))


# ---------------------------------------------------------------- the file

def read_toml(path: PathLike) -> Tuple[Dict[str, Any], str]:
    """The dict and the text of a TOML file (problem or sweep); ProblemError
    if it cannot be read or is not TOML."""
    try:
        text = Path(path).read_text()
        return tomllib.loads(text), text
    except OSError as e:
        raise ProblemError(f"{path}: cannot read it ({e.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ProblemError(f"{path}: not valid TOML: {e}") from None


def check_tables(spec: Mapping[str, Any], source: str) -> None:
    """ProblemError for an unknown table or key, or a table that is not one."""
    for table, body in spec.items():
        if table not in TABLES:
            raise ProblemError(f"{source}: unknown table [{table}] (known: "
                               f"{', '.join(TABLES)})")
        if isinstance(body, list) and table not in ARRAY_TABLES:
            raise ProblemError(f"{source}: [[{table}]]: [{table}] is one table, not an array "
                               "of tables")
        for item in body if isinstance(body, list) else [body]:
            if not isinstance(item, Mapping):
                raise ProblemError(f"{source}: [{table}] must be a table")
            for name in item:
                if name not in TABLES[table]:
                    raise ProblemError(f"{source}: unknown key '{name}' in [{table}] "
                                       f"(known: {', '.join(TABLES[table])})")


# ---------------------------------------------------------------- values

_UNSHOWN = object()


class _Wrong(Exception):
    """What is wrong with a value (`what`, e.g. "is not an integer"), and
    which element of it: a joint name or a list index ("" for the whole);
    a `value` of _UNSHOWN: the message is about the element's name."""

    def __init__(self, value: Any, what: str, element: str = "") -> None:
        super().__init__(what)
        self.value, self.what, self.element = value, what, element


class Joints(Tuple[str, ...]):
    """The joint names a problem plans (a model's joint_names) and the
    mimic joints that follow them (Model.mimic_joints), which it does not."""
    mimic: Dict[str, Tuple[str, float, float]]

    def __new__(cls, names: Sequence[str],
                mimic: Optional[Mapping[str, Tuple[str, float, float]]] = None) -> "Joints":
        self = super().__new__(cls, names)
        self.mimic = dict(mimic or {})
        return self


def no_joint_text(joint: str, joints: Sequence[str]) -> str:
    """Why `joint` is not one of `joints`: a mimic joint names its master."""
    mimic = getattr(joints, "mimic", {})
    if joint in mimic:
        master, a, b = mimic[joint]
        rule = f"q = {a:g} q_{master} + {b:g}" if master else f"fixed at {b:g}"
        plan = f"plan '{master}' instead" if master else "it does not move"
        return (f"'{joint}' is a mimic joint: it follows '{master or 'a fixed joint'}' "
                f"({rule}), so a problem does not plan it; {plan}")
    return f"no joint named '{joint}' (joints: {', '.join(joints)})"


def _no_joint(joint: str, joints: Sequence[str], element: str = "") -> _Wrong:
    return _Wrong(_UNSHOWN, no_joint_text(joint, joints), element)


def shown(v: Any) -> str:
    """A value as the problem file writes it (TOML): "a", true, 0.5, [1, 2]."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, float):
        text = repr(v)
        return text if len(text) <= 10 else f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(shown(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{k} = {shown(x)}" for k, x in v.items()) + " }"
    return repr(v)


def _range(k: Key, x: float, element: str = "") -> float:
    for bound, ok, what in ((k.low, lambda b: x >= b, "below the minimum"),
                            (k.above, lambda b: x > b, "not above"),
                            (k.high, lambda b: x <= b, "above the maximum"),
                            (k.below, lambda b: x < b, "not below")):
        if bound is not None and not ok(bound):
            raise _Wrong(x, f"is {what} {shown(bound)}", element)
    return x


def _a_number(k: Key, v: Any, element: str = "") -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _Wrong(v, "is not a number", element)
    if not math.isfinite(v):
        raise _Wrong(v, "is not a finite number", element)
    return _range(k, float(v), element)


def _numbers(k: Key, v: Any, size: int, what: str) -> List[float]:
    if not isinstance(v, list) or (len(v) != size if size else not v):
        raise _Wrong(v, f"is not {what}")
    return [_a_number(k, x, str(i)) for i, x in enumerate(v)]


def _check_integer(k: Key, v: Any, joints: Sequence[str]) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        choices = f" ({' or '.join(shown(c) for c in k.choices)})" if k.choices else ""
        raise _Wrong(v, f"is not an integer{choices}")
    if k.choices and v not in k.choices:
        raise _Wrong(v, f"is not {' or '.join(shown(c) for c in k.choices)}")
    return int(_range(k, v))


def _check_count(k: Key, v: Any, joints: Sequence[str]) -> Union[int, str]:
    if v == "auto":
        return v
    if isinstance(v, bool) or not isinstance(v, int):
        raise _Wrong(v, 'is not an integer or "auto"')
    return int(_range(k, v))


def _check_refinement(k: Key, v: Any, joints: Sequence[str]) -> Dict[str, Any]:
    """The table with REFINE's defaults where it does not give a key."""
    if not isinstance(v, Mapping):
        raise _Wrong(v, "is not a table { tol = ..., max_points = ... }")
    for name in v:
        if name not in REFINE:
            raise _Wrong(_UNSHOWN, f"unknown key (known: {', '.join(REFINE)})", name)
    tol, most = v.get("tol", REFINE["tol"]), v.get("max_points", REFINE["max_points"])
    try:
        most = _check_integer(Key(k.table, k.name, INTEGER, low=4,
                                  high=_cproblem.MAX_CONTROL_POINTS), most, joints)
    except _Wrong as e:
        raise _Wrong(e.value, e.what, "max_points") from None
    return {"tol": _a_number(Key(k.table, k.name, NUMBER, low=0), tol, "tol"),
            "max_points": most}


def _check_string(k: Key, v: Any, joints: Sequence[str]) -> str:
    if not isinstance(v, str) or not v:
        raise _Wrong(v, "is not a file path" if k.kind == FILE else "is not a string")
    if k.choices and v not in k.choices:
        listed = [shown(c) for c in k.choices]
        raise _Wrong(v, f"is not {' or '.join(listed)}" if len(listed) < 3 else
                     f"is not {', '.join(listed[:-1])} or {listed[-1]}")
    return v


def _check_boolean(k: Key, v: Any, joints: Sequence[str]) -> bool:
    if not isinstance(v, bool):
        raise _Wrong(v, "is not a boolean (true or false, without quotes)")
    return v


def _check_joints(k: Key, v: Any, joints: Sequence[str]) -> Dict[int, float]:
    """{joint index: value} of the joints the value sets (all but those a
    table leaves out)."""
    if isinstance(v, Mapping):
        for joint in v:
            if joint not in joints:
                raise _no_joint(joint, joints, joint)
        return {list(joints).index(j): _a_number(k, x, j) for j, x in v.items()}
    if isinstance(v, list):
        if len(v) != len(joints):
            raise _Wrong(v, f"has {len(v)} values, the model has {len(joints)} joints "
                            f"({', '.join(joints)})")
        return {i: _a_number(k, x, joints[i]) for i, x in enumerate(v)}
    x = _a_number(k, v)
    return {i: x for i in range(len(joints))}


def _check_limits(k: Key, v: Any, joints: Sequence[str]) -> Any:
    """true or false, or per joint as _check_joints."""
    if isinstance(v, str):
        raise _Wrong(v, "is not a boolean (true or false, without quotes) or limits per joint")
    return v if isinstance(v, bool) else _check_joints(k, v, joints)


def _check_names(k: Key, v: Any, joints: Sequence[str]) -> List[int]:
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise _Wrong(v, "is not a list of joint names")
    for joint in v:
        if joint not in joints:
            raise _no_joint(joint, joints)
    if len(set(v)) != len(v):
        raise _Wrong(v, "names a joint twice")
    return [list(joints).index(j) for j in v]


def _check_links(k: Key, v: Any, joints: Sequence[str]) -> List[str]:
    """URDF link names; that the model has them is the settings' check."""
    if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
        raise _Wrong(v, "is not a list of URDF link names")
    return list(v)


def _check_numbers(k: Key, v: Any, joints: Sequence[str]) -> List[float]:
    what = f"a list of {k.size} numbers" if k.size else "a list of numbers"
    return _numbers(k, v, k.size, f"{k.form}, {what}" if k.form else what)


def _check_bounds(k: Key, v: Any, joints: Sequence[str]) -> Tuple[float, float]:
    lo, hi = _numbers(k, v, 2, "[min, max]")
    if lo > hi:
        raise _Wrong(v, f"is not [min, max]: its min {shown(lo)} is above its max {shown(hi)}")
    return lo, hi


def _check_rows(k: Key, v: Any, joints: Sequence[str]) -> NDArray[np.float64]:
    if not isinstance(v, list) or not v or not all(isinstance(r, list) for r in v) or \
            len({len(r) for r in v}) != 1:
        raise _Wrong(v, "is not a list of rows of equal length")
    return np.array([[_a_number(k, x, f"{i}.{j}") for j, x in enumerate(r)]
                     for i, r in enumerate(v)])


def _check_table(k: Key, v: Any, joints: Sequence[str]) -> Dict[str, Any]:
    if not isinstance(v, Mapping):
        raise _Wrong(v, "is not a table")
    for name, x in v.items():
        if not isinstance(x, (str, int, float)) or (isinstance(x, float) and
                                                     not math.isfinite(x)):
            raise _Wrong(x, "is not a string, a finite number or a boolean", name)
    return dict(v)


def _check_instant(k: Key, v: Any, joints: Sequence[str]) -> Any:
    """One of the choices, or a time."""
    if isinstance(v, str) and v in k.choices:
        return v
    if isinstance(v, (bool, str)) or not isinstance(v, (int, float)):
        raise _Wrong(v, f"is not {', '.join(shown(c) for c in k.choices)} or a time [s]")
    return _a_number(k, v)


def _check_interval(k: Key, v: Any, joints: Sequence[str]) -> Any:
    """One of the choices, or [t0, t1] with t0 < t1."""
    what = "[t0, t1]" + "".join(f" or {shown(c)}" for c in k.choices)
    if isinstance(v, str):
        if v in k.choices:
            return v
        raise _Wrong(v, f"is not {what}")
    t0, t1 = _numbers(k, v, 2, what)
    if not t0 < t1:
        raise _Wrong(v, "is not [t0, t1] with t0 < t1")
    return t0, t1


def _check_axis_bounds(k: Key, v: Any, joints: Sequence[str]) -> Dict[str, float]:
    if not isinstance(v, Mapping) or not v:
        raise _Wrong(v, "is not a table of bounds by axis, e.g. { z = 0.3 }")
    for axis in v:
        if axis not in ("x", "y", "z"):
            raise _Wrong(_UNSHOWN, "is not an axis x, y or z", axis)
    return {a: _a_number(k, x, a) for a, x in v.items()}


_CHECKERS: Dict[str, Callable[[Key, Any, Sequence[str]], Any]] = {
    NUMBER: lambda k, v, joints: _a_number(k, v), INTEGER: _check_integer,
    BOOLEAN: _check_boolean, STRING: _check_string, FILE: _check_string, JOINTS: _check_joints,
    LIMITS: _check_limits, NAMES: _check_names, LINKS: _check_links, NUMBERS: _check_numbers,
    BOUNDS: _check_bounds, ROWS: _check_rows, TABLE: _check_table, INSTANT: _check_instant,
    INTERVAL: _check_interval, AXIS_BOUNDS: _check_axis_bounds, COUNT: _check_count,
    REFINEMENT: _check_refinement}


def check(k: Key, v: Any, where: str, joints: Sequence[str] = ()) -> Any:
    """The value v of key k checked by its kind's checker, as the settings
    use it: a float, int, bool or str; a per-joint value as {joint index:
    value} of the joints it sets; joint names as indices; numbers and
    bounds as lists; rows as an array. ProblemError otherwise, naming
    `where` (the file, table and key), the element (e.g. the joint), the
    value and what is wrong with it: `lift.toml: [goal] q.knee = 0.5 is
    not a number`."""
    try:
        return _CHECKERS[k.kind](k, v, joints)
    except _Wrong as e:
        element = f".{e.element}" if e.element else ""
        if e.value is _UNSHOWN:
            raise ProblemError(f"{where}{element}: {e.what}") from None
        raise ProblemError(f"{where}{element} = {shown(e.value)} {e.what}") from None


class Values:
    """The values of a problem dict (tables and keys checked by
    check_tables), each checked by check() on `joints` (the model's joint
    names): get() gives a key's value or its default; items() the
    [[cartesian]] entries, each a dict of checked values."""

    def __init__(self, spec: Mapping[str, Any], source: str, joints: Sequence[str]) -> None:
        self.source = source
        self._tables: Dict[str, Dict[str, Any]] = {}
        self._items: Dict[str, List[Dict[str, Any]]] = {}
        for table, body in spec.items():
            if table in ARRAY_TABLES:
                entries = body if isinstance(body, list) else [body]
                self._items[table] = [
                    {name: check(key(table, name), v, self.where(table, name, i), joints)
                     for name, v in item.items()} for i, item in enumerate(entries)]
            else:
                self._tables[table] = {name: check(key(table, name), v, self.where(table, name),
                                                   joints) for name, v in body.items()}

    def where(self, table: str, name: str, item: Optional[int] = None) -> str:
        """"file: [table] name", or "file: [[table]] 2 name" for entry 2."""
        return f"{self.source}: [{table}] {name}" if item is None else \
            f"{self.source}: [[{table}]] {item + 1} {name}"

    def has(self, table: str, name: Optional[str] = None) -> bool:
        """Whether the file gives the table (or its key)."""
        if table in ARRAY_TABLES:
            return bool(self._items.get(table)) and name is None
        return table in self._tables and (name is None or name in self._tables[table])

    def get(self, table: str, name: str) -> Any:
        return self._tables.get(table, {}).get(name, default(table, name))

    def items(self, table: str) -> List[Dict[str, Any]]:
        return self._items.get(table, [])
