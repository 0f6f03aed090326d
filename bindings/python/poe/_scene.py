"""The 3D scene of poe render and how it is seen: the points of every
figure at the frame times, the view (the motion's principal plane, or a
named one), the floor, and the camera that fits everything in a box."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from ._figure import Figure
from ._motion import Motion

__all__ = ["VIEWS", "Camera", "Scene", "Stage", "scene", "screen_axes", "stage", "view_axes"]

Array = NDArray[np.float64]
SHIFT = 4  # sub-pixel bits of cv2 coordinates: smooth motion
ONE = 1 << SHIFT

#: View name -> (azimuth, elevation) [deg] of the viewer, seen from the base
#: origin: side looks along +y (x right, z up), front along -x (y right),
#: top down (x right, y up), iso from (1, -1, 1).
VIEWS: Dict[str, Tuple[float, float]] = {
    "side": (-90.0, 0.0), "front": (0.0, 0.0), "top": (-90.0, 90.0),
    "iso": (-45.0, math.degrees(math.atan(1 / math.sqrt(2)))),
}
#: A view direction this close to vertical [deg] is the top view.
SNAP = 20.0
#: A base axis along which the points vary at most this many times the least
#: variance (along the principal normal) is the normal instead: a front or
#: side view where the motion's plane is nearly one.
AXIS_PREFERENCE = 2.0


@dataclass
class Scene:
    """One motion's 3D points at the frame times: link origins (F, L, 3),
    payload points (F, k, 3), held objects (F, 10, 3) and bodies (F, k, 3)
    each, the trail link's index."""

    motion: Motion
    figure: Figure
    times: Array
    effort: Array
    origins: Array
    payload: Optional[Array]
    held: List[Array]
    bodies: List[Array]
    trail: Optional[int]


def scene(motion: Motion, figure: Figure, times: Array, trail: Optional[str]) -> Scene:
    """The Scene of `motion` drawn as `figure` at `times`; `trail`: a link
    name, "" for the payload's link (else the last link), None: none. All
    frame poses come from one batched Model.frame_pose call per link."""
    model = figure.model
    if motion.joint_names != model.joint_names:
        raise ValueError(f"{motion.source}: the motion's joints ({', '.join(motion.joint_names)}) "
                         f"are not the model's ({', '.join(model.joint_names)}): pass the "
                         "right --model")
    q, effort = motion.at(times)
    poses = {name: model.frame_pose(q, name) for name in figure.links}
    origins = np.stack([poses[name][:, :3, 3] for name in figure.links], axis=1)

    def attached(link: str, pts: Array) -> Array:
        H = poses[link]
        return np.einsum("fij,kj->fki", H[:, :3, :3], pts) + H[:, None, :3, 3]

    payload = None
    if figure.payload is not None and motion.payload > 0:
        payload = attached(figure.payload.link, figure.payload.points)
    held = [attached(h.link, np.vstack([h.corners, h.ends])) for h in figure.held]
    bodies = [attached(figure.links[b.link], b.points) for b in figure.bodies]
    ti = None
    if trail is not None:
        name = trail or (figure.payload.link if figure.payload is not None else figure.links[-1])
        if name not in figure.links:
            raise ValueError(f"--trail: no link named {name!r} in the model (links: "
                             f"{', '.join(figure.links)})")
        ti = figure.links.index(name)
    return Scene(motion, figure, times, effort, origins, payload, held, bodies, ti)


def view_axes(view: str) -> Array:
    """(2, 3): the screen's right and up directions in the base frame of a
    named view."""
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}, expected auto or one of {', '.join(VIEWS)}")
    az, el = (math.radians(a) for a in VIEWS[view])
    right = [-math.sin(az), math.cos(az), 0.0]
    up = [-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)]
    return np.array([right, up])


def screen_axes(toward: Array) -> Array:
    """(2, 3): right and up of the view from the unit direction `toward`
    (from the scene to the viewer), z up on the screen; from above (or
    below), x right."""
    if abs(toward[2]) > math.cos(math.radians(SNAP)):
        return view_axes("top")
    right = np.cross([0.0, 0.0, 1.0], toward)
    right /= np.linalg.norm(right)
    return np.array([right, np.cross(toward, right)])


def principal_view(scenes: Sequence[Scene]) -> Array:
    """The view of the motions' principal plane: its normal is the direction
    in which the link origins vary least over the motions (the smallest
    principal component), or the base axis along which they vary least if
    that is at most AXIS_PREFERENCE times as much. The viewer is on the
    side the links reach toward from the base, e.g. in front of a humanoid
    raising its arm; if neither, the side of (1, -1, 1) (the named views')."""
    P = np.vstack([s.origins.reshape(-1, 3) for s in scenes])
    C = np.cov((P - P.mean(axis=0)).T)
    w, V = np.linalg.eigh(C)
    n = V[:, 0]
    k = int(np.argmin(np.diag(C)))
    if C[k, k] <= AXIS_PREFERENCE * max(w[0], 1e-12 * w[2]):
        n = np.eye(3)[k]
    span = max(float(np.max(np.ptp(P, axis=0))), 1e-9)
    reach = float(n @ (P.mean(axis=0) - scenes[0].origins[0, 0]))
    sign = np.sign(reach) if abs(reach) > 0.02 * span else np.sign(n @ [1.0, -1.0, 1.0]) or 1.0
    return screen_axes(n * sign)


def floor(scenes: Sequence[Scene]) -> Tuple[float, Array]:
    """The ground height z_g = min(0, lowest point) and the floor rectangle
    (4, 3) under everything drawn (its xy box, padded), at z_g."""
    P = all_points(scenes)
    zg = min(0.0, float(np.min(P[:, 2])))
    lo, hi = P[:, :2].min(axis=0), P[:, :2].max(axis=0)
    pad = 0.1 * max(float(np.max(hi - lo)), 0.1)
    (x0, y0), (x1, y1) = lo - pad, hi + pad
    return zg, np.array([[x0, y0, zg], [x1, y0, zg], [x1, y1, zg], [x0, y1, zg]])


def all_points(scenes: Sequence[Scene]) -> Array:
    """Every 3D point drawn, (k, 3)."""
    pts = [s.origins.reshape(-1, 3) for s in scenes]
    pts += [s.payload.reshape(-1, 3) for s in scenes if s.payload is not None]
    pts += [P.reshape(-1, 3) for s in scenes for P in s.held + s.bodies]
    pts += [m.points for s in scenes for m in s.figure.marks]
    return np.vstack(pts)


def _radius(scenes: Sequence[Scene]) -> float:
    """The largest round thing drawn around a point [m]: plates, spheres."""
    return max([h.radius for s in scenes for h in s.figure.held] +
               [b.radius for s in scenes for b in s.figure.bodies] + [0.0])


@dataclass
class Camera:
    """Screen coordinates [m] -> pixels: u = ox + s x, v = oy - s y."""
    A: Array
    s: float
    ox: float
    oy: float

    def px(self, P: Array) -> NDArray[np.int32]:
        """Fixed-point pixel coordinates (..., 2) of points (..., 3)."""
        xy = P @ self.A.T
        uv = np.empty(xy.shape)
        uv[..., 0] = self.ox + self.s * xy[..., 0]
        uv[..., 1] = self.oy - self.s * xy[..., 1]
        return np.round(uv * ONE).astype(np.int32)

    @property
    def toward(self) -> Array:
        """The unit direction from the scene to the viewer."""
        return np.cross(self.A[0], self.A[1])


@dataclass
class Stage:
    """The scenes of the motions seen in one view: the projection, the
    ground height and floor rectangle, the screen extent [m] of everything."""

    scenes: List[Scene]
    A: Array
    zg: float
    floor: Array
    lo: Array
    hi: Array

    def camera(self, box: Tuple[int, int, int, int], s: Optional[float] = None) -> Camera:
        """The camera that centres the extent in the pixel box (x, y, w, h),
        at scale s [px/m] (None: the largest that fits)."""
        x, y, w, h = box
        if s is None:
            s = min(w / (self.hi[0] - self.lo[0]), h / (self.hi[1] - self.lo[1]))
        cx, cy = (self.lo + self.hi) / 2
        return Camera(self.A, s, x + w / 2 - s * cx, y + h / 2 + s * cy)


def stage(motions: Sequence[Motion], figures: Sequence[Figure], times: Sequence[Array],
          view: str, trail: Optional[str]) -> Stage:
    """The Stage of the motions in `view` ("auto": principal_view)."""
    scenes = [scene(m, fg, ts, trail) for m, fg, ts in zip(motions, figures, times)]
    A = principal_view(scenes) if view == "auto" else view_axes(view)
    zg, fl = floor(scenes)
    pts = [all_points(scenes)]
    if A[1, 2] > 0.5:  # the floor, unless seen from above
        pts.append(fl)
    pad = _radius(scenes)
    xy = np.vstack(pts) @ A.T
    lo, hi = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    span = max(float(np.max(hi - lo)), 1e-3)
    hi = np.maximum(hi, lo + 0.05 * span)  # a flat figure still gets some room
    return Stage(scenes, A, zg, fl, lo, hi)
