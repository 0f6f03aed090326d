"""Dotted keys (`trajectory.duration`, `start.q.knee`,
`cartesian.0.position`) that get and set one key of a problem dict, as
sweeps and the CLI address them, checked against the schema (_schema).

>>> get_key({"goal": {"q": [0.5, -1.0]}}, "goal.q.knee", ("hip", "knee"))
-1.0
"""
from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from ._errors import ProblemError, SweepError
from ._schema import (ARRAY_TABLES, AXIS_BOUNDS, BOUNDS, INTERVAL, JOINTS, LIMITS, LINKS, NAMES,
                      NUMBER, NUMBERS, REFINEMENT, ROWS, TABLE, TABLES, Key, check, key,
                      no_joint_text, shown)

__all__ = ["split_key", "get_key", "set_key", "type_error"]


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
        raise SweepError(f"key '{path}': {no_joint_text(seg, joints)}")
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
    """What is wrong with `value` for the dotted key `path` (None: nothing),
    by the kind's checker: the whole value of a key, or, for a path to an
    element (a joint of a per-joint key, an index of a list), a number.
    Where `scalar` (one value, e.g. of a sweep axis), a list-valued key must
    be addressed by element."""
    table, name, rest = split_key(path)
    k = key(table, name)
    if table in ARRAY_TABLES:
        rest = rest[1:]
    lists = (JOINTS, LIMITS, NAMES, LINKS, NUMBERS, BOUNDS, ROWS, TABLE, INTERVAL, AXIS_BOUNDS)
    if rest and k.kind == TABLE:
        return None  # an option of [solver] ipopt: any value Ipopt takes
    if rest and k.kind == REFINEMENT:
        value, rest = {rest[0]: value}, []
    if rest and k.kind in lists:  # an element: a number (a row of control points: numbers)
        row = k.kind == ROWS and len(rest) == 1
        k = Key(table, name, NUMBERS if row else NUMBER, low=k.low, above=k.above, high=k.high,
                below=k.below)
    elif scalar and k.kind in lists and isinstance(value, (list, Mapping)):
        return (f"{shown(value)}: an axis sets one value: address an element, e.g. "
                f"{path}.{joints[0] if k.per_joint else 0}")
    try:
        check(k, value, "", joints)
    except ProblemError as e:
        return str(e)[len(" = "):] if str(e).startswith(" = ") else str(e).lstrip(".")
    return None
