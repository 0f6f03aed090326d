"""poe render, poe plot and make demo: the videos read back with
OpenCV (frame count, size, non-blank frames that move), the strips and plots
are real pictures (the humanoid front-on with a torso and head of their own
width and arms of two colours, the targets of a problem drawn, the nearer
of two things over the farther), the automatic view is the motion's
principal plane, bad input is one line on stderr and exit status 1, and
make demo runs at reduced size."""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import poe
from poe import _draw, _figure, _marks, _scene, render

if os.environ.get("POE_TESTS_REQUIRE_PIN") == "1":  # make test: required (tools/setup.sh)
    import cv2
else:
    cv2 = pytest.importorskip("cv2")

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "data" / "problems"
MODELS = ROOT / "data" / "models"
H264 = render._ffmpeg() is not None


def poe_cli(*args: Any) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "poe", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT)


@pytest.fixture(scope="module")
def lifter(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The weightlifter solved (about 0.2 s), its problem file recorded by
    absolute path."""
    result = poe.Problem.from_toml(PROBLEMS / "weightlifter.toml").solve()
    assert result.success, result.status
    path = tmp_path_factory.mktemp("lifter") / "weightlifter.npz"
    result.save(path)
    return path


@pytest.fixture(scope="module")
def puma5(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A hand-made 5 s result of the Puma 762 with a 30 kg plate on the
    flange (the [payload] of puma_6dof.toml): every joint moves."""
    model = poe.Model.from_urdf(MODELS / "puma762.urdf")
    t = np.linspace(0.0, 5.0, 1001)
    q0 = np.array([0.0, 0.0, -1.5707963, 0.0, 1.5707963, 0.0])
    s = 0.5 - 0.5 * np.cos(np.pi * t / 5.0)
    q = q0 + s[:, None] * np.array([0.8, -0.5, 0.6, 3.14, -0.5, 1.0]) \
        + 0.2 * np.sin(2 * np.pi * t)[:, None]
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    path = tmp_path_factory.mktemp("puma") / "puma5.npz"
    np.savez(path, t=t, q=q, qd=qd, qdd=qdd, tau=model.inverse_dynamics(q, qd, qdd),
             joint_names=np.array(model.joint_names), payload=30.0,
             problem=str(PROBLEMS / "puma_6dof.toml"), status="hand-made")
    return path


def read_video(path: Path) -> List[np.ndarray]:
    cap = cv2.VideoCapture(str(path))
    assert cap.isOpened(), f"OpenCV cannot open {path}"
    frames = []
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        frames.append(frame)
    cap.release()
    return frames


def ink(img: np.ndarray) -> float:
    """The fraction of pixels that are not (nearly) white."""
    return float(np.mean(np.any(img < 200, axis=2)))


def colour_fraction(img: np.ndarray, bgr: Any, tol: int = 40) -> float:
    return float(np.mean(np.all(np.abs(img.astype(int) - np.array(bgr)) < tol, axis=2)))


@pytest.mark.parametrize("codec", ["mp4v", "h264"])
def test_video_reads_back(lifter: Path, tmp_path: Path, codec: str) -> None:
    if codec == "h264" and not H264:
        pytest.skip("no ffmpeg with libx264 (pip install imageio-ffmpeg)")
    out = tmp_path / "motion.mp4"
    run = poe_cli("render", lifter, "-o", out, "--fps", 20, "--size", "300x240", "--codec",
                  codec, "--trail")
    assert run.returncode == 0, run.stderr
    T = float(np.load(lifter)["duration"])
    expected = math.ceil(T * 20) + 1  # 1.5 s at 20 fps: 31 frames, the last at T
    frames = read_video(out)
    assert len(frames) == expected, f"{len(frames)} frames read back, expected {expected}"
    assert all(f.shape == (240, 300, 3) for f in frames), frames[0].shape
    assert f"{expected} frames of 300x240" in run.stdout, run.stdout
    for k in (0, len(frames) // 2, -1):
        assert 0.01 < ink(frames[k]) < 0.6, f"frame {k}: {ink(frames[k]):.3f} of it inked"
    moved = np.mean(np.abs(frames[0].astype(int) - frames[-1].astype(int)))
    assert moved > 1.0, f"first and last frames differ by only {moved:.2f} on average"
    if shutil.which("ffprobe"):
        probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0",
                                "-show_entries", "stream=codec_name,width,height", "-of",
                                "csv=p=0", str(out)], capture_output=True, text=True)
        assert probe.stdout.strip() == {"mp4v": "mpeg4", "h264": "h264"}[codec] + ",300,240", \
            probe.stdout


def test_strip_and_plot(lifter: Path, tmp_path: Path) -> None:
    strip, plot = tmp_path / "strip.png", tmp_path / "plots.png"
    run = poe_cli("render", lifter, "--strip", strip, "--snapshots", 5)
    assert run.returncode == 0, run.stderr
    img = cv2.imread(str(strip))
    assert img is not None and img.shape[1] > 2 * img.shape[0], img.shape  # a row
    assert 0.01 < ink(img) < 0.5, ink(img)
    assert colour_fraction(img, _draw.LINK[0]) > 0.005  # the links are drawn
    assert colour_fraction(img, _draw.HELD) > 0.005  # and the barbell
    run = poe_cli("plot", lifter, "-o", plot)
    assert run.returncode == 0, run.stderr
    assert "joint angles, joint speeds, joint torques, cost history" in run.stdout
    img = cv2.imread(str(plot))
    assert img is not None and img.shape[0] > 800 and img.shape[1] > 600, img.shape
    assert plot.stat().st_size > 30_000 and 0.02 < ink(img) < 0.5


def test_compare_with_the_initial_guess(lifter: Path, tmp_path: Path) -> None:
    """--compare initial draws the problem's initial guess beside the result:
    the straight line the optimizer starts from, whose effort the result
    records (computed there by the C core's quadrature)."""
    initial = render.initial_motion(PROBLEMS / "weightlifter.toml")
    z = np.load(lifter)
    E = initial.effort_so_far()[-1]
    assert abs(E - float(z["initial_effort"])) < 1e-3 * float(z["initial_effort"]), \
        f"initial guess effort {E:.6g}, the result says {float(z['initial_effort']):.6g}"
    one, two = tmp_path / "one.mp4", tmp_path / "two.mp4"
    for out, extra in ((one, []), (two, ["--compare", "initial"])):
        run = poe_cli("render", lifter, "-o", out, "--codec", "mp4v", "--size", "200x200",
                      *extra)
        assert run.returncode == 0, run.stderr
    a, b = read_video(one), read_video(two)
    assert len(a) == len(b) and b[0].shape == (200, 400, 3), (len(a), len(b), b[0].shape)
    left, right = b[len(b) // 2][:, :200], b[len(b) // 2][:, 200:]
    assert ink(left) > 0.01 and ink(right) > 0.01, (ink(left), ink(right))
    # the same start, different motions: the panels differ half way only
    start = np.mean(np.abs(b[0][:, :200].astype(int) - b[0][:, 200:].astype(int)))
    half = np.mean(np.abs(left.astype(int) - right.astype(int)))
    assert half > 2 * start, f"panels differ by {start:.2f} at t = 0, {half:.2f} half way"


@pytest.mark.parametrize("view", ["side", "front", "top", "iso"])
def test_views_and_payload(puma5: Path, tmp_path: Path, view: str) -> None:
    """Any view of a 3D arm with its payload, the whole motion in every
    frame."""
    motion = render.load_motion(puma5)
    out = tmp_path / f"{view}.mp4"
    info = render.render_video([motion], out, view=view, fps=30, trail="")
    frames = read_video(out)
    assert len(frames) == info.frames == 151
    # the camera holds the whole motion: no ink on the border of any frame
    for f in frames[::10]:
        border = np.concatenate([f[:3].reshape(-1, 3), f[-3:].reshape(-1, 3),
                                 f[:, :3].reshape(-1, 3), f[:, -3:].reshape(-1, 3)])
        assert np.mean(np.any(border < 150, axis=1)) < 0.02, f"{view}: figure off the frame"
    assert max(colour_fraction(f, _draw.PAYLOAD) for f in frames) > 0.002  # the plate


def test_planar_floating_base(tmp_path: Path) -> None:
    """The diver's x and z sliders are virtual links: nothing drawn there."""
    if not (MODELS / "diver.urdf").is_file():
        pytest.skip("no diver model yet")
    fig = _figure.figure(MODELS / "diver.urdf", None)
    drawn = {fig.links[j] for _, j in fig.segments} | {fig.links[i] for i, _ in fig.segments}
    assert not fig.base and not drawn & {"slide_x", "slide_z"}, (fig.base, drawn)


def still(figure: _figure.Figure, q: np.ndarray) -> render.Motion:
    """A motion that holds q for 1 s."""
    return render.Motion(np.array([0.0, 1.0]), np.array([q, q]), None, figure.model.joint_names)


def test_auto_view_is_the_principal_plane(lifter: Path) -> None:
    """The planar weightlifter from the side (-y), the humanoid raising its
    arms sideways from the front (+x), and a 3D motion of the Puma along
    the direction of least variance of its link origins."""
    z = dict(np.load(lifter))
    lifter_fig = _figure.figure(MODELS / "weightlifter.urdf", None)
    m = render.Motion(z["t"], z["q"], None, lifter_fig.model.joint_names)
    A = _scene.stage([m], [lifter_fig], [m.t], "auto", None).A
    np.testing.assert_allclose(A, _scene.view_axes("side"), atol=1e-12)
    human = _figure.figure(MODELS / "humanoid.urdf", None)
    names = human.model.joint_names
    t = np.linspace(0, 1, 30)
    q = np.zeros((30, len(names)))
    q[:, names.index("r_shoulder_abduction")] = 2.8 * t
    q[:, names.index("l_shoulder_abduction")] = 1.5 * t
    m = render.Motion(t, q, None, names)
    A = _scene.stage([m], [human], [t], "auto", None).A
    np.testing.assert_allclose(A, _scene.view_axes("front"), atol=1e-12)
    puma = _figure.figure(MODELS / "puma762.urdf", None)
    q = np.outer(t, [1.0, 0.3, -0.8, 0.5, 1.2, 0.0]) + [0, 0, -1.57, 0, 1.57, 0]
    m = render.Motion(t, q, None, puma.model.joint_names)
    stage = _scene.stage([m], [puma], [t], "auto", None)
    P = stage.scenes[0].origins.reshape(-1, 3)
    C = np.cov((P - P.mean(axis=0)).T)
    normal = np.cross(stage.A[0], stage.A[1])
    assert normal @ C @ normal <= 2.0 * np.linalg.eigvalsh(C)[0] + 1e-12, "not the least variance"


def test_humanoid_front_on_with_its_own_widths(tmp_path: Path) -> None:
    """At rest, front-on: the torso is a body 0.32 m wide, the head one
    0.2 m across, each arm a body of its own colour (right, left), all wider
    than a stick; the left arm swung back behind the torso is hidden by it."""
    human = _figure.figure(MODELS / "humanoid.urdf", None)
    n = human.model.nq
    names = human.model.joint_names
    out = tmp_path / "rest.png"
    render.render_strip([still(human, np.zeros(n))], out, view="front", snapshots=1, height=400,
                        model=MODELS / "humanoid.urdf")
    img = cv2.imread(str(out))
    stage = _scene.stage([still(human, np.zeros(n))], [human], [np.array([0.0])], "front", None)
    s = (400 - 2 * max(14, round(400 / 22)) - 2 * 20) / (stage.hi[1] - stage.lo[1])  # px/m

    def width(bgr: Any, rows: slice = slice(None)) -> float:
        mask = np.all(np.abs(img.astype(int) - bgr) < 8, axis=2)[rows]
        cols = np.flatnonzero(np.any(mask, axis=0))
        return (cols.max() - cols.min() + 1) / s if cols.size else 0.0

    assert 0.30 < width(_draw.BODY[0]) < 0.34, f"torso {width(_draw.BODY[0]):.3f} m wide"
    rows = np.flatnonzero(np.any(np.all(np.abs(img.astype(int) - _draw.BODY[0]) < 8, axis=2),
                                 axis=1))
    head = slice(rows[0], rows[0] + int(0.15 * s))  # its top 0.15 m
    assert 0.15 < width(_draw.BODY[0], head) < 0.21, f"head {width(_draw.BODY[0], head):.3f} m"
    right, left = width(_draw.BODY[-1]), width(_draw.BODY[1])
    assert 0.05 < right < 0.10 and 0.05 < left < 0.10, f"arms {right:.3f}, {left:.3f} m wide"
    line = _draw.Style(400).line / s
    assert right > 3 * line, f"an arm {right:.3f} m against a stick of {line:.3f} m"
    q = np.zeros(n)
    q[names.index("l_shoulder_abduction")] = -0.4  # toward the body
    q[names.index("l_shoulder_flexion")] = -1.0  # backward: behind the torso
    render.render_strip([still(human, q)], out, view="front", snapshots=1, height=400,
                        model=MODELS / "humanoid.urdf")
    img = cv2.imread(str(out))
    hidden = colour_fraction(img, _draw.BODY[1], 8)
    q[names.index("l_shoulder_flexion")] = 1.0  # forward: in front of it
    render.render_strip([still(human, q)], out, view="front", snapshots=1, height=400,
                        model=MODELS / "humanoid.urdf")
    shown = colour_fraction(cv2.imread(str(out)), _draw.BODY[1], 8)
    assert shown > 1.5 * hidden, f"left arm pixels: {shown:.4f} in front, {hidden:.4f} behind"


def test_targets_of_the_problem_are_drawn(tmp_path: Path) -> None:
    """The [[cartesian]] target of weightlifter_free_start.toml (the bar at
    t = 0, y free) is drawn; the weightlifter's problem has none."""
    spec = poe._schema.read_toml(PROBLEMS / "weightlifter_free_start.toml")[0]
    (mark,) = _marks.marks(spec, 2.0)
    assert mark.kind == "target" and mark.t0 == mark.t1 == 0.0
    np.testing.assert_allclose(mark.points, [[0.52404, 0.0, 0.38958]])
    np.testing.assert_allclose(mark.free, [[0.0, 1.0, 0.0]])
    assert _marks.marks({"cartesian": [dict(spec["cartesian"][0], at="end")]}, 2.0)[0].t0 == 2.0
    fig = _figure.figure(MODELS / "weightlifter.urdf", None, spec, 1.0)
    q0 = [0.15, -0.25, 1.35, -1.25, 0.0]
    drawn = {}
    for name, figure in (("with", fig), ("without", _figure.figure(MODELS / "weightlifter.urdf",
                                                                   None))):
        m = still(figure, np.array(q0))
        stage = _scene.stage([m], [figure], [m.t], "side", None)
        cam = stage.camera((0, 0, 300, 300))
        img = np.full((300, 300, 3), 255, np.uint8)
        _draw.draw_marks(cv2, img, figure.marks, cam, 0.0, _draw.Style(300), 1.0)
        drawn[name] = colour_fraction(img, _draw.MARK, 30)
        if name == "with":  # the ring around where the target is
            u, v = (cam.px(mark.points)[0] / _scene.ONE).round().astype(int)
            ring = img[v - 12:v + 13, u - 12:u + 13]
            assert colour_fraction(ring, _draw.MARK, 30) > 0.05, "no ring at the target"
    assert drawn["with"] > 0.001 and drawn["without"] == 0.0, drawn


def test_waypoint_and_plane_of_the_panda_cup_are_drawn() -> None:
    """panda_cup.toml's waypoint (the tool point at 1.25 s) is a target and
    its table bound (z >= 0.15 m all along) a plane, drawn from the side as
    a line at that height; at_fraction and during_fraction scale by T."""
    spec = poe._schema.read_toml(PROBLEMS / "panda_cup.toml")[0]
    target, plane = _marks.marks(spec, 2.5)
    assert target.kind == "target" and target.t0 == target.t1 == 1.25 and len(target.free) == 0
    np.testing.assert_allclose(target.points, [[0.55, 0.0, 0.45]])
    assert plane.kind == "plane" and (plane.t0, plane.t1) == (0.0, 2.5)
    np.testing.assert_allclose(plane.points, [[0.0, 0.0, 0.15]])
    np.testing.assert_allclose(plane.free, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    waypoint, bound = spec["cartesian"][0], spec["cartesian"][1]
    assert _marks.marks({"cartesian": [{**waypoint, "at_fraction": 0.2}]}, 2.5)[0].t0 == 0.5
    (top,) = _marks.marks({"cartesian": [{"link": "l", "during_fraction": [0.2, 0.6],
                                          "upper": {"x": 0.8}}]}, 2.5)
    assert top.kind == "plane" and (top.t0, top.t1) == (0.5, 1.5) and top.points[0, 0] == 0.8
    fig = _figure.figure(MODELS / "panda.urdf", None, spec, 2.5)
    m = still(fig, np.zeros(fig.model.nq))
    stage = _scene.stage([m], [fig], [m.t], "side", None)
    cam = stage.camera((0, 0, 300, 300))
    img = np.full((300, 300, 3), 255, np.uint8)
    _draw.draw_marks(cv2, img, [plane], cam, 0.0, _draw.Style(300), 1.0)
    _, v = (cam.px(plane.points)[0] / _scene.ONE).round().astype(int)
    assert colour_fraction(img[v - 2:v + 3], _draw.MARK, 30) > 0.5, "no line at z = 0.15 m"
    assert colour_fraction(img[:v - 3], _draw.MARK, 30) == 0.0, "marks above the plane"


def bad_inputs(tmp: Path, lifter: Path) -> Dict[str, List[Any]]:
    (tmp / "text.npz").write_text("not a zip")
    np.savez(tmp / "keys.npz", t=np.linspace(0, 1, 5))
    z = dict(np.load(lifter))
    z["problem"] = np.array("nowhere/gone.toml")
    np.savez(tmp / "lost.npz", **z)
    out = tmp / "x.mp4"
    return {
        "no such result file": ["render", tmp / "none.npz", "-o", out],
        "not a result file": ["render", tmp / "text.npz", "-o", out],
        "missing q, joint_names": ["render", tmp / "keys.npz", "-o", out],
        "unknown view 'diagonal'": ["render", lifter, "-o", out, "--view", "diagonal"],
        "unknown codec": ["render", lifter, "-o", out, "--codec", "xvid"],
        "no link named 'hand'": ["render", lifter, "-o", out, "--trail", "hand"],
        "are not the model's": ["render", lifter, "-o", out, "--model",
                                MODELS / "puma762.urdf"],
        "is not found": ["render", tmp / "lost.npz", "-o", out],
        "does not exist": ["render", lifter, "-o", tmp / "no" / "x.mp4"],
        "must be a .mp4": ["render", lifter, "-o", tmp / "x.avi"],
        "nothing to write": ["render", lifter],
        "fps": ["render", lifter, "-o", out, "--fps", "0"],
        "plot: error: " + str(tmp / "keys.npz"): ["plot", tmp / "keys.npz", "-o",
                                                   tmp / "p.png"],
        "must be a .png": ["plot", lifter, "-o", tmp / "p.gif"],
    }


def test_bad_input_is_one_clear_error(lifter: Path, tmp_path: Path) -> None:
    for expected, args in bad_inputs(tmp_path, lifter).items():
        run = poe_cli(*args)
        what = " ".join(map(str, args))
        assert run.returncode == 1, f"poe {what}: exit status {run.returncode}\n{run.stderr}"
        assert "Traceback" not in run.stderr, f"poe {what}:\n{run.stderr}"
        assert run.stderr.startswith(f"poe {args[0]}: error: ") and expected in run.stderr, \
            f"poe {what}: {run.stderr!r} does not say {expected!r}"


@pytest.mark.slow
def test_make_demo_smoke(tmp_path: Path) -> None:
    """make demo at reduced size: its own build folder, the weightlifter
    alone at 15 iterations, every output and the table."""
    missing = subprocess.run([sys.executable, str(ROOT / "tools" / "demo.py"), "--check"],
                             capture_output=True, text=True)
    assert missing.returncode == 0, f"make demo would install: {missing.stdout}"
    env = {k: v for k, v in os.environ.items()
           if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "PYTHONPATH")}
    out = tmp_path / "out"
    run = subprocess.run(["make", "--no-print-directory", "demo", f"BUILD={tmp_path}/build",
                          f"DEMO_OUT={out}", "DEMO_ARGS=--quick"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "[1/1] weightlifter: solving data/problems/weightlifter.toml" in run.stdout
    assert "after 1 s of free fall" in run.stdout  # examples/dynamics_tour ran
    for name in ("weightlifter.npz", "weightlifter.mp4", "weightlifter_vs_initial.mp4",
                 "weightlifter_strip.png", "weightlifter_plots.png", "results.md", "index.html"):
        assert (out / name).stat().st_size > 300, name
    table = (out / "results.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| weightlifter |"))
    status, iterations = (c.strip() for c in row.split("|")[2:4])
    # at most 15 iterations: stopped there, or converged before (Newton's Hessian: 11)
    assert (status, iterations) == ("Maximum_Iterations_Exceeded", "15") or \
        (status == "Solve_Succeeded" and int(iterations) <= 15), table
    assert len(read_video(out / "weightlifter.mp4")) == 46


@pytest.mark.parametrize("module", ["poe.render", "poe.plot"])
def test_docstring_examples(module: str) -> None:
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0, f"{result.failed} doctest failures in {module}"
