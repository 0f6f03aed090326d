"""model.export_c and `poe export-c`: the generated C compiles warning-free
with the C core (double and float), validates, and its RNEA, run by a
small C program, agrees with Python's inverse_dynamics."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import List

import numpy as np

import poe
import poe.cli
from conftest import CC, CFLAGS, ROOT
from urdfgen import random_urdf

PROGRAM = r"""
/* Reads states (q, qd, qdd: 3 n numbers each) from stdin, prints tau. */
#include <stdio.h>
#include "poe/poe.h"
#include MODEL_FILE

int main(void)
{
    static poe_data d;
    poe_real x[3 * POE_MAX_JOINTS], tau[POE_MAX_JOINTS];
    double v;
    const int n = MODEL.n;
    int i, st;
    if (POE_CONFIG_CHECK() != POE_OK || (st = poe_model_validate(&MODEL)) != POE_OK) {
        printf("invalid model: %s (joint %d)\n", poe_status_string(poe_model_validate(&MODEL)),
               poe_model_first_invalid_joint(&MODEL));
        return 3;
    }
    for (;;) {
        for (i = 0; i < 3 * n; ++i)
            if (scanf("%lf", &v) == 1)
                x[i] = (poe_real)v;
            else
                return 0;
        if ((st = poe_rnea(&MODEL, &d, x, x + n, x + 2 * n, tau)) != POE_OK) {
            printf("poe_rnea: %s\n", poe_status_string(st));
            return 4;
        }
        for (i = 0; i < n; ++i)
            printf("%.17g%c", (double)tau[i], i + 1 < n ? ' ' : '\n');
    }
}
"""


def build(tmp: Path, c_text: str, name: str, libpoe: List[str]) -> Path:
    (tmp / "model.c").write_text(c_text)
    (tmp / "main.c").write_text(PROGRAM)
    exe = tmp / "rnea"
    cmd = [CC, *CFLAGS, "-I", str(ROOT / "include"), f"-DMODEL={name}",
           '-DMODEL_FILE="model.c"', str(tmp / "main.c"), *libpoe, "-lm", "-o", str(exe)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    assert run.returncode == 0, f"{' '.join(cmd)}\n{run.stderr}"
    # The same file must also compile for a float build of the core.
    run = subprocess.run([CC, *CFLAGS, "-DPOE_FLOAT", "-I", str(ROOT / "include"),
                          f"-DMODEL={name}", '-DMODEL_FILE="model.c"', "-fsyntax-only",
                          str(tmp / "main.c")], capture_output=True, text=True)
    assert run.returncode == 0, f"float build:\n{run.stderr}"
    return exe


def c_rnea(exe: Path, states: np.ndarray) -> np.ndarray:
    text = "\n".join(" ".join("%.17g" % x for x in row) for row in states) + "\n"
    run = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True)
    return np.array([[float(x) for x in line.split()] for line in run.stdout.splitlines()])


def check_model(model: poe.Model, name: str, tmp: Path, libpoe: List[str], seed: int) -> None:
    exe = build(tmp, model.export_c(name), name, libpoe)
    rng = np.random.default_rng(seed)
    n = model.nq
    q, qd, qdd = (rng.uniform(-2, 2, (6, n)) for _ in range(3))
    tau = model.inverse_dynamics(q, qd, qdd)
    got = c_rnea(exe, np.hstack([q, qd, qdd]))
    scale = max(1.0, float(np.abs(tau).max()))
    assert got.shape == tau.shape
    err = float(np.abs(got - tau).max())
    assert err <= 1e-12 * scale, f"{name}: C RNEA vs Python, worst error {err:.3e}"


def test_export_ur5_compiles_and_matches(ur5: poe.Model, tmp_path: Path,
                                         libpoe: List[str]) -> None:
    check_model(ur5, "ur5", tmp_path, libpoe, 1)


def test_export_random_tree_with_gravity(tmp_path: Path, libpoe: List[str]) -> None:
    model = poe.Model.from_urdf_string(random_urdf(20, 40), source="random20.urdf")
    model.gravity = [0.5, -1.0, -9.0]
    check_model(model, "tree", tmp_path, libpoe, 2)


def test_export_is_exact(ur5: poe.Model) -> None:
    """Every number is printed with %.17g: reading them back gives the same doubles."""
    text = ur5.export_c("ur5")
    m = ur5._m
    for i in range(ur5.nq):
        for r in range(3):
            assert ("%.17g" % m.M[i].R[r][0]) in text
        for k in range(6):
            assert ("%.17g" % m.G[i].I[k]) in text
    assert "static const poe_model ur5 = {" in text


def test_export_header_names_source_and_joints(ur5: poe.Model, robots: Path) -> None:
    text = ur5.export_c("arm")
    header = text.split("*/")[0]
    assert "ur5_robot.urdf" in header
    for i, name in enumerate(ur5.joint_names):
        assert f"{i:2d}  {name}" in header
    assert "#if POE_MAX_JOINTS < 6" in text


def test_continuous_limits_export_as_infinity(robots: Path) -> None:
    model = poe.Model.from_urdf(robots / "kinova_description/robots/kinova.urdf")
    text = model.export_c("kinova")
    assert "-INFINITY" in text and "#include <math.h>" in text


def test_cli_export_c(tmp_path: Path, robots: Path, libpoe: List[str]) -> None:
    urdf = robots / "ur_description/urdf/ur5_robot.urdf"
    out = tmp_path / "model.c"
    run = subprocess.run([sys.executable, "-m", "poe", "export-c", str(urdf), "-o", str(out),
                          "--name", "arm", "--gravity", "0", "0", "-9.80665"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    model = poe.Model.from_urdf(urdf)
    model.gravity = [0, 0, -9.80665]
    assert out.read_text() == model.export_c("arm")
    exe = build(tmp_path, out.read_text(), "arm", libpoe)
    states = np.hstack([np.full((1, 6), 0.3), np.zeros((1, 6)), np.zeros((1, 6))])
    np.testing.assert_allclose(c_rnea(exe, states)[0],
                               model.gravity_torque(np.full(6, 0.3)), rtol=1e-12, atol=1e-12)


def test_cli_default_name_and_stdout(robots: Path) -> None:
    urdf = robots / "ur_description/urdf/ur5_robot.urdf"
    assert poe.cli.main(["export-c", str(urdf), "-o", os.devnull]) == 0
    run = subprocess.run([sys.executable, "-m", "poe", "export-c", str(urdf)],
                         capture_output=True, text=True, check=True)
    assert "static const poe_model ur5 = {" in run.stdout


def test_cli_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    run = subprocess.run([sys.executable, "-m", "poe", "export-c", str(bad)],
                         capture_output=True, text=True)
    assert run.returncode == 1
    assert "poe export-c: error:" in run.stderr and "not well-formed" in run.stderr
    run = subprocess.run([sys.executable, "-m", "poe", "export-c", str(tmp_path / "none.urdf")],
                         capture_output=True, text=True)
    assert run.returncode == 1 and "cannot read URDF file" in run.stderr
    run = subprocess.run([sys.executable, "-m", "poe"], capture_output=True, text=True)
    assert run.returncode == 2 and "export-c" in run.stderr


def test_console_script_is_declared() -> None:
    from importlib.metadata import entry_points

    scripts = entry_points(group="console_scripts")
    assert any(ep.name == "poe" and ep.value == "poe.cli:main" for ep in scripts)
