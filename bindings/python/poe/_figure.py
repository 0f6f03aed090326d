"""What a model draws (poe render): its links, joints, held objects and the
payload of its problem, from the URDF, and the URDF a motion is drawn with."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from . import _urdf
from ._geometry import rpy_matrix
from ._model import Model
from ._motion import Motion, problem_spec

__all__ = ["Figure", "Held", "Payload", "figure", "model_of"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
PLATE_RADIUS = 0.2  # [m] weight plates on a held rod (at most 1/6 of its length)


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
class Figure:
    """What a model draws: link names (the model's order), segments (parent
    index, child index), the links at a joint (dots), whether the base is
    fixed, held objects, the payload."""

    model: Model
    links: Tuple[str, ...]
    segments: List[Tuple[int, int]]
    dots: List[int]
    base: bool  # a fixed base: drawn on a column down to the ground
    held: List[Held] = field(default_factory=list)
    payload: Optional[Payload] = None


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


def figure(model_path: Path, payload: Optional[Dict[str, Any]]) -> Figure:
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
    # Virtual links carry no body: massless, inside the tree, behind a moving
    # joint, e.g. the x and z sliders of a planar floating base. Nothing is
    # drawn from them or to them from a massless link, and no dot at them.
    virtual = {j.child for j in robot.joints
               if j.type != "fixed" and j.child not in massive and j.child in has_child}
    segments = [(index[j.parent], index[j.child]) for j in robot.joints
                if j.parent not in virtual and not (j.child in virtual
                                                    and j.parent not in massive)]
    dots = [index[j.child] for j in robot.joints if j.type != "fixed"
            and j.child not in virtual]
    floating = robot.root not in massive and any(
        j.child in virtual for j in robot.joints if j.parent == robot.root)
    held = []
    for link in robot.links:
        j = parents.get(link.name)
        if (j is None or j.type != "fixed" or link.name in has_child or link.inertial is None
                or link.inertial.mass <= 0):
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
    return Figure(model, links, segments, dots, not floating, held, pl)


def model_of(motion: Motion, model: Optional[PathLike]) -> Tuple[Path, Optional[Dict[str, Any]]]:
    """The URDF to draw `motion` with, and the [payload] table if drawn."""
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
    payload = spec.get("payload") if spec is not None and motion.payload > 0 else None
    return urdf, payload
