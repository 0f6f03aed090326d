"""`pip install -e bindings/python` in a fresh virtual environment.

make test builds the package non-editable (pip install --target); this test
covers the editable install: a fresh venv (offline: it sees the system's
numpy, cffi and setuptools, and pip gets no index), a copy of the repository's
bindings/python, libpoe and include (so that the checkout stays clean), then
import from elsewhere, the console script, and an edit of the Python sources
seen without reinstalling.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def run(cmd, cwd: Path, env: dict) -> str:
    done = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True)
    assert done.returncode == 0, f"{' '.join(map(str, cmd))}\n{done.stdout}\n{done.stderr}"
    return done.stdout


@pytest.mark.slow
def test_editable_install_in_a_fresh_venv(tmp_path: Path) -> None:
    repo = tmp_path / "repo"
    junk = shutil.ignore_patterns("build", "*.egg-info", "libpoe", "_poe_cffi*", "__pycache__",
                                  "*.o")
    shutil.copytree(ROOT / "bindings" / "python", repo / "bindings" / "python", ignore=junk)
    shutil.copytree(ROOT / "libpoe", repo / "libpoe", ignore=shutil.ignore_patterns("*.o"))
    shutil.copytree(ROOT / "include", repo / "include")
    env_dir = tmp_path / "venv"
    venv.create(env_dir, system_site_packages=True, with_pip=True)
    py = env_dir / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PIP_NO_INDEX"] = "1"
    run([py, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
         "--no-build-isolation", "--no-deps", "-e", repo / "bindings" / "python"], tmp_path, env)

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = run([py, "-c", "import numpy as np, poe; "
                         "m = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF); "
                         "print(poe.__file__); print(m.gravity_torque(np.zeros(2)).round(4))"],
              elsewhere, env)
    where, torque = out.splitlines()
    assert Path(where).resolve().is_relative_to((repo / "bindings" / "python").resolve())
    assert torque == "[-9.81   -2.4525]"

    urdf = elsewhere / "arm.urdf"
    out = run([py, "-c", "import poe; print(poe.examples.TWO_LINK_URDF, end='')"], elsewhere,
              env)
    urdf.write_text(out)
    c_file = elsewhere / "arm.c"
    run([env_dir / "bin" / "poe", "export-c", urdf, "-o", c_file, "--name", "arm"], elsewhere,
        env)
    assert "static const poe_model arm = {" in c_file.read_text()

    # Editable: a change to the sources shows without reinstalling.
    init = repo / "bindings" / "python" / "poe" / "__init__.py"
    init.write_text(init.read_text() + "\nEDITED = True\n")
    assert run([py, "-c", "import poe; print(poe.EDITED)"], elsewhere, env).strip() == "True"
