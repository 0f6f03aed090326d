"""URDF reader: the kinematic and inertial part of a URDF, fully validated.

The XML is parsed by the standard library's expat binding (line numbers kept
for the messages; expat >= 2.4 refuses entity-expansion bombs, and external
entities are never fetched). Read: <robot name>, every <link> with its
<inertial> (origin xyz/rpy, mass, full inertia tensor) and every <joint> with
type, parent, child, origin xyz/rpy, axis, limit, dynamics and mimic
(joint, multiplier 1 and offset 0 by default). The box, cylinder and
sphere primitives of <visual> (else <collision>) are read for drawing
(meshes are not). Ignored: material, transmission, gazebo and all other
elements.

Checked, each failure a ModelError naming the element, its line and the
problem: XML syntax; the root element; required elements and attributes
(as urdfdom requires them); numbers (count, syntax, finite); duplicate names
and duplicate sub-elements; joint types (floating and planar are not
supported); parent and child links defined; every link the child of at most
one joint; exactly one root; no cycles; mass >= 0; limits (lower <= upper,
velocity and effort >= 0); mimic joints form no cycle (couplings()
resolves chains of them). A <mimic> on a fixed joint is ignored (reduced
URDFs keep those of the joints they fixed), and one naming a joint the
URDF does not define is dropped with a ModelWarning (the joint is read as
independent, as Pinocchio reads every mimic joint by default). Whether an inertia tensor is
physical is checked by the C core when the model is built
(poe_inertia_from_com).

Defaults follow the URDF specification: origin 0, axis (1, 0, 0), limit
lower/upper 0 when <limit> is present without them. Where the URDF says
nothing poe uses "no limit": a revolute or prismatic joint without <limit>
has +-inf position limits, a missing velocity or effort is inf, and so is a
velocity or effort of 0 (URDF files use 0 for "unspecified"; poe's models
need limits > 0). Continuous joints have +-inf position limits whatever
<limit> says.
"""
from __future__ import annotations

import math
import sys
import warnings
import xml.parsers.expat
from dataclasses import dataclass, field, replace
from typing import Dict, List, Optional, Sequence, Tuple

from ._errors import ModelError, ModelWarning

Vec3 = Tuple[float, float, float]

DOF_TYPES = ("revolute", "continuous", "prismatic")
JOINT_TYPES = DOF_TYPES + ("fixed",)
UNSUPPORTED_TYPES = ("floating", "planar")


@dataclass
class _Node:
    tag: str
    attrib: Dict[str, str]
    line: int
    children: List["_Node"] = field(default_factory=list)

    def all(self, tag: str) -> List["_Node"]:
        return [c for c in self.children if c.tag == tag]


@dataclass(frozen=True)
class Inertial:
    """<inertial>: mass [kg], centre-of-mass frame origin xyz [m] / rpy [rad]
    in the link frame, inertia about the centre of mass in that frame
    (ixx, ixy, ixz, iyy, iyz, izz) [kg m^2]."""

    mass: float
    xyz: Vec3
    rpy: Vec3
    inertia: Tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Shape:
    """A <visual> or <collision> primitive, for drawing: kind "box" (size:
    the edge lengths), "cylinder" (radius, length; along z) or "sphere"
    (radius) [m], at the origin xyz/rpy in the link frame."""

    kind: str
    size: Tuple[float, ...]
    xyz: Vec3
    rpy: Vec3


@dataclass(frozen=True)
class Link:
    """A URDF link: its <inertial> (None: massless) and the primitives of
    its <visual> elements, else of its <collision> ones (meshes are not
    read)."""

    name: str
    inertial: Optional[Inertial]
    line: int
    shapes: Tuple[Shape, ...] = ()


@dataclass(frozen=True)
class Mimic:
    """<mimic>: the joint follows `joint`, q = multiplier q_joint + offset."""

    joint: str
    multiplier: float
    offset: float
    line: int


@dataclass(frozen=True)
class Joint:
    """A URDF joint; axis is normalized; limits as described in the module
    docstring; damping [N m s/rad or N s/m] and friction [N m or N] from
    <dynamics> (0 if absent); the <mimic> it has, if any."""

    name: str
    type: str
    parent: str
    child: str
    xyz: Vec3
    rpy: Vec3
    axis: Vec3
    lower: float
    upper: float
    velocity: float
    effort: float
    damping: float
    friction: float
    line: int
    mimic: Optional[Mimic] = None


@dataclass(frozen=True)
class Robot:
    """A validated URDF tree. links: root first, then depth-first in document
    order; joints: the same order (each joint after the joint of its parent
    link)."""

    name: str
    source: str
    root: str
    links: Tuple[Link, ...]
    joints: Tuple[Joint, ...]


def _parse_xml(text: "str | bytes", source: str) -> _Node:
    parser = xml.parsers.expat.ParserCreate()
    stack: List[_Node] = []
    top: List[_Node] = []

    def start(tag: str, attrib: Dict[str, str]) -> None:
        node = _Node(tag, attrib, parser.CurrentLineNumber)
        (stack[-1].children if stack else top).append(node)
        stack.append(node)

    def end(tag: str) -> None:
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as e:
        raise ModelError(f"{source}: URDF is not well-formed XML: {e}") from None
    return top[0]


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, node: _Node, what: str) -> "ModelError":
        return self.fail_at(node.line, what)

    def fail_at(self, line: int, what: str) -> "ModelError":
        return ModelError(f"{self.source}, line {line}: {what}")

    def where(self, node: _Node, owner: str) -> str:
        return f"{owner}: <{node.tag}>"

    def one(self, parent: _Node, tag: str, owner: str, required: bool = False) -> Optional[_Node]:
        found = parent.all(tag)
        if len(found) > 1:
            raise self.fail(found[1], f"{owner}: more than one <{tag}>")
        if not found:
            if required:
                raise self.fail(parent, f"{owner}: missing <{tag}>")
            return None
        return found[0]

    def numbers(self, node: _Node, attr: str, count: int, owner: str,
                default: Optional[Sequence[float]] = None) -> Tuple[float, ...]:
        text = node.attrib.get(attr)
        if text is None:
            if default is None:
                raise self.fail(node, f"{owner}: <{node.tag}> has no '{attr}' attribute")
            return tuple(float(x) for x in default)
        parts = text.split()
        if len(parts) != count:
            raise self.fail(node, f"{owner}: <{node.tag} {attr}=\"{text}\"> needs {count} "
                                  f"number{'s' if count > 1 else ''}, got {len(parts)}")
        values = []
        for p in parts:
            try:
                values.append(float(p))
            except ValueError:
                raise self.fail(node, f"{owner}: <{node.tag} {attr}=\"{text}\">: '{p}' is not "
                                      "a number") from None
        if not all(math.isfinite(v) for v in values):
            raise self.fail(node, f"{owner}: <{node.tag} {attr}=\"{text}\"> is not finite")
        return tuple(values)

    def number(self, node: _Node, attr: str, owner: str,
               default: Optional[float] = None) -> float:
        return self.numbers(node, attr, 1, owner, None if default is None else (default,))[0]

    def origin(self, parent: _Node, owner: str) -> Tuple[Vec3, Vec3]:
        o = self.one(parent, "origin", owner)
        if o is None:
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        xyz = self.numbers(o, "xyz", 3, owner, (0, 0, 0))
        rpy = self.numbers(o, "rpy", 3, owner, (0, 0, 0))
        return xyz, rpy  # type: ignore[return-value]

    def name(self, node: _Node, kind: str) -> str:
        name = node.attrib.get("name")
        if not name:
            raise self.fail(node, f"<{kind}> without a name")
        return name

    def link(self, node: _Node) -> Link:
        name = self.name(node, "link")
        owner = f"link '{name}'"
        el = self.one(node, "inertial", owner)
        inertial = None
        if el is not None:
            owner_i = f"{owner} <inertial>"
            xyz, rpy = self.origin(el, owner_i)
            mass_el = self.one(el, "mass", owner_i, required=True)
            assert mass_el is not None
            mass = self.number(mass_el, "value", owner_i)
            if mass < 0:
                raise self.fail(mass_el, f"{owner}: negative mass {mass:g} kg")
            inertia_el = self.one(el, "inertia", owner_i, required=True)
            assert inertia_el is not None
            tensor = tuple(self.number(inertia_el, a, owner_i)
                           for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
            inertial = Inertial(mass, xyz, rpy, tensor)  # type: ignore[arg-type]
        shapes = self.shapes(node, owner, "visual") or self.shapes(node, owner, "collision")
        return Link(name, inertial, node.line, shapes)

    def shapes(self, node: _Node, owner: str, tag: str) -> Tuple[Shape, ...]:
        """The box, cylinder and sphere primitives of the link's <tag>s."""
        out = []
        for el in node.all(tag):
            geometry = self.one(el, "geometry", f"{owner} <{tag}>")
            if geometry is None:
                continue
            xyz, rpy = self.origin(el, f"{owner} <{tag}>")
            for g in geometry.children:
                what = f"{owner} <{tag}>"
                if g.tag == "box":
                    size = self.numbers(g, "size", 3, what)
                elif g.tag == "cylinder":
                    size = (self.number(g, "radius", what), self.number(g, "length", what))
                elif g.tag == "sphere":
                    size = (self.number(g, "radius", what),)
                else:  # a mesh: not read
                    continue
                if min(size) < 0:
                    raise self.fail(g, f"{what}: <{g.tag}> has a negative size")
                out.append(Shape(g.tag, size, xyz, rpy))
        return tuple(out)

    def joint(self, node: _Node, links: Dict[str, Link]) -> Joint:
        name = self.name(node, "joint")
        owner = f"joint '{name}'"
        jtype = node.attrib.get("type")
        if jtype is None:
            raise self.fail(node, f"{owner} has no type")
        if jtype in UNSUPPORTED_TYPES:
            raise self.fail(node, f"{owner}: joint type '{jtype}' is not supported (poe models are "
                                  "fixed-base trees of revolute, continuous, prismatic and fixed "
                                  "joints)")
        if jtype not in JOINT_TYPES:
            raise self.fail(node, f"{owner}: unknown joint type '{jtype}' (URDF types: "
                                  f"{', '.join(JOINT_TYPES + UNSUPPORTED_TYPES)})")
        ends = []
        for tag in ("parent", "child"):
            el = self.one(node, tag, owner, required=True)
            assert el is not None
            link = el.attrib.get("link")
            if not link:
                raise self.fail(el, f"{owner}: <{tag}> has no 'link' attribute")
            if link not in links:
                raise self.fail(el, f"{owner}: {tag} link '{link}' is not defined")
            ends.append(link)
        parent, child = ends
        if parent == child:
            raise self.fail(node, f"{owner}: link '{parent}' is its own parent (a cycle)")
        xyz, rpy = self.origin(node, owner)
        axis: Vec3 = (1.0, 0.0, 0.0)
        axis_el = self.one(node, "axis", owner)
        if axis_el is not None and jtype != "fixed":
            a = self.numbers(axis_el, "xyz", 3, owner, (1, 0, 0))
            norm = math.sqrt(sum(x * x for x in a))
            if not norm > 1e-12:
                raise self.fail(axis_el, f"{owner}: zero axis")
            axis = (a[0] / norm, a[1] / norm, a[2] / norm)
        inf = math.inf
        lower, upper, velocity, effort = -inf, inf, inf, inf
        limit = self.one(node, "limit", owner)
        if limit is not None and jtype != "fixed":
            velocity = self.number(limit, "velocity", owner, inf)
            effort = self.number(limit, "effort", owner, inf)
            for value, what in ((velocity, "velocity"), (effort, "effort")):
                if value < 0:
                    raise self.fail(limit, f"{owner}: negative {what} limit {value:g}")
            velocity = velocity or inf  # 0: unspecified
            effort = effort or inf
            if jtype != "continuous":
                lower = self.number(limit, "lower", owner, 0.0)
                upper = self.number(limit, "upper", owner, 0.0)
                if lower > upper:
                    raise self.fail(limit, f"{owner}: lower limit {lower:g} > upper limit "
                                           f"{upper:g}")
        damping = friction = 0.0
        dyn = self.one(node, "dynamics", owner)
        if dyn is not None:
            damping = self.number(dyn, "damping", owner, 0.0)
            friction = self.number(dyn, "friction", owner, 0.0)
            for value, what in ((damping, "damping"), (friction, "friction")):
                if value < 0:
                    raise self.fail(dyn, f"{owner}: negative {what} {value:g}")
        mimic = None
        el = self.one(node, "mimic", owner)
        if el is not None and jtype != "fixed":  # a fixed joint does not move: nothing to follow
            master = el.attrib.get("joint")
            if not master:
                raise self.fail(el, f"{owner}: <mimic> has no 'joint' attribute")
            if master == name:
                raise self.fail(el, f"{owner}: mimics itself")
            mimic = Mimic(master, self.number(el, "multiplier", owner, 1.0),
                          self.number(el, "offset", owner, 0.0), el.line)
        return Joint(name, jtype, parent, child, xyz, rpy, axis,
                     lower, upper, velocity, effort, damping, friction, node.line, mimic)


def parse(text: "str | bytes", source: str = "<string>") -> Robot:
    """Parses and validates URDF text; `source` names it in messages."""
    root = _parse_xml(text, source)
    r = _Reader(source)
    if root.tag != "robot":
        hint = " (a xacro file? expand it with xacro first)" if ":" in root.tag else ""
        raise r.fail(root, f"root element is <{root.tag}>, expected <robot>{hint}")
    xacro = [c for c in root.children if c.tag.startswith("xacro:")]
    if xacro:
        raise r.fail(xacro[0], f"<{xacro[0].tag}>: xacro macros are not URDF; expand the file "
                               "with xacro first")
    robot_name = root.attrib.get("name", "robot")

    links: Dict[str, Link] = {}
    for node in root.all("link"):
        link = r.link(node)
        if link.name in links:
            raise r.fail(node, f"link '{link.name}' defined twice (first on line "
                               f"{links[link.name].line})")
        links[link.name] = link
    if not links:
        raise r.fail(root, "URDF has no <link>")

    joints: Dict[str, Joint] = {}
    parent_joint: Dict[str, Joint] = {}
    children: Dict[str, List[Joint]] = {name: [] for name in links}
    for node in root.all("joint"):
        joint = r.joint(node, links)
        if joint.name in joints:
            raise r.fail(node, f"joint '{joint.name}' defined twice (first on line "
                               f"{joints[joint.name].line})")
        joints[joint.name] = joint
        if joint.child in parent_joint:
            other = parent_joint[joint.child]
            raise r.fail(node, f"link '{joint.child}' is the child of two joints, '{other.name}' "
                               f"(line {other.line}) and '{joint.name}' (a URDF is a tree: every "
                               "link has at most one parent joint)")
        parent_joint[joint.child] = joint
        children[joint.parent].append(joint)

    roots = [name for name in links if name not in parent_joint]
    if len(roots) > 1:
        raise ModelError(f"{source}: several root links ({', '.join(repr(n) for n in roots)}); a "
                         "URDF has exactly one link that is no joint's child")
    # Depth-first from the root, children in document order.
    order: List[Joint] = []
    stack = list(reversed(children[roots[0]])) if roots else []
    while stack:
        joint = stack.pop()
        order.append(joint)
        stack.extend(reversed(children[joint.child]))
    reached = {roots[0]} if roots else set()
    reached.update(j.child for j in order)
    if len(reached) < len(links):
        start = next(name for name in links if name not in reached)
        cycle = [start]
        while True:
            up = parent_joint[cycle[-1]].parent
            if up in cycle:
                cycle = cycle[cycle.index(up):] + [up]
                break
            cycle.append(up)
        raise ModelError(f"{source}: the joints form a cycle: "
                         + " <- ".join(repr(n) for n in cycle)
                         + ("" if roots else " (and there is no root link)"))
    for k, joint in enumerate(order):
        m = joint.mimic
        if m is not None and m.joint not in joints:
            warnings.warn(f"{source}, line {m.line}: joint '{joint.name}' mimics joint "
                          f"'{m.joint}', which the URDF does not define: read as an independent "
                          "joint", ModelWarning, stacklevel=caller_level())
            order[k] = replace(joint, mimic=None)
    link_order = [links[roots[0]]] + [links[j.child] for j in order]
    robot = Robot(robot_name, source, roots[0], tuple(link_order), tuple(order))
    couplings(robot)  # refuses cycles of mimic joints
    return robot


def couplings(robot: Robot) -> Dict[str, Tuple[str, float, float]]:
    """Each mimic joint's coupling to the joint that drives it, q_mimic =
    multiplier q_master + offset, with chains resolved (a mimic of a mimic
    follows the first joint that mimics nothing): mimic name -> (master,
    multiplier, offset). A master that is a fixed joint stays at 0, so its
    mimic stays at its offset: ("", 0, offset). ModelError for a cycle of
    mimic joints."""
    by_name = {j.name: j for j in robot.joints}
    out: Dict[str, Tuple[str, float, float]] = {}
    for joint in robot.joints:
        if joint.mimic is None:
            continue
        a, b, seen, j = 1.0, 0.0, [joint.name], joint
        while j.mimic is not None:
            # q_j = mult q_next + off, so q = a q_j + b = (a mult) q_next + (a off + b)
            a, b = a * j.mimic.multiplier, a * j.mimic.offset + b
            j = by_name[j.mimic.joint]
            if j.name in seen:
                cycle = seen[seen.index(j.name):] + [j.name]
                raise ModelError(f"{robot.source}, line {joint.mimic.line}: the mimic joints "
                                 "form a cycle: " + " -> ".join(repr(n) for n in cycle))
            seen.append(j.name)
        out[joint.name] = ("", 0.0, b) if j.type == "fixed" else (j.name, a, b)
    return out


def caller_level() -> int:
    """The stacklevel of warnings.warn that names the first caller outside
    the package (the user's call), wherever in the package it is issued."""
    level, frame = 1, sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").startswith("poe."):
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return level
