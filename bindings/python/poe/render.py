"""poe.render: videos and snapshot strips of sampled motions (OpenCV), for
`poe render`.

A motion is drawn as its model's figure: the URDF's box, cylinder and
sphere primitives (<visual>, else <collision>) filled, in light colours
(the links of a mirrored pair, e.g. a humanoid's arms, one colour for the
right and one for the left), and a thick line from every other URDF link's
parent frame origin to the link's frame origin (links attached by fixed
joints too, e.g. a barbell or a tool flange; virtual links, the massless
sliders of a floating base, are left out), a dot at every joint between
them, the payload of the problem (its plate, box or point at the payload
link) when the result carries one, every held object (a massive link fixed
at the end of a chain, e.g. the barbell: its equivalent solid box, with a
weight plate at each end when it is a rod), all drawn from the farthest to
the nearest; a fixed base on a column, a ground line at z = min(0, the
lowest point), the targets of the problem's [[cartesian]] waypoints (a ring
with a cross, bold at its instant; a line along the axes it leaves free)
and the planes of its path bounds (`lower = { z = 0.15 }`: a square outline
in the plane, a line in a view that sees it edge on, bold over its interval),
the time and the effort so far (the integral of 1/2 |tau|^2 dt up to t from
the result's t and tau, passive joints left out, unweighted) as text, and
optionally a faint trail of a link. Views are orthographic projections of
the base frame: side (x-z), front (y-z), top (x-y), iso, or auto: the
motion's principal plane (_scene.principal_view: the normal is the
direction in which the link origins vary least, or the base axis along
which they vary at most twice as much: the front of a humanoid raising its
arm, the side of a planar arm). The camera (scale and offset) is fitted to the whole motion,
so nothing leaves the frame. All frame poses are computed before drawing,
one batched Model.frame_pose call per link.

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

from . import _scene
from ._draw import TRAIL, Style, draw_figure, draw_ground, draw_marks, pixels, text
from ._figure import Figure, figure, model_of
from ._motion import Motion, initial_motion, load_motion
from ._scene import VIEWS, view_axes

__all__ = ["Motion", "VIEWS", "CODECS", "load_motion", "initial_motion", "render_video",
           "render_strip"]

Array = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

CODECS = ("auto", "h264", "mp4v")


def _cv2() -> Any:
    try:  # OpenCV is optional: imported where a picture is drawn
        import cv2
    except ImportError as e:
        raise RuntimeError(f"drawing needs OpenCV ({e}): pip install opencv-python-headless "
                           "(tools/setup.sh installs it)") from None
    return cv2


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
    """The figure of each motion (one per URDF, payload and marks, shared)."""
    figures: List[Figure] = []
    cache: Dict[Tuple[str, str, str, float], Figure] = {}
    for m in motions:
        urdf, spec = model_of(m, model)
        payload = spec.get("payload") if spec is not None and m.payload > 0 else None
        key = (str(urdf), repr(payload), repr(spec and spec.get("cartesian")), m.duration)
        if key not in cache:
            cache[key] = figure(urdf, payload, spec, m.duration)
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
    one of VIEWS or "auto" (the motions' principal plane); `width` a panel's
    width [px] (None: fitted to the motion's aspect); `trail` a link name
    ("" for the payload's link, else the last link; None: no trail);
    `model` a URDF overriding the one of the problem files; `codec` one of
    CODECS."""
    cv2 = _cv2()
    out = os.fspath(path)
    _check_args(view, fps, height, width, speed, codec)
    check_output(out, (".mp4",), "video")
    figures = _prepare(motions, model)
    T = max(m.duration for m in motions)
    nframes = int(math.ceil(T * fps / speed - 1e-9)) + 1
    times = np.minimum(np.arange(nframes) * speed / fps, T)
    stage = _scene.stage(motions, figures, [times] * len(motions), view, trail)
    span = float(np.max(stage.hi - stage.lo))
    st = Style(height)
    top = 3 * st.text_line + st.text_line // 2
    margin = max(8, height // 20)
    inner_h = height - top - 2 * margin
    if width is None:  # the panel's aspect follows the motion's
        w = inner_h * (stage.hi[0] - stage.lo[0]) / (stage.hi[1] - stage.lo[1]) + 2 * margin
        width = int(min(max(w, 0.75 * height), 2.0 * height))
    width += width % 2
    W, H = width * len(motions), height + height % 2
    bg = np.full((H, W, 3), 255, dtype=np.uint8)
    title = _title(motions, figures)
    cams, pxs = [], []
    for k, sc in enumerate(stage.scenes):
        x0 = k * width
        cam = stage.camera((x0 + margin, top + margin, width - 2 * margin, inner_h))
        draw_ground(cv2, bg, stage, cam, x0, x0 + width, st)
        text(cv2, bg, sc.motion.label if len(motions) > 1 else title,
             (x0 + st.text_line // 2, st.text_line), st)
        if k > 0:
            cv2.line(bg, (x0, 0), (x0, H), TRAIL, 1)
        cams.append(cam)
        pxs.append(pixels(sc, cam, stage.zg))
    writer = _Writer(out, fps, (W, H), codec)
    try:
        for f in range(nframes):
            img = bg.copy()
            for k, (sc, cam, px) in enumerate(zip(stage.scenes, cams, pxs)):
                tk = min(times[f], sc.motion.duration)
                draw_figure(cv2, img, sc, px, f, st, cam)
                draw_marks(cv2, img, sc.figure.marks, cam, tk, st, span)
                x0 = k * width + st.text_line // 2
                text(cv2, img, f"t = {tk:5.2f} s / {sc.motion.duration:.2f} s",
                     (x0, 2 * st.text_line), st, 0.8)
                info = (f"effort {sc.effort[f]:.4g} N^2 m^2 s   " if sc.motion.tau is not None
                        else "")
                if sc.payload is not None:
                    info += f"payload {sc.motion.payload:.3g} kg"
                text(cv2, img, info, (x0, 3 * st.text_line), st, 0.8)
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
    stage = _scene.stage(motions, figures, times, view, trail)
    span = float(np.max(stage.hi - stage.lo))
    st = Style(height)
    top = 2 * st.text_line
    margin = max(8, height // 20)
    inner_h = height - top - 2 * margin
    s = inner_h / (stage.hi[1] - stage.lo[1])
    pw = int(math.ceil(s * (stage.hi[0] - stage.lo[0]))) + margin  # one snapshot
    W = pw * snapshots + 2 * margin
    sheet = np.full((height * len(motions), W, 3), 255, dtype=np.uint8)
    title = _title(motions, figures)
    for r, (sc, m) in enumerate(zip(stage.scenes, motions)):
        img = sheet[r * height:(r + 1) * height]
        label = m.label if len(motions) > 1 else title
        if m.tau is not None:
            label += f"   (effort {sc.effort[-1]:.4g} N^2 m^2 s)"
        text(cv2, img, label, (margin, st.text_line), st)
        flat = stage.A[1, 2] > 0.999  # side, front: one ground line for the row
        if flat:
            draw_ground(cv2, img, stage, stage.camera((0, top + margin, W, inner_h), s), 0, W,
                        st)
        picks = np.searchsorted(sc.times, np.linspace(0.0, m.duration, snapshots))
        for k, f in enumerate(picks):
            x0 = margin + k * pw
            cam = stage.camera((x0, top + margin, pw, inner_h), s)
            if not flat:
                draw_ground(cv2, img, stage, cam, x0, x0 + pw, st)
            draw_figure(cv2, img, sc, pixels(sc, cam, stage.zg), int(f), st, cam)
            draw_marks(cv2, img, sc.figure.marks, cam, float(sc.times[f]), st, span)
            text(cv2, img, f"{sc.times[f]:.2f} s", (x0 + pw // 2 - 2 * st.text_line,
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
        view_axes(view)
    if codec not in CODECS:
        raise ValueError(f"unknown codec {codec!r}, expected one of {', '.join(CODECS)}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: {fps}, expected a positive number")
    if not 64 <= height <= 4320 or (width is not None and not 64 <= width <= 7680):
        raise ValueError(f"size: {width}x{height} pixels, expected 64..7680 x 64..4320")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: {speed}, expected a positive number")
