"""poe.render: stick-figure videos and snapshot strips of sampled motions
(OpenCV), for `poe render`.

A motion is drawn as its model's stick figure: a thick line from every
URDF link's parent frame origin to the link's frame origin (links attached
by fixed joints too, e.g. a barbell or a tool flange; virtual links, the
massless sliders of a floating base, are left out), a dot at every joint,
the payload of the problem (its plate, box or point at the payload link)
when the result carries one, every held object (a massive link fixed at the
end of a chain, e.g. the barbell: its equivalent solid box, with a weight
plate at each end when it is a rod), a fixed base on a column, a ground
line at z = min(0, the lowest point), the time and the effort so far (the
integral of 1/2 |tau|^2 dt up to t from the result's t and tau, passive
joints left out, unweighted) as text, and optionally a faint trail of the
end effector. Views are orthographic projections of the base frame, z up:
side (x-z), front (y-z), top (x-y) and iso; the camera (scale and offset)
is fitted to the whole motion, so nothing leaves the frame. All frame
poses are computed before drawing, one batched Model.frame_pose call per
link.

Videos are .mp4: H.264 through an ffmpeg with libx264 (PyPI imageio-ffmpeg
ships one; browsers play it), else MPEG-4 Part 2 with OpenCV's VideoWriter
(fourcc mp4v; desktop players and ffprobe read it, browsers do not).

>>> import poe.render as r
>>> sorted(r.VIEWS)
['front', 'iso', 'side', 'top']
"""
from __future__ import annotations

import functools
import math
import os
import shutil
import subprocess
import tempfile
import tomllib
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from . import _urdf
from ._model import Model, _rpy_matrix

__all__ = ["Motion", "VIEWS", "CODECS", "load_motion", "initial_motion", "render_video",
           "render_strip"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

#: View name -> (azimuth, elevation) [deg] of the viewer, seen from the base
#: origin: side looks along +y (x right, z up), front along -x (y right),
#: top down (x right, y up), iso from (1, -1, 1).
VIEWS: Dict[str, Tuple[float, float]] = {
    "side": (-90.0, 0.0), "front": (0.0, 0.0), "top": (-90.0, 90.0),
    "iso": (-45.0, math.degrees(math.atan(1 / math.sqrt(2)))),
}
CODECS = ("auto", "h264", "mp4v")

# Colours (BGR) and proportions of the drawing.
_BG = (255, 255, 255)
_INK = (40, 40, 40)
_LINK = (170, 100, 30)
_JOINT = (30, 30, 30)
_PAYLOAD = (0, 130, 240)
_HELD = (70, 70, 70)
_TRAIL = (200, 200, 200)
_GROUND = (120, 120, 120)
_PLATE_RADIUS = 0.2  # [m] weight plates on a held rod (at most 1/6 of its length)
_SHIFT = 4  # sub-pixel bits of cv2 coordinates: smooth motion
_ONE = 1 << _SHIFT


def _cv2() -> Any:
    try:
        import cv2
    except ImportError as e:
        raise RuntimeError(f"drawing needs OpenCV ({e}): pip install opencv-python-headless "
                           "(tools/setup.sh installs it)") from None
    return cv2


# ------------------------------------------------------------------ motions

@dataclass
class Motion:
    """A sampled motion to draw: times t (N,) [s], joint positions q (N, n),
    joint torques tau (N, n) (None: no effort text), the joint names, the
    payload mass [kg], the problem file it solves ("" if unknown), a label
    for its panel, the file it came from and the passive joints (left out
    of the effort, as in the problem's J)."""

    t: Array
    q: Array
    tau: Optional[Array]
    joint_names: Tuple[str, ...]
    payload: float = 0.0
    problem: str = ""
    label: str = ""
    source: str = ""
    passive: Tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def effort_so_far(self) -> Array:
        """The cumulative effort E(t_i) = integral over [0, t_i] of
        1/2 |tau|^2 dt, the passive joints left out (trapezoid rule), shape
        (N,); zeros without tau."""
        if self.tau is None:
            return np.zeros(self.t.size)
        actuated = [j for j, name in enumerate(self.joint_names) if name not in self.passive]
        p = 0.5 * np.sum(self.tau[:, actuated] ** 2, axis=1)
        E = np.zeros(self.t.size)
        E[1:] = np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(self.t))
        return E

    def problem_file(self) -> Optional[Path]:
        """The problem file, if found: as recorded (relative to the working
        directory), else relative to the result file's folder."""
        if not self.problem:
            return None
        p = Path(self.problem)
        folder = Path(self.source).parent
        for candidate in [p] if p.is_absolute() else [p, folder / p, folder / p.name]:
            if candidate.is_file():
                return candidate
        return None

    def at(self, times: Array) -> Tuple[Array, Array]:
        """q (F, n) interpolated linearly at `times` (clamped to [0, T]) and
        the effort so far there (F,)."""
        ts = np.clip(times, self.t[0], self.t[-1])
        q = np.stack([np.interp(ts, self.t, self.q[:, j]) for j in range(self.q.shape[1])],
                     axis=1)
        return np.ascontiguousarray(q), np.interp(ts, self.t, self.effort_so_far())


_NEEDED = ("t", "q", "joint_names")


def load_motion(path: PathLike) -> Motion:
    """The motion of a result file of `poe solve` (docs/problems.md). Needs
    the keys t, q and joint_names; tau, payload, problem and status are
    used when present. Raises ValueError naming the file and what is wrong."""
    src = os.fspath(path)
    if not os.path.isfile(src):
        raise ValueError(f"{src}: no such result file")
    if not zipfile.is_zipfile(src):
        raise ValueError(f"{src}: not a result file of poe solve (an .npz archive)")
    try:
        with np.load(src, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception as e:  # not an .npz: zipfile, pickle and format errors
        raise ValueError(f"{src}: not a result file of poe solve (.npz): {e}") from None
    missing = [k for k in _NEEDED if k not in data]
    if missing:
        raise ValueError(f"{src}: not a poe result: missing {', '.join(missing)} (it has: "
                         f"{', '.join(sorted(data)) or 'nothing'})")
    t = np.asarray(data["t"], dtype=np.float64)
    q = np.asarray(data["q"], dtype=np.float64)
    names = tuple(str(s) for s in np.atleast_1d(data["joint_names"]))
    if t.ndim != 1 or t.size < 2 or q.shape != (t.size, len(names)):
        raise ValueError(f"{src}: t {t.shape}, q {q.shape} and {len(names)} joint names do not "
                         "fit together (expected t (N,), N >= 2, q (N, n))")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q)) and np.all(np.diff(t) > 0)):
        raise ValueError(f"{src}: t must increase and t, q be finite")
    tau = None
    if "tau" in data:
        tau = np.asarray(data["tau"], dtype=np.float64)
        if tau.shape != q.shape or not np.all(np.isfinite(tau)):
            raise ValueError(f"{src}: tau {tau.shape} is not finite or not shaped as q {q.shape}")
    scalar = lambda k, default: data[k][()] if k in data else default  # noqa: E731
    status = str(scalar("status", ""))
    label = Path(src).name + (f": {status}" if status else "")
    motion = Motion(t=t, q=q, tau=tau, joint_names=names, payload=float(scalar("payload", 0.0)),
                    problem=str(scalar("problem", "")), label=label, source=src)
    problem = motion.problem_file()
    if problem is not None:
        motion.passive = _passive(_problem_spec(problem))
    return motion


def _passive(spec: Dict[str, Any]) -> Tuple[str, ...]:
    names = spec.get("model", {}).get("passive", [])
    return tuple(str(n) for n in names) if isinstance(names, list) else ()


def initial_motion(problem_path: PathLike, rate: float = 200.0) -> Motion:
    """The initial guess of a problem file, sampled like a result
    (Problem.initial_samples: the optimizer's own starting point, its
    [initial] control points or else the straight line from start to goal),
    so its effort is the result's initial_effort."""
    from ._problem import Problem

    problem = Problem.from_toml(problem_path)
    s = problem.initial_samples(rate)
    return Motion(t=s["t"], q=s["q"], tau=s["tau"], joint_names=problem.model.joint_names,
                  payload=s["payload"], problem=os.fspath(problem_path), label="initial guess",
                  source=os.fspath(problem_path), passive=_passive(problem.spec))


# ------------------------------------------------------------------ figures

@dataclass
class _Payload:
    link: str
    points: Array  # (k, 3) in the link frame: 8 box corners, or the centre of a point mass
    point: bool


@dataclass
class _Held:
    link: str
    corners: Array  # (8, 3) of the equivalent solid box, in the link frame
    ends: Array     # (2, 3) plate centres of a rod, or (0, 3)
    radius: float   # plate radius [m]


@dataclass
class _Figure:
    """What a model draws: link names (the model's order), segments (parent
    index, child index), the links at a joint (dots), whether the base is
    fixed, held objects, the payload."""

    model: Model
    links: Tuple[str, ...]
    segments: List[Tuple[int, int]]
    dots: List[int]
    base: bool  # a fixed base: drawn on a column down to the ground
    held: List[_Held] = field(default_factory=list)
    payload: Optional[_Payload] = None


def _equivalent_box(inertial: _urdf.Inertial) -> Tuple[Array, Array, Array]:
    """Centre (3,), axes (3, 3) (columns) and edge lengths (3,) of the solid
    box with the link's mass and inertia, in the link frame."""
    ixx, ixy, ixz, iyy, iyz, izz = inertial.inertia
    I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    w, V = np.linalg.eigh(I)
    m = max(inertial.mass, 1e-12)
    edges = np.sqrt(np.maximum(6.0 * (w.sum() - 2.0 * w) / m, 0.0))  # a^2 = 6 (Ib + Ic - Ia) / m
    R = _rpy_matrix(inertial.rpy)
    return np.asarray(inertial.xyz, dtype=np.float64), R @ V, edges


_CORNERS = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)
                     for sz in (-0.5, 0.5)])


def _figure(model_path: Path, payload: Optional[Dict[str, Any]]) -> _Figure:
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
        c, A, e = _equivalent_box(link.inertial)
        corners = c + (_CORNERS * e) @ A.T
        order = np.argsort(e)[::-1]
        ends = np.zeros((0, 3))
        radius = 0.0
        if e[order[0]] > 4 * max(e[order[1]], 1e-9):  # a rod: plates at its ends
            axis = A[:, order[0]] * e[order[0]] / 2
            ends = np.array([c - axis, c + axis])
            radius = min(_PLATE_RADIUS, e[order[0]] / 6)
        held.append(_Held(link.name, corners, ends, radius))
    pl = None
    if payload is not None:
        size = payload.get("size", [0.0, 0.0, 0.0])
        offset = np.asarray(payload.get("offset", [0.0, 0.0, 0.0]), dtype=np.float64)
        point = payload.get("shape", "point") == "point"
        pts = offset[None, :] if point else offset + _CORNERS * np.asarray(size, dtype=float)
        if payload.get("link") not in index:
            raise ValueError(f"the problem's [payload] link {payload.get('link')!r} is not a "
                             f"link of {model_path}")
        pl = _Payload(str(payload["link"]), pts, point)
    return _Figure(model, links, segments, dots, not floating, held, pl)


def _problem_spec(path: Path) -> Dict[str, Any]:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ValueError(f"{path}: cannot read the problem file: {e}") from None


def _model_of(motion: Motion, model: Optional[PathLike]) -> Tuple[Path, Optional[Dict[str, Any]]]:
    """The URDF to draw `motion` with, and the [payload] table if drawn."""
    problem = motion.problem_file()
    spec = _problem_spec(problem) if problem is not None else None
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


# ------------------------------------------------------------------ geometry

@dataclass
class _Scene:
    """One motion's 3D points at the frame times: link origins (F, L, 3),
    payload points (F, k, 3), held objects (F, 10, 3) each, the trail link's
    index."""

    motion: Motion
    figure: _Figure
    times: Array
    effort: Array
    origins: Array
    payload: Optional[Array]
    held: List[Array]
    trail: Optional[int]


def _scene(motion: Motion, figure: _Figure, times: Array, trail: Optional[str]) -> _Scene:
    model = figure.model
    if motion.joint_names != model.joint_names:
        raise ValueError(f"{motion.source}: the motion's joints ({', '.join(motion.joint_names)}) "
                         f"are not the model's ({', '.join(model.joint_names)}): pass the "
                         "right --model")
    q, effort = motion.at(times)
    poses = {name: model.frame_pose(q, name) for name in figure.links}  # one batched call each
    origins = np.stack([poses[name][:, :3, 3] for name in figure.links], axis=1)

    def attached(link: str, pts: Array) -> Array:
        H = poses[link]
        return np.einsum("fij,kj->fki", H[:, :3, :3], pts) + H[:, None, :3, 3]

    payload = None
    if figure.payload is not None and motion.payload > 0:
        payload = attached(figure.payload.link, figure.payload.points)
    held = [attached(h.link, np.vstack([h.corners, h.ends])) for h in figure.held]
    ti = None
    if trail is not None:
        name = trail or figure.links[-1]
        if name not in figure.links:
            raise ValueError(f"--trail: no link named {name!r} in the model (links: "
                             f"{', '.join(figure.links)})")
        ti = figure.links.index(name)
    return _Scene(motion, figure, times, effort, origins, payload, held, ti)


def _axes(view: str) -> Array:
    """(2, 3): the screen's right and up directions in the base frame."""
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}, expected auto or one of {', '.join(VIEWS)}")
    az, el = (math.radians(a) for a in VIEWS[view])
    right = [-math.sin(az), math.cos(az), 0.0]
    up = [-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)]
    return np.array([right, up])


def _all_points(scenes: Sequence[_Scene]) -> Array:
    """Every 3D point drawn, (k, 3)."""
    pts = [s.origins.reshape(-1, 3) for s in scenes]
    pts += [s.payload.reshape(-1, 3) for s in scenes if s.payload is not None]
    pts += [P.reshape(-1, 3) for s in scenes for P in s.held]
    return np.vstack(pts)


def _floor(scenes: Sequence[_Scene]) -> Tuple[float, Array]:
    """The ground height z_g = min(0, lowest point) and the floor rectangle
    (4, 3) under everything drawn (its xy box, padded), at z_g."""
    P = _all_points(scenes)
    zg = min(0.0, float(np.min(P[:, 2])))
    lo, hi = P[:, :2].min(axis=0), P[:, :2].max(axis=0)
    pad = 0.1 * max(float(np.max(hi - lo)), 0.1)
    (x0, y0), (x1, y1) = lo - pad, hi + pad
    return zg, np.array([[x0, y0, zg], [x1, y0, zg], [x1, y1, zg], [x0, y1, zg]])


def _extent(scenes: Sequence[_Scene], A: Array, floor: Array) -> Tuple[Array, Array]:
    """Lower and upper screen coordinates [m] of everything drawn (the
    floor too, unless seen from above)."""
    pts = [_all_points(scenes)]
    if A[1, 2] > 0.5:
        pts.append(floor)
    pad = max([h.radius for s in scenes for h in s.figure.held] + [0.0])
    xy = np.vstack(pts) @ A.T
    lo, hi = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    span = max(float(np.max(hi - lo)), 1e-3)
    hi = np.maximum(hi, lo + 0.05 * span)  # a flat figure still gets some room
    return lo, hi


def _resolve_view(view: str, scenes: Sequence[_Scene]) -> str:
    """'auto': side when every link origin stays in the x-z plane, else iso."""
    if view != "auto":
        return view
    P = np.vstack([s.origins.reshape(-1, 3) for s in scenes])
    span = max(float(np.max(np.ptp(P, axis=0))), 1e-9)
    return "side" if float(np.max(np.abs(P[:, 1]))) <= 1e-6 * span else "iso"


@dataclass
class _Camera:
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
        return np.round(uv * _ONE).astype(np.int32)


# ------------------------------------------------------------------ drawing

@dataclass
class _Style:
    height: int  # panel height [px]: sets the sizes below

    @property
    def line(self) -> int:
        return max(2, round(self.height / 70))

    @property
    def dot(self) -> int:
        return max(2, round(self.height / 80))

    @property
    def font(self) -> float:
        return max(0.4, self.height / 1000)

    @property
    def text_line(self) -> int:
        return max(14, round(self.height / 22))


def _text(cv2: Any, img: Any, text: str, org: Tuple[int, int], st: _Style,
          scale: float = 1.0, color: Tuple[int, int, int] = _INK) -> None:
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, st.font * scale, color,
                max(1, round(st.font * scale * 1.6)), cv2.LINE_AA)


@dataclass
class _Stage:
    """The scenes of the motions seen in one view: the projection, the
    ground height and floor rectangle, the screen extent [m] of everything."""

    scenes: List[_Scene]
    A: Array
    zg: float
    floor: Array
    lo: Array
    hi: Array

    def camera(self, box: Tuple[int, int, int, int], s: Optional[float] = None) -> _Camera:
        """The camera that centres the extent in the pixel box (x, y, w, h),
        at scale s [px/m] (None: the largest that fits)."""
        x, y, w, h = box
        if s is None:
            s = min(w / (self.hi[0] - self.lo[0]), h / (self.hi[1] - self.lo[1]))
        cx, cy = (self.lo + self.hi) / 2
        return _Camera(self.A, s, x + w / 2 - s * cx, y + h / 2 + s * cy)


def _stage(motions: Sequence[Motion], figures: Sequence[_Figure], times: Sequence[Array],
           view: str, trail: Optional[str]) -> _Stage:
    scenes = [_scene(m, fg, ts, trail) for m, fg, ts in zip(motions, figures, times)]
    A = _axes(_resolve_view(view, scenes))
    zg, floor = _floor(scenes)
    lo, hi = _extent(scenes, A, floor)
    return _Stage(scenes, A, zg, floor, lo, hi)


def _draw_ground(cv2: Any, img: Any, stage: _Stage, cam: _Camera, x0: int, x1: int,
                 st: _Style) -> None:
    """Side and front: the ground line across [x0, x1], hatched below;
    iso: a grid on the floor; top: nothing (the ground is the picture)."""
    A = cam.A
    if A[1, 2] < 0.5:
        return
    if A[1, 2] > 0.999:
        v = int(round(cam.oy - cam.s * stage.zg))
        cv2.line(img, (x0, v), (x1, v), _GROUND, max(1, st.line // 3), cv2.LINE_AA)
        step = max(8, st.line * 3)
        for u in range(x0 + step // 2, x1, step):
            cv2.line(img, (u, v), (u - step // 2, v + step // 2), _GROUND, 1, cv2.LINE_AA)
        return
    F = stage.floor
    for k in np.linspace(0.0, 1.0, 6):
        for p, q in ((F[0] + k * (F[1] - F[0]), F[3] + k * (F[2] - F[3])),
                     (F[0] + k * (F[3] - F[0]), F[1] + k * (F[2] - F[1]))):
            P = cam.px(np.array([p, q]))
            cv2.line(img, tuple(P[0]), tuple(P[1]), _TRAIL, 1, cv2.LINE_AA, _SHIFT)


def _draw_figure(cv2: Any, img: Any, sc: _Scene, px: Dict[str, Any], f: int, st: _Style,
                 cam: _Camera) -> None:
    """The figure of frame f (pixel coordinates precomputed by _pixels)."""
    O = px["origins"][f]
    if sc.trail is not None and f > 0:
        cv2.polylines(img, [px["trail"][:f + 1]], False, _TRAIL, max(1, st.line // 2),
                      cv2.LINE_AA, _SHIFT)
    if sc.figure.base:  # a column from the base down to the ground, and a foot
        root, foot = O[0], px["foot"][f]
        cv2.line(img, tuple(root), tuple(foot), _GROUND, st.line, cv2.LINE_AA, _SHIFT)
        b = st.line * 2 * _ONE
        cv2.rectangle(img, tuple(foot - [b, 0]), tuple(foot + [b, b // 2]), _GROUND, -1,
                      cv2.LINE_AA, _SHIFT)
    for i, j in sc.figure.segments:
        cv2.line(img, tuple(O[i]), tuple(O[j]), _LINK, st.line, cv2.LINE_AA, _SHIFT)
    for i in sc.figure.dots:
        cv2.circle(img, tuple(O[i]), st.dot * _ONE, _JOINT, -1, cv2.LINE_AA, _SHIFT)
    for h, P in zip(sc.figure.held, px["held"]):
        hull = cv2.convexHull(P[f][:8])
        cv2.fillConvexPoly(img, hull, _HELD, cv2.LINE_AA, _SHIFT)
        cv2.polylines(img, [hull], True, _HELD, max(2, st.line // 2), cv2.LINE_AA, _SHIFT)
        for e in P[f][8:]:
            cv2.circle(img, tuple(e), int(h.radius * cam.s * _ONE), _HELD, -1, cv2.LINE_AA,
                       _SHIFT)
    if px["payload"] is not None:
        P = px["payload"][f]
        if sc.figure.payload is not None and sc.figure.payload.point:
            cv2.circle(img, tuple(P[0]), 2 * st.dot * _ONE, _PAYLOAD, -1, cv2.LINE_AA, _SHIFT)
        else:
            hull = cv2.convexHull(P)
            cv2.fillConvexPoly(img, hull, _PAYLOAD, cv2.LINE_AA, _SHIFT)
            cv2.polylines(img, [hull], True, _PAYLOAD, max(2, st.line // 2), cv2.LINE_AA,
                          _SHIFT)


def _pixels(sc: _Scene, cam: _Camera, zg: float) -> Dict[str, Any]:
    """Fixed-point pixel coordinates of everything the scene draws, every frame."""
    foot = sc.origins[:, 0].copy()
    if cam.A[1, 2] > 0.5:
        foot[:, 2] = zg
    return {"origins": cam.px(sc.origins), "foot": cam.px(foot),
            "payload": cam.px(sc.payload) if sc.payload is not None else None,
            "held": [cam.px(P) for P in sc.held],
            "trail": cam.px(sc.origins[:, sc.trail]) if sc.trail is not None else None}


# ------------------------------------------------------------------ writers

@functools.lru_cache(maxsize=1)
def _ffmpeg() -> Optional[str]:
    """An ffmpeg with libx264: imageio-ffmpeg's, else one on PATH."""
    candidates = []
    try:
        import imageio_ffmpeg
        candidates.append(imageio_ffmpeg.get_ffmpeg_exe())
    except (ImportError, RuntimeError):
        pass
    if shutil.which("ffmpeg"):
        candidates.append(shutil.which("ffmpeg"))
    for exe in candidates:
        try:
            out = subprocess.run([exe, "-hide_banner", "-encoders"], capture_output=True,
                                 text=True, timeout=30).stdout
        except (OSError, subprocess.SubprocessError):
            continue
        if "libx264" in out:
            return exe
    return None


class _Writer:
    """Frames (H, W, 3) uint8 BGR -> an .mp4: H.264 through ffmpeg, or
    MPEG-4 Part 2 through cv2.VideoWriter."""

    def __init__(self, path: str, fps: float, size: Tuple[int, int], codec: str) -> None:
        cv2 = _cv2()
        self.path, self.frames = path, 0
        self._proc: Optional[subprocess.Popen[bytes]] = None
        self._cv: Any = None
        exe = _ffmpeg() if codec in ("auto", "h264") else None
        if codec == "h264" and exe is None:
            raise RuntimeError("H.264 needs an ffmpeg with libx264: pip install imageio-ffmpeg, "
                               "or use --codec mp4v")
        if exe is not None:
            self.codec = "H.264"
            self._log = tempfile.TemporaryFile()
            self._proc = subprocess.Popen(
                [exe, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
                 "-pix_fmt", "bgr24", "-s", f"{size[0]}x{size[1]}", "-r", f"{fps:g}", "-i", "-",
                 "-an", "-c:v", "libx264", "-preset", "fast", "-crf", "20",
                 "-pix_fmt", "yuv420p", "-movflags", "+faststart", path],
                stdin=subprocess.PIPE, stderr=self._log)
        else:
            self.codec = "MPEG-4 (mp4v)"
            self._cv = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
            if not self._cv.isOpened():
                raise RuntimeError(f"{path}: OpenCV cannot write it (VideoWriter with fourcc "
                                   "mp4v did not open: is the folder there and writable?)")

    def write(self, img: Any) -> None:
        if self._proc is not None:
            assert self._proc.stdin is not None
            try:
                self._proc.stdin.write(img.tobytes())
            except BrokenPipeError:
                self.close()
                raise RuntimeError(f"{self.path}: ffmpeg stopped") from None
        else:
            self._cv.write(img)
        self.frames += 1

    def close(self) -> None:
        if self._proc is not None:
            proc, self._proc = self._proc, None
            if proc.stdin is not None:
                try:
                    proc.stdin.close()
                except BrokenPipeError:
                    pass
            rc = proc.wait()
            self._log.seek(0)
            log = self._log.read().decode(errors="replace").strip()
            self._log.close()
            if rc != 0:
                raise RuntimeError(f"{self.path}: ffmpeg failed (exit status {rc}): "
                                   f"{log[-500:]}")
        elif self._cv is not None:
            self._cv.release()
            self._cv = None


# ------------------------------------------------------------------ public

@dataclass
class VideoInfo:
    """What render_video wrote."""
    path: str
    frames: int
    width: int
    height: int
    fps: float
    codec: str


def _prepare(motions: Sequence[Motion], model: Optional[PathLike]) -> List[_Figure]:
    """The figure of each motion (one per URDF and payload, shared)."""
    figures: List[_Figure] = []
    cache: Dict[Tuple[str, str], _Figure] = {}
    for m in motions:
        urdf, payload = _model_of(m, model)
        key = (str(urdf), repr(payload))
        if key not in cache:
            cache[key] = _figure(urdf, payload)
        figures.append(cache[key])
    return figures


def _title(motions: Sequence[Motion], figures: Sequence[_Figure]) -> str:
    names = {Path(m.problem).stem for m in motions if m.problem}
    return ", ".join(sorted(names)) or figures[0].model.name


def render_video(motions: Sequence[Motion], path: PathLike, view: str = "auto",
                 fps: float = 30.0, height: int = 540, width: Optional[int] = None,
                 codec: str = "auto", trail: Optional[str] = None,
                 model: Optional[PathLike] = None, speed: float = 1.0) -> VideoInfo:
    """Writes the motions side by side (one panel each, one scale) as an
    .mp4 played at `speed` x real time: ceil(T fps / speed) + 1 frames, T
    the longest duration (a shorter motion holds its last pose). `view` is
    one of VIEWS or "auto" (side for a motion in the x-z plane, else iso);
    `width` a panel's width [px] (None: fitted to the motion's aspect);
    `trail` a link name ("" for the last link; None: no trail); `model` a
    URDF overriding the one of the problem files; `codec` one of CODECS."""
    cv2 = _cv2()
    out = os.fspath(path)
    _check_args(view, fps, height, width, speed, codec)
    _check_output(out, (".mp4",), "video")
    figures = _prepare(motions, model)
    T = max(m.duration for m in motions)
    nframes = int(math.ceil(T * fps / speed - 1e-9)) + 1
    times = np.minimum(np.arange(nframes) * speed / fps, T)
    stage = _stage(motions, figures, [times] * len(motions), view, trail)
    st = _Style(height)
    top = 3 * st.text_line + st.text_line // 2
    margin = max(8, height // 20)
    inner_h = height - top - 2 * margin
    if width is None:  # the panel's aspect follows the motion's
        w = inner_h * (stage.hi[0] - stage.lo[0]) / (stage.hi[1] - stage.lo[1]) + 2 * margin
        width = int(min(max(w, 0.75 * height), 2.0 * height))
    width += width % 2
    W, H = width * len(motions), height + height % 2
    bg = np.full((H, W, 3), _BG, dtype=np.uint8)
    title = _title(motions, figures)
    cams, pxs = [], []
    for k, sc in enumerate(stage.scenes):
        x0 = k * width
        cam = stage.camera((x0 + margin, top + margin, width - 2 * margin, inner_h))
        _draw_ground(cv2, bg, stage, cam, x0, x0 + width, st)
        _text(cv2, bg, sc.motion.label if len(motions) > 1 else title,
              (x0 + st.text_line // 2, st.text_line), st)
        if k > 0:
            cv2.line(bg, (x0, 0), (x0, H), _TRAIL, 1)
        cams.append(cam)
        pxs.append(_pixels(sc, cam, stage.zg))
    writer = _Writer(out, fps, (W, H), codec)
    try:
        for f in range(nframes):
            img = bg.copy()
            for k, (sc, cam, px) in enumerate(zip(stage.scenes, cams, pxs)):
                _draw_figure(cv2, img, sc, px, f, st, cam)
                x0 = k * width + st.text_line // 2
                tk = min(times[f], sc.motion.duration)
                _text(cv2, img, f"t = {tk:5.2f} s / {sc.motion.duration:.2f} s",
                      (x0, 2 * st.text_line), st, 0.8)
                info = (f"effort {sc.effort[f]:.4g} N^2 m^2 s   " if sc.motion.tau is not None
                        else "")
                if sc.payload is not None:
                    info += f"payload {sc.motion.payload:.3g} kg"
                _text(cv2, img, info, (x0, 3 * st.text_line), st, 0.8)
            writer.write(img)
    finally:
        writer.close()
    return VideoInfo(out, writer.frames, W, H, fps, writer.codec)


def render_strip(motions: Sequence[Motion], path: PathLike, view: str = "auto",
                 snapshots: int = 6, height: int = 360, trail: Optional[str] = None,
                 model: Optional[PathLike] = None) -> Tuple[int, int]:
    """Writes a PNG: for each motion a row of `snapshots` figures at evenly
    spaced times 0 .. T, side by side on one ground line and at one scale
    for all rows, each with its time (and its trail so far, if `trail` is
    given); returns the picture's (width, height) [px]."""
    cv2 = _cv2()
    out = os.fspath(path)
    _check_args(view, 1.0, height, None, 1.0, "auto")
    if snapshots < 1:
        raise ValueError(f"snapshots: {snapshots}, expected at least 1")
    _check_output(out, (".png",), "strip")
    figures = _prepare(motions, model)
    # the samples: 200 per motion for the trails, the snapshot times among them
    times = [np.union1d(np.linspace(0.0, m.duration, snapshots),
                        np.linspace(0.0, m.duration, 200)) for m in motions]
    stage = _stage(motions, figures, times, view, trail)
    st = _Style(height)
    top = 2 * st.text_line
    margin = max(8, height // 20)
    inner_h = height - top - 2 * margin
    s = inner_h / (stage.hi[1] - stage.lo[1])
    pw = int(math.ceil(s * (stage.hi[0] - stage.lo[0]))) + margin  # one snapshot
    W = pw * snapshots + 2 * margin
    sheet = np.full((height * len(motions), W, 3), _BG, dtype=np.uint8)
    title = _title(motions, figures)
    for r, (sc, m) in enumerate(zip(stage.scenes, motions)):
        img = sheet[r * height:(r + 1) * height]
        label = m.label if len(motions) > 1 else title
        if m.tau is not None:
            label += f"   (effort {sc.effort[-1]:.4g} N^2 m^2 s)"
        _text(cv2, img, label, (margin, st.text_line), st)
        flat = stage.A[1, 2] > 0.999  # side, front: one ground line for the row
        if flat:
            _draw_ground(cv2, img, stage, stage.camera((0, top + margin, W, inner_h), s), 0, W,
                         st)
        picks = np.searchsorted(sc.times, np.linspace(0.0, m.duration, snapshots))
        for k, f in enumerate(picks):
            x0 = margin + k * pw
            cam = stage.camera((x0, top + margin, pw, inner_h), s)
            if not flat:
                _draw_ground(cv2, img, stage, cam, x0, x0 + pw, st)
            _draw_figure(cv2, img, sc, _pixels(sc, cam, stage.zg), int(f), st, cam)
            _text(cv2, img, f"{sc.times[f]:.2f} s", (x0 + pw // 2 - 2 * st.text_line,
                                                    top + st.text_line // 2), st, 0.85)
    if not cv2.imwrite(out, sheet):
        raise RuntimeError(f"{out}: OpenCV cannot write it (is the folder there?)")
    return sheet.shape[1], sheet.shape[0]


def _check_output(path: str, suffixes: Sequence[str], what: str) -> None:
    """A clear error for an output path that cannot be written."""
    if Path(path).suffix.lower() not in suffixes:
        raise ValueError(f"{path}: the {what} must be a {' or '.join(suffixes)} file")
    folder = Path(path).parent
    if not folder.is_dir():
        raise ValueError(f"{path}: the folder {folder} does not exist")


def _check_args(view: str, fps: float, height: int, width: Optional[int], speed: float,
                codec: str) -> None:
    if view != "auto":
        _axes(view)
    if codec not in CODECS:
        raise ValueError(f"unknown codec {codec!r}, expected one of {', '.join(CODECS)}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: {fps}, expected a positive number")
    if not 64 <= height <= 4320 or (width is not None and not 64 <= width <= 7680):
        raise ValueError(f"size: {width}x{height} pixels, expected 64..7680 x 64..4320")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: {speed}, expected a positive number")
