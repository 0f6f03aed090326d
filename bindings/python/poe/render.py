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
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from ._figure import Figure, figure, model_of
from ._motion import Motion, initial_motion, load_motion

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
_SHIFT = 4  # sub-pixel bits of cv2 coordinates: smooth motion
_ONE = 1 << _SHIFT


def _cv2() -> Any:
    try:  # OpenCV is optional: imported where a picture is drawn
        import cv2
    except ImportError as e:
        raise RuntimeError(f"drawing needs OpenCV ({e}): pip install opencv-python-headless "
                           "(tools/setup.sh installs it)") from None
    return cv2


# ------------------------------------------------------------------ geometry

@dataclass
class _Scene:
    """One motion's 3D points at the frame times: link origins (F, L, 3),
    payload points (F, k, 3), held objects (F, 10, 3) each, the trail link's
    index."""

    motion: Motion
    figure: Figure
    times: Array
    effort: Array
    origins: Array
    payload: Optional[Array]
    held: List[Array]
    trail: Optional[int]


def _scene(motion: Motion, figure: Figure, times: Array, trail: Optional[str]) -> _Scene:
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


def _stage(motions: Sequence[Motion], figures: Sequence[Figure], times: Sequence[Array],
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
    try:  # optional: imageio-ffmpeg's ffmpeg has libx264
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


def _prepare(motions: Sequence[Motion], model: Optional[PathLike]) -> List[Figure]:
    """The figure of each motion (one per URDF and payload, shared)."""
    figures: List[Figure] = []
    cache: Dict[Tuple[str, str], Figure] = {}
    for m in motions:
        urdf, payload = model_of(m, model)
        key = (str(urdf), repr(payload))
        if key not in cache:
            cache[key] = figure(urdf, payload)
        figures.append(cache[key])
    return figures


def _title(motions: Sequence[Motion], figures: Sequence[Figure]) -> str:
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
    check_output(out, (".mp4",), "video")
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
    check_output(out, (".png",), "strip")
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


def check_output(path: str, suffixes: Sequence[str], what: str) -> None:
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
