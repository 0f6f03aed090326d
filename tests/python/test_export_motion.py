"""`poe export-motion`: a solved Puma motion as a C header (a C program
evaluates the spline from it; README's servo example and the servo loop
firmware compile with it), as CSV and as the JSON of a ROS
JointTrajectory; the numbers of each read back equal the result's B-spline
sampled, and the torques RNEA's."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import List

import numpy as np
import pytest

import poe
from conftest import CC, CFLAGS, ROOT, run_cli
from poe import _cproblem

pytestmark = pytest.mark.skipif(not _cproblem.HAVE_OPTIMIZER, reason="built without Ipopt")

PUMA = f"""[model]
urdf = "{ROOT / 'data' / 'models' / 'puma762.urdf'}"
[trajectory]
degree = 3
control_points = 6
duration = 2.0
[start]
q = [0.0, -0.8, 0.2, 0.0, 0.6, 0.0]
[goal]
q = [0.6, -0.5, -0.2, 0.5, 0.2, 0.8]
"""
RELATIVE = 1e-12


@pytest.fixture(scope="module")
def puma(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the Puma problem p.toml and its result lift.npz."""
    d = tmp_path_factory.mktemp("puma")
    (d / "p.toml").write_text(PUMA)
    r = run_cli("solve", d / "p.toml", "-o", d / "lift.npz", "--quiet", "--max-iter", "30")
    assert r.code in (0, 3), r.err
    return d


def compile_c(tmp: Path, source: str, libpoe: List[str], *include: Path) -> Path:
    (tmp / "main.c").write_text(source)
    exe = tmp / "main"
    flags = [f"-I{p}" for p in (ROOT / "include", *include)]
    run = subprocess.run([CC, *CFLAGS, *flags, str(tmp / "main.c"), *libpoe, "-lm", "-o",
                          str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    run = subprocess.run([CC, *CFLAGS, "-DPOE_FLOAT", *flags, "-fsyntax-only",
                          str(tmp / "main.c")], capture_output=True, text=True)
    assert run.returncode == 0, f"float build:\n{run.stderr}"
    return exe


EVALUATE = r"""
#include <stdio.h>
#include "poe/poe.h"
#include "lift.h"

int main(void)
{
    static const char *names[] = LIFT_JOINT_NAMES;
    poe_bspline b;
    poe_real q[LIFT_N], qd[LIFT_N], qdd[LIFT_N];
    double t;
    int j;
    if (poe_bspline_uniform(&b, LIFT_DEGREE, LIFT_M, 0, LIFT_T) != POE_OK)
        return 2;
    printf("%d %d %d %.17g\n", LIFT_DEGREE, LIFT_N, LIFT_M, (double)LIFT_T);
    for (j = 0; j < LIFT_N; ++j)
        printf("%s\n", names[j]);
    while (scanf("%lf", &t) == 1) {
        if (poe_bspline_eval(&b, LIFT_P, LIFT_N, (poe_real)t, q, qd, qdd, NULL) != POE_OK)
            return 3;
        for (j = 0; j < LIFT_N; ++j)
            printf("%.17g %.17g %.17g\n", (double)q[j], (double)qd[j], (double)qdd[j]);
    }
    return 0;
}
"""


def test_c_header_evaluates_to_the_result(puma: Path, tmp_path: Path, libpoe: List[str]) -> None:
    r = run_cli("export-motion", puma / "lift.npz", "-o", tmp_path / "lift.h", "--format", "c",
                "--name", "LIFT")
    assert r.code == 0 and "wrote" in r.out, r.err
    exe = compile_c(tmp_path, EVALUATE, libpoe, tmp_path)
    result = poe.Result.load(puma / "lift.npz")
    ts = np.linspace(0, result.duration, 17)
    run = subprocess.run([str(exe)], input=" ".join("%.17g" % t for t in ts), capture_output=True,
                         text=True, check=True)
    lines = run.stdout.splitlines()
    degree, n, m, T = lines[0].split()
    assert (int(degree), int(n), int(m)) == (3, 6, 6) and float(T) == result.duration
    assert tuple(lines[1:7]) == result.joint_names
    got = np.array([[float(x) for x in ln.split()] for ln in lines[7:]]).reshape(17, 6, 3)
    for k, want in enumerate(result.spline().sample(ts)):
        np.testing.assert_allclose(got[:, :, k], want, rtol=RELATIVE,
                                   atol=RELATIVE * np.abs(want).max())


def readme_servo_block() -> str:
    text = (ROOT / "README.md").read_text()
    blocks = [b for b in re.findall(r"```c\n(.*?)```", text, re.S) if "lift_spline.h" in b]
    assert len(blocks) == 1, "README.md: the servo example (#include \"lift_spline.h\")"
    return blocks[0]


def test_readme_servo_example_compiles_and_computes_the_torque(puma: Path, tmp_path: Path,
                                                               libpoe: List[str]) -> None:
    """The README's servo loop as written, with the model of
    examples/servo/puma762.h as its robot_model.h and lift_spline.h from
    export-motion; a main calls servo_init and one servo_tick, whose torque
    is RNEA of the PD-corrected reference (Python, the same formula)."""
    assert run_cli("export-motion", puma / "lift.npz", "-o", tmp_path / "lift_spline.h",
                   "--name", "LIFT").code == 0
    (tmp_path / "robot_model.h").write_text('#include "servo/puma762.h"\n#define robot puma762\n')
    block = readme_servo_block()
    main = r"""
#include <stdio.h>
int main(void)
{
    const poe_real q[6] = {0.1, -0.7, 0.1, 0.2, 0.5, 0.3}, qd[6] = {0.2, 0, -0.1, 0, 0.3, 0};
    poe_real tau[6];
    int j;
    if (servo_init() != 0)
        return 1;
    servo_tick((poe_real)0.7, q, qd, tau);
    for (j = 0; j < 6; ++j)
        printf("%.17g\n", (double)tau[j]);
    return 0;
}
"""
    exe = compile_c(tmp_path, block + main, libpoe, tmp_path, ROOT / "examples")
    tau = np.array([float(x) for x in subprocess.run([str(exe)], capture_output=True, text=True,
                                                     check=True).stdout.split()])
    kp, kd = (float(re.search(rf"#define {k} \(\(poe_real\)([0-9.]+)\)", block).group(1))
              for k in ("KP", "KD"))
    q, qd = np.array([0.1, -0.7, 0.1, 0.2, 0.5, 0.3]), np.array([0.2, 0, -0.1, 0, 0.3, 0])
    qr, qdr, qddr = poe.Result.load(puma / "lift.npz").spline().sample(0.7)
    model = poe.Model.from_urdf(ROOT / "data" / "models" / "puma762.urdf")
    want = model.inverse_dynamics(q, qd, qddr + kp * (qr - q) + kd * (qdr - qd))
    np.testing.assert_allclose(tau, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_servo_path_is_an_exported_header(puma: Path, tmp_path: Path, libpoe: List[str]) -> None:
    """examples/servo/path.h has the names export-motion --name SERVO_PATH
    writes, and the servo loop built with an exported plan in its place
    tracks it (servo_loop --ticks: the simulated arm, the same model)."""
    assert run_cli("export-motion", puma / "lift.npz", "-o", tmp_path / "path.h", "--name",
                   "SERVO_PATH").code == 0
    exported = (tmp_path / "path.h").read_text()
    committed = (ROOT / "examples" / "servo" / "path.h").read_text()
    names = lambda text: re.findall(r"#define (SERVO_PATH_\w+)|poe_real (SERVO_PATH_\w+\[.*\])",
                                    text)  # noqa: E731
    assert names(exported) == names(committed)
    shutil.copytree(ROOT / "examples" / "servo", tmp_path / "fw" / "servo")
    shutil.copy(ROOT / "examples" / "servo_loop.c", tmp_path / "fw")
    (tmp_path / "fw" / "servo" / "path.h").write_text(exported)
    exe = tmp_path / "servo_loop"
    run = subprocess.run([CC, *CFLAGS, f"-I{ROOT / 'include'}", str(tmp_path / "fw" /
                                                                    "servo_loop.c"),
                          *libpoe, "-lm", "-o", str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    run = subprocess.run([str(exe), "--ticks", "2000"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout
    error = float(re.search(r"max error ([0-9.e+-]+) rad", run.stdout).group(1))
    assert error < 1e-3, run.stdout


def test_csv_round_trip(puma: Path, tmp_path: Path) -> None:
    result = poe.Result.load(puma / "lift.npz")
    r = run_cli("export-motion", puma / "lift.npz", "-o", tmp_path / "m.csv", "--format", "csv",
                "--rate", "100")
    assert r.code == 0 and "201 samples of 6 joints" in r.out, (r.out, r.err)
    head = (tmp_path / "m.csv").read_text().splitlines()[0].split(",")
    assert head[:2] == ["t [s]", "q.joint1 [rad]"] and "qd.joint6 [rad/s]" in head
    assert "qdd.joint2 [rad/s^2]" in head and head[-1] == "tau.joint6 [N m]"
    data = np.loadtxt(tmp_path / "m.csv", delimiter=",", skiprows=1)
    t = data[:, 0]
    np.testing.assert_array_equal(t, np.arange(201) / 100)  # t = k / rate, up to T = 2 s
    q, qd, qdd, tau = (np.ascontiguousarray(data[:, 1 + 6 * i:7 + 6 * i]) for i in range(4))
    for got, want in zip((q, qd, qdd), result.spline().sample(t)):
        np.testing.assert_allclose(got, want, rtol=RELATIVE, atol=RELATIVE * np.abs(want).max())
    model = poe.Model.from_urdf(ROOT / "data" / "models" / "puma762.urdf")
    want = model.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    # without --rate: the result's own samples, exactly
    assert run_cli("export-motion", puma / "lift.npz", "-o", tmp_path / "own.csv", "--format",
                   "csv").code == 0
    own = np.loadtxt(tmp_path / "own.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(own, np.column_stack([result.t, result.q, result.qd,
                                                        result.qdd, result.tau]))


def test_json_is_a_ros_joint_trajectory(puma: Path, tmp_path: Path) -> None:
    result = poe.Result.load(puma / "lift.npz")
    r = run_cli("export-motion", puma / "lift.npz", "-o", tmp_path / "m.json", "--format",
                "json", "--rate", "7.3")
    assert r.code == 0, r.err
    msg = json.loads((tmp_path / "m.json").read_text())
    assert msg["joint_names"] == list(result.joint_names) and msg["header"]["frame_id"] == ""
    points = msg["points"]
    t = np.array([p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"]
                  for p in points])
    assert all(0 <= p["time_from_start"]["nanosec"] < 10**9 for p in points)
    times = np.append(np.arange(15) / 7.3, 2.0)  # k / rate, and T (2 s is not on the grid)
    np.testing.assert_allclose(t, times, rtol=0, atol=1e-9)
    exact = np.array([p["time_from_start"]["sec"] for p in points]) + \
        np.array([p["time_from_start"]["nanosec"] for p in points]) / 1e9
    q, qd, qdd = result.spline().sample(np.clip(exact, 0, result.duration))
    for field, want in (("positions", q), ("velocities", qd), ("accelerations", qdd)):
        got = np.array([p[field] for p in points])
        np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-8 * np.abs(want).max())
    model = poe.Model.from_urdf(ROOT / "data" / "models" / "puma762.urdf")
    got = np.array([p["effort"] for p in points])
    want = model.inverse_dynamics(*result.spline().sample(times))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_refusals(puma: Path, tmp_path: Path) -> None:
    result = poe.Result.load(puma / "lift.npz")
    bent = poe.Result(**{**result.__dict__, "q": result.q + 0.1, "problem": ""})
    bent.save(tmp_path / "bent.npz")
    (tmp_path / "junk.npz").write_text("not an archive")
    for args, message in [
            ((puma / "lift.npz", "--rate", "10"), "--rate is for the samples of csv and json"),
            ((puma / "lift.npz", "--format", "csv", "--name", "X"), "--name is the C prefix"),
            ((puma / "lift.npz", "--name", "1X"), "not the start of a C identifier"),
            ((tmp_path / "bent.npz",), "needs the joints' B-spline"),
            ((tmp_path / "bent.npz", "--format", "json", "--rate", "5"),
             "needs the joints' B-spline"),
            ((tmp_path / "junk.npz",), "not a result file of poe solve"),
            ((tmp_path / "none.npz",), "cannot read it")]:
        r = run_cli("export-motion", *args, "-o", tmp_path / "out")
        assert r.code == 1 and message in r.err and len(r.err.splitlines()) == 1, (args, r.err)
    ok = poe.Result(**{**result.__dict__, "problem": str(tmp_path / "gone.toml")})
    ok.save(tmp_path / "moved.npz")
    r = run_cli("export-motion", tmp_path / "moved.npz", "-o", tmp_path / "out", "--format",
                "csv", "--rate", "5")
    assert r.code == 1 and "gone.toml, which is not found" in r.err, r.err
    r = run_cli("export-motion", puma / "lift.npz", "-o", "-")
    assert r.code == 0 and r.out.startswith("/* MOTION: the motion of lift.npz")
