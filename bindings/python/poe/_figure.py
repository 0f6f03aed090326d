"""What a model draws (poe render): its links, joints, bodies, held objects
and the payload of its problem, from the URDF, the marks of the problem
(_marks), and the URDF a motion is drawn with."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from . import _urdf
from ._geometry import rpy_matrix
from ._marks import Mark, marks
from ._model import Model
from ._motion import Motion, problem_spec

__all__ = ["Body", "Figure", "Held", "Payload", "figure", "model_of"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
PLATE_RADIUS = 0.2  # [m] weight plates on a held rod (at most 1/6 of its length)
RIM = 16  # points on each end circle of a cylinder


@dataclass
class Payload:
    link: str
    points: Array  # (k, 3) in the link frame: 8 box corners, or the centre of a point mass
    point: bool


@dataclass
class Held:
    link: str
    corners: Array  # (8, 3) of the equivalent solid box, in the link frame
    ends: Array     # (2, 3) plate centres of a rod, or (0, 3)
    radius: float   # plate radius [m]


@dataclass
class Body:
    """A URDF primitive (_urdf.Shape) on link `link` (an index of
    Figure.links): the points whose outline is drawn, in the link frame
    (a box's 8 corners, a cylinder's two end circles, a sphere's centre),
    and a sphere's radius [m]."""

    link: int
    kind: str
    points: Array
    radius: float


@dataclass
class Figure:
    """What a model draws: link names (the model's order), segments (parent
    index, child index; none from a link drawn by its bodies), the links at
    a joint (dots; none at a link drawn by its bodies), whether the base is
    fixed, the bodies, each link's side (-1 right, +1 left: one of a
    mirrored pair of links; 0), held objects, the payload and the marks of
    the problem."""

    model: Model
    links: Tuple[str, ...]
    segments: List[Tuple[int, int]]
    dots: List[int]
    base: bool  # a fixed base: drawn on a column down to the ground
    bodies: List[Body] = field(default_factory=list)
    sides: Tuple[int, ...] = ()
    held: List[Held] = field(default_factory=list)
    payload: Optional[Payload] = None
    marks: List[Mark] = field(default_factory=list)


def equivalent_box(inertial: _urdf.Inertial) -> Tuple[Array, Array, Array]:
    """Centre (3,), axes (3, 3) (columns) and edge lengths (3,) of the solid
    box with the link's mass and inertia, in the link frame."""
    ixx, ixy, ixz, iyy, iyz, izz = inertial.inertia
    I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    w, V = np.linalg.eigh(I)
    m = max(inertial.mass, 1e-12)
    edges = np.sqrt(np.maximum(6.0 * (w.sum() - 2.0 * w) / m, 0.0))  # a^2 = 6 (Ib + Ic - Ia) / m
    R = rpy_matrix(inertial.rpy)
    return np.asarray(inertial.xyz, dtype=np.float64), R @ V, edges


CORNERS = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)
                     for sz in (-0.5, 0.5)])


def body(link: int, shape: _urdf.Shape) -> Body:
    """The Body of a URDF primitive: its outline points in the link frame."""
    R, p = rpy_matrix(shape.rpy), np.asarray(shape.xyz, dtype=np.float64)
    if shape.kind == "box":
        local = CORNERS * np.asarray(shape.size)
    elif shape.kind == "cylinder":
        r, length = shape.size
        a = np.linspace(0.0, 2 * math.pi, RIM, endpoint=False)
        ring = np.stack([r * np.cos(a), r * np.sin(a), np.zeros(RIM)], axis=1)
        local = np.vstack([ring + [0, 0, -length / 2], ring + [0, 0, length / 2]])
    else:
        return Body(link, "sphere", p[None, :], float(shape.size[0]))
    return Body(link, shape.kind, local @ R.T + p, 0.0)


def sides(model: Model, links: Tuple[str, ...]) -> Tuple[int, ...]:
    """Each link's side at q = 0: +1 (left, y > 0) or -1 (right) for a link
    whose mirror image in the x-z plane is another link's origin (the arms
    of a humanoid), 0 for the others."""
    O = np.stack([model.frame_pose(np.zeros(model.nq), name)[:3, 3] for name in links])
    span = max(float(np.max(np.ptp(O, axis=0))), 1e-9)
    out = []
    for o in O:
        mirrored = o * [1.0, -1.0, 1.0]
        paired = abs(o[1]) > 1e-3 * span and \
            float(np.min(np.linalg.norm(O - mirrored, axis=1))) < 1e-6 * span
        out.append(int(np.sign(o[1])) if paired else 0)
    return tuple(out)


def figure(model_path: Path, payload: Optional[Dict[str, Any]],
           spec: Optional[Mapping[str, Any]] = None, duration: float = 0.0) -> Figure:
    """The Figure of a URDF, with the [payload] table and the marks of the
    problem dict `spec` (its motion `duration` [s] long) if given."""
    model = Model.from_urdf(model_path)
    try:
        robot = _urdf.parse(model_path.read_bytes(), str(model_path))
    except OSError as e:  # pragma: no cover - Model.from_urdf read it just before
        raise ValueError(f"cannot read {model_path}: {e}") from None
    links = model.link_names
    index = {name: i for i, name in enumerate(links)}
    parents = {j.child: j for j in robot.joints}
    has_child = {j.parent for j in robot.joints}
    massive = {link.name for link in robot.links
               if link.inertial is not None and link.inertial.mass > 0}
    shaped = {link.name for link in robot.links if link.shapes}
    bodies = [body(index[link.name], s) for link in robot.links for s in link.shapes]
    # Virtual links carry no body: massless, inside the tree, behind a moving
    # joint, e.g. the x and z sliders of a planar floating base. Nothing is
    # drawn from them or to them from a massless link, and no dot at them.
    virtual = {j.child for j in robot.joints
               if j.type != "fixed" and j.child not in massive | shaped and j.child in has_child}
    segments = [(index[j.parent], index[j.child]) for j in robot.joints
                if j.parent not in virtual | shaped and not (j.child in virtual
                                                             and j.parent not in massive)]
    dots = [index[j.child] for j in robot.joints if j.type != "fixed"
            and j.child not in virtual | shaped and j.parent not in shaped]
    floating = robot.root not in massive | shaped and any(
        j.child in virtual for j in robot.joints if j.parent == robot.root)
    held = []
    for link in robot.links:
        j = parents.get(link.name)
        if (j is None or j.type != "fixed" or link.name in has_child or link.inertial is None
                or link.inertial.mass <= 0 or link.name in shaped):
            continue
        c, A, e = equivalent_box(link.inertial)
        corners = c + (CORNERS * e) @ A.T
        order = np.argsort(e)[::-1]
        ends = np.zeros((0, 3))
        radius = 0.0
        if e[order[0]] > 4 * max(e[order[1]], 1e-9):  # a rod: plates at its ends
            axis = A[:, order[0]] * e[order[0]] / 2
            ends = np.array([c - axis, c + axis])
            radius = min(PLATE_RADIUS, e[order[0]] / 6)
        held.append(Held(link.name, corners, ends, radius))
    pl = None
    if payload is not None:
        size = payload.get("size", [0.0, 0.0, 0.0])
        offset = np.asarray(payload.get("offset", [0.0, 0.0, 0.0]), dtype=np.float64)
        point = payload.get("shape", "point") == "point"
        pts = offset[None, :] if point else offset + CORNERS * np.asarray(size, dtype=float)
        if payload.get("link") not in index:
            raise ValueError(f"the problem's [payload] link {payload.get('link')!r} is not a "
                             f"link of {model_path}")
        pl = Payload(str(payload["link"]), pts, point)
    return Figure(model, links, segments, dots, not floating, bodies, sides(model, links), held,
                  pl, marks(spec, duration) if spec is not None else [])


def model_of(motion: Motion, model: Optional[PathLike]) -> Tuple[Path, Optional[Dict[str, Any]]]:
    """The URDF to draw `motion` with, and its problem dict (None if not found)."""
    problem = motion.problem_file()
    spec = problem_spec(problem) if problem is not None else None
    if model is not None:
        urdf = Path(model)
    elif spec is not None:
        try:
            urdf = problem.parent / spec["model"]["urdf"]  # type: ignore[union-attr]
        except (KeyError, TypeError):
            raise ValueError(f"{problem}: [model] urdf is missing; pass --model MODEL.urdf") \
                from None
    elif motion.problem:
        raise ValueError(f"{motion.source}: its problem file {motion.problem} is not found "
                         f"(from {os.getcwd()}); pass --model MODEL.urdf")
    else:
        raise ValueError(f"{motion.source}: the result names no problem file; pass "
                         "--model MODEL.urdf")
    return urdf, spec
