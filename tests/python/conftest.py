"""Shared helpers of the Python tests: the tolerance, the example-robot-data
URDFs, the mapping between poe's and Pinocchio's joint orders, and the C
compiler and core for the tests that compile generated C.

Pinocchio (PyPI `pin`) and example-robot-data are the independent reference;
without them the comparisons are skipped, unless POE_TESTS_REQUIRE_PIN=1
(set by `make test`), where a missing reference is an error.
"""
from __future__ import annotations

import contextlib
import io
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Sequence

import numpy as np
import pytest

try:
    import poe
    import poe.cli
except ImportError as e:  # pragma: no cover
    raise ImportError(f"{e}: build the package first (make test-py, or pip install "
                      "./bindings/python)") from e

ROOT = Path(__file__).resolve().parents[2]
CC = os.environ.get("CC", "cc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O2"]

# Agreement with Pinocchio: |poe - pin| <= TOL * max(1, max |pin|) entrywise.
TOL = 1e-9

REQUIRE_PIN = os.environ.get("POE_TESTS_REQUIRE_PIN") == "1"


def import_pinocchio() -> Any:
    if REQUIRE_PIN:
        import pinocchio
        return pinocchio
    return pytest.importorskip("pinocchio")


def assert_close(actual: np.ndarray, expected: np.ndarray, what: str, tol: float = TOL) -> None:
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} vs {expected.shape}"
    scale = max(1.0, float(np.max(np.abs(expected)))) if expected.size else 1.0
    err = float(np.max(np.abs(actual - expected))) if expected.size else 0.0
    assert err <= tol * scale, (f"{what}: worst error {err:.3e} > tolerance {tol:g} x scale "
                                f"{scale:.3g}")



def central_differences(f: Callable[..., np.ndarray], args: Sequence[np.ndarray], k: int,
                        h: float = 1e-6) -> np.ndarray:
    """d f(*args) / d args[k] by central differences: column j from steps of
    +-h in entry j of args[k]. f takes batches (N, n) of each argument: one
    call each side, the other arguments repeated."""
    n = len(args[k])
    E = np.eye(n) * h
    tiled = [np.tile(a, (n, 1)) for a in args]
    plus, minus = list(tiled), list(tiled)
    plus[k], minus[k] = args[k] + E, args[k] - E
    return (f(*plus) - f(*minus)).T / (2 * h)


_robots: Dict[str, Path] = {}


def robots_dir() -> Path:
    """example-robot-data's robots/ folder (from its cmeel prefix)."""
    if "dir" not in _robots:
        try:
            prefix = subprocess.run([sys.executable, "-m", "cmeel", "cmake"], check=True,
                                    capture_output=True, text=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            prefix = ""
        path = Path(prefix) / "share" / "example-robot-data" / "robots"
        if not path.is_dir():
            if REQUIRE_PIN:
                raise RuntimeError(f"example-robot-data not found (looked in {path})")
            pytest.skip("example-robot-data not installed")
        _robots["dir"] = path
    return _robots["dir"]


class PinRef:
    """A Pinocchio model of the same URDF and the joint-order map: poe joint
    i is Pinocchio's velocity index iv[i] (and configuration index iq[i])."""

    def __init__(self, model: poe.Model, pin_model: Any) -> None:
        pin = import_pinocchio()
        self.pin = pin
        self.model = pin_model
        self.data = pin_model.createData()
        assert pin_model.nq == pin_model.nv == model.nq, (
            f"Pinocchio has nq {pin_model.nq}, nv {pin_model.nv}; poe has {model.nq} joints")
        ids = [pin_model.getJointId(name) for name in model.joint_names]
        assert all(0 < i < pin_model.njoints for i in ids), "a joint name unknown to Pinocchio"
        self.iv = np.array([pin_model.joints[i].idx_v for i in ids])
        self.iq = np.array([pin_model.joints[i].idx_q for i in ids])

    def q(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nq)
        out[self.iq] = q
        return out

    def v(self, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.iv] = v
        return out

    def back(self, x: np.ndarray) -> np.ndarray:
        """A Pinocchio vector (nv,) or matrix (nv, nv) in poe's joint order."""
        x = np.asarray(x)
        return x[self.iv] if x.ndim == 1 else x[np.ix_(self.iv, self.iv)]

    def jacobian_back(self, J: np.ndarray) -> np.ndarray:
        """Pinocchio's (v, w) rows to poe's (w, v), columns in poe's order."""
        J = np.asarray(J).reshape(6, -1)  # eigenpy returns a 6 x 1 matrix as a vector
        return np.vstack([J[3:], J[:3]])[:, self.iv]

    @staticmethod
    def symmetric(M: np.ndarray) -> np.ndarray:
        """Pinocchio fills the upper triangle of the mass matrix."""
        return np.triu(M) + np.triu(M, 1).T


def pin_from_urdf_string(text: str) -> Any:
    return import_pinocchio().buildModelFromXML(text)


def pin_from_urdf(path: Path) -> Any:
    """Pinocchio's model of a URDF file, mimic joints as its JointModelMimic
    (the independent joints are the model's, as poe's)."""
    return import_pinocchio().buildModelFromUrdf(str(path), mimic=True)


@pytest.fixture(scope="session")
def robots() -> Path:
    return robots_dir()


@pytest.fixture(scope="session")
def ur5(robots: Path) -> poe.Model:
    return poe.Model.from_urdf(robots / "ur_description" / "urdf" / "ur5_robot.urdf")


@pytest.fixture
def arm() -> poe.Model:
    return poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)


@pytest.fixture(scope="session")
def libpoe(tmp_path_factory: pytest.TempPathFactory) -> List[str]:
    """The C core to link: POE_LIBPOE_A (make test passes the double build's
    libpoe.a) or the sources themselves."""
    if shutil.which(CC) is None:
        pytest.skip(f"no C compiler ({CC})")
    lib = os.environ.get("POE_LIBPOE_A")
    if lib and Path(lib).is_file():
        return [lib]
    out = tmp_path_factory.mktemp("libpoe")
    objs = []
    for src in sorted((ROOT / "libpoe").glob("*.c")):
        obj = out / (src.stem + ".o")
        subprocess.run([CC, *CFLAGS, "-I", str(ROOT / "include"), "-c", str(src), "-o", str(obj)],
                       check=True)
        objs.append(str(obj))
    return objs


@dataclass
class CliRun:
    code: int
    out: str
    err: str


def run_cli(*args: Any) -> CliRun:
    """`poe ARGS...` (poe.cli.main) in this process, its exit status and
    output captured: what the console script does, without starting Python.
    An exception that escapes main fails the test (as a traceback would)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = poe.cli.main([str(a) for a in args])
    return CliRun(code, out.getvalue(), err.getvalue())
