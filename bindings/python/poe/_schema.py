"""The problem file (docs/problems.md): its tables and keys, each key's type
and default, the per-joint and file keys, the one TOML reader, and dotted
keys (`trajectory.duration`, `start.q.knee`, `cartesian.0.position`) that
get and set a key of a problem dict, as sweeps address them.

Defaults the C optimizer has come from its defaults functions
(poe_opt_problem_defaults, poe_opt_options_defaults; _cproblem.defaults);
the others are the file format's own, stated here.

>>> key("trajectory", "degree").kind, key("start", "q").per_joint, FILE_KEYS
('integer', True, ('model.urdf', 'initial.primitives'))
>>> get_key({"goal": {"q": [0.5, -1.0]}}, "goal.q.knee", ("hip", "knee"))
-1.0
"""
from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _cproblem
from ._errors import ProblemError, SweepError

__all__ = ["Key", "TABLES", "FILE_KEYS", "key", "default", "read_toml", "check_tables",
           "split_key", "get_key", "set_key", "type_error"]

PathLike = Union[str, "os.PathLike[str]"]

# The kinds of value a key takes.
NUMBER = "number"
INTEGER = "integer"
BOOLEAN = "boolean"
STRING = "string"          # a name, a link or one of `choices`
FILE = "file"              # a path, relative to the problem file
JOINTS = "per-joint"       # a list in joint order, a table by joint name, or one number
NAMES = "joint names"      # a list of joint names
LINKS = "link names"       # a list of URDF link names
NUMBERS = "numbers"        # a list of `size` numbers
ROWS = "rows"              # a list of lists of numbers (control points)
TABLE = "table"            # a table of anything (Ipopt's options)


@dataclass(frozen=True)
class Key:
    """One key of a problem file: its table, name and kind; `size` the
    length of a NUMBERS list; `choices` the values a STRING (or an INTEGER)
    may take; `c` when its default is the C optimizer's, else `fallback`
    (None: the key has no default, it is absent unless given)."""

    table: str
    name: str
    kind: str
    size: int = 0
    choices: Tuple[Any, ...] = ()
    c: bool = False
    fallback: Any = None

    @property
    def per_joint(self) -> bool:
        return self.kind == JOINTS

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
    Key("model", "gravity", NUMBERS, size=3),  # default: the model's, (0, 0, -9.81)
    Key("model", "passive", NAMES),
    Key("trajectory", "degree", INTEGER, choices=(3, 5), c=True),
    Key("trajectory", "control_points", INTEGER, c=True),
    Key("trajectory", "duration", NUMBER, c=True),
    Key("trajectory", "duration_bounds", NUMBERS, size=2),  # default: the duration, fixed
    Key("trajectory", "free_start", BOOLEAN, c=True),
    Key("trajectory", "free_end", BOOLEAN, c=True),
    Key("trajectory", "locked", NAMES),
    Key("trajectory", "rest_start", BOOLEAN, c=True),
    Key("trajectory", "rest_end", BOOLEAN, c=True),
    Key("trajectory", "passive", STRING, choices=("integrate", "constrain"),
        fallback="integrate"),
    # the C optimizer's default grid (flight_steps 0) has this step too, but
    # the samples of the motion need the number of steps
    Key("trajectory", "integration_step", NUMBER, fallback=0.005),
    Key("start", "q", JOINTS, fallback=0.0),
    Key("start", "qd", JOINTS),
    Key("goal", "q", JOINTS, fallback=0.0),
    Key("goal", "qd", JOINTS),
    Key("cost", "effort", NUMBER, c=True),
    Key("cost", "weights", JOINTS, c=True),
    Key("cost", "terminal_weight", JOINTS, c=True),
    Key("cost", "terminal_target", JOINTS),  # default: the goal's q
    Key("cost", "payload", NUMBER, c=True),
    Key("cost", "passive", NUMBER, c=True),
    Key("limits", "position", BOOLEAN, c=True),
    Key("limits", "velocity", BOOLEAN, c=True),
    Key("limits", "torque", BOOLEAN, c=True),
    Key("limits", "check_points", INTEGER, c=True),
    Key("payload", "link", STRING),
    Key("payload", "mass", NUMBER, c=True),
    Key("payload", "bounds", NUMBERS, size=2),  # default: [mass, mass], a fixed mass
    Key("payload", "shape", STRING, choices=("point", "plate", "box"), fallback="point"),
    Key("payload", "size", NUMBERS, size=3),
    Key("payload", "offset", NUMBERS, size=3, fallback=(0.0, 0.0, 0.0)),
    Key("drives", "armature", JOINTS, c=True),
    Key("drives", "viscous", JOINTS, c=True),
    Key("drives", "coulomb", JOINTS, c=True),
    Key("drives", "coulomb_speed", NUMBER, c=True),
    Key("cartesian", "link", STRING),
    Key("cartesian", "point", NUMBERS, size=3, fallback=(0.0, 0.0, 0.0)),
    Key("cartesian", "position", NUMBERS, size=3),
    Key("cartesian", "rpy", NUMBERS, size=3),
    Key("cartesian", "axes", STRING, fallback="xyz"),
    Key("cartesian", "rotation_axes", STRING, fallback="xyz"),
    Key("cartesian", "at", STRING, choices=("start", "end"), fallback="start"),
    Key("loop", "frames", LINKS),
    Key("loop", "axes", STRING, fallback="xyz"),
    Key("loop", "rotation_axes", STRING, fallback="xyz"),
    Key("loop", "tolerance", NUMBER, fallback=1e-6),
    Key("initial", "control_points", ROWS),
    Key("initial", "primitives", FILE),
    Key("initial", "weights", NUMBERS),
    Key("solver", "tol", NUMBER, c=True),
    Key("solver", "max_iter", INTEGER, c=True),
    Key("solver", "max_time", NUMBER, c=True),
    Key("solver", "print_level", INTEGER, c=True),
    Key("solver", "gradient", STRING, choices=("exact", "finite-difference"), c=True),
    Key("solver", "quadrature_points", INTEGER, c=True),
    Key("solver", "derivative_test", BOOLEAN, c=True),
    Key("solver", "lbfgs_history", INTEGER, c=True),
    Key("solver", "hessian", STRING, choices=tuple(_cproblem.HESSIANS), c=True),
    Key("solver", "ipopt", TABLE),
)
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
        for item in body if isinstance(body, list) else [body]:
            if not isinstance(item, Mapping):
                raise ProblemError(f"{source}: [{table}] must be a table")
            for name in item:
                if name not in TABLES[table]:
                    raise ProblemError(f"{source}: unknown key '{name}' in [{table}] "
                                       f"(known: {', '.join(TABLES[table])})")


# ---------------------------------------------------------------- dotted keys

def split_key(path: str) -> Tuple[str, str, List[str]]:
    """'start.q.knee' -> ('start', 'q', ['knee']), checked against the
    schema; 'cartesian.0.position' -> ('cartesian', 'position', ['0'] +
    rest) with the index first. SweepError for a key that is not one."""
    parts = path.split(".")
    if any(not p for p in parts) or len(parts) < 2:
        raise SweepError(f"key '{path}': expected TABLE.KEY[.ELEMENT...], e.g. "
                         "trajectory.duration or start.q.knee")
    table = parts[0]
    if table not in TABLES:
        raise SweepError(f"key '{path}': unknown table [{table}] (known: {', '.join(TABLES)})")
    if table in ARRAY_TABLES:
        if len(parts) < 3 or not parts[1].isdigit():
            raise SweepError(f"key '{path}': [[{table}]] entries are numbered from 0, e.g. "
                             f"{table}.0.position.2")
        name, rest = parts[2], [parts[1]] + parts[3:]
    else:
        name, rest = parts[1], parts[2:]
    if name not in TABLES[table]:
        raise SweepError(f"key '{path}': unknown key '{name}' in [{table}] (known: "
                         f"{', '.join(TABLES[table])})")
    return table, name, rest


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


def _container(spec: Dict[str, Any], path: str, create: bool) -> Tuple[Any, Key, List[str]]:
    """The table holding the key of `path` (created if missing and
    `create`; None if missing), the Key, and the element segments."""
    table, name, rest = split_key(path)
    if table in ARRAY_TABLES:
        items = spec.get(table, [])
        if isinstance(items, Mapping):
            items = spec[table] = [items]
        return items[_index(path, rest[0], len(items))], key(table, name), rest[1:]
    if table not in spec:
        if not create:
            return None, key(table, name), rest
        spec[table] = {}
    return spec[table], key(table, name), rest


def set_key(spec: Dict[str, Any], path: str, value: Any,
            joints: Optional[Sequence[str]] = None) -> None:
    """Sets the problem key `path` (dotted: TABLE.KEY, then elements: a joint
    name or index of a per-joint key, an index into a list, a key of a table)
    in the problem dict `spec`, in place. Missing tables are created; a
    per-joint value given as one number becomes a list before one joint of
    it is set; `cost.terminal_target.J` on a problem without one starts from
    the goal. `joints` (the model's joint names) is needed for joint names."""
    where, k, rest = _container(spec, path, create=True)
    if not rest:
        where[k.name] = value
        return
    if k.per_joint:
        if len(rest) != 1:
            raise SweepError(f"key '{path}': {k.path} takes one joint")
        j = _joint(path, rest[0], joints)
        names = list(joints or ())
        cur = where.get(k.name)
        if cur is None and k.path == "cost.terminal_target":
            cur = [get_key(spec, f"goal.q.{n}", joints, 0.0) for n in names]
        if cur is None:
            where[k.name] = {names[j]: value}
        elif isinstance(cur, Mapping):
            cur[names[j]] = value
        else:
            cur = list(cur) if isinstance(cur, list) else [cur] * len(names)
            if len(cur) != len(names):
                raise SweepError(f"key '{path}': the problem's {k.path} has {len(cur)} "
                                 f"values, the model {len(names)} joints")
            cur[j] = value
            where[k.name] = cur
        return
    cur, seg = where, k.name
    for nxt in rest:
        child = cur.get(seg) if isinstance(cur, Mapping) else cur[seg]
        if child is None and k.kind == TABLE:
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
        where, k, rest = _container(dict(spec), path, create=False)
    except (IndexError, SweepError):
        return default
    if where is None or k.name not in where:
        return default
    cur = where[k.name]
    if k.per_joint and rest:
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


def type_error(path: str, value: Any, joints: Sequence[str], scalar: bool) -> Optional[str]:
    """What is wrong with `value` for the key `path` (None: nothing): a
    string, a boolean, an integer or, where `scalar` (one value, e.g. of an
    axis), a finite number, as the key's kind needs."""
    table, name, rest = split_key(path)
    k = key(table, name)
    if k.kind in (STRING, FILE):
        ok, what = isinstance(value, str), "a string"
    elif k.kind == BOOLEAN:
        ok, what = isinstance(value, bool), "true or false"
    elif k.kind == INTEGER:
        ok, what = isinstance(value, int) and not isinstance(value, bool), "an integer"
    elif scalar:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and \
            math.isfinite(value)
        what = "a finite number"
        if not ok and isinstance(value, (list, Mapping)):
            what += (" (an axis sets one value: address an element, e.g. "
                     f"{path}.{joints[0] if k.per_joint else 0})")
    else:
        return None  # lists and tables: the problem checks them
    return None if ok else f"{value!r}, expected {what}"
