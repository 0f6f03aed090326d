"""The firmware's models are what `poe export-c` makes of their URDFs
today: examples/servo/puma762.h of data/models/puma762.urdf (the servo
loop's) and examples/servo/ur5.h of example-robot-data's UR5 (the emulator
test's RNEA alone, make firmware-test). Regenerate them with `make
servo-model` after a change to either side."""
from __future__ import annotations

from pathlib import Path

import pytest

import poe
from conftest import robots_dir

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name, folder, urdf", [
    ("puma762", ROOT, "data/models/puma762.urdf"),
    ("ur5", None, "ur_description/urdf/ur5_robot.urdf"),
])
def test_servo_model_is_up_to_date(monkeypatch: pytest.MonkeyPatch, name: str,
                                   folder: Path | None, urdf: str) -> None:
    monkeypatch.chdir(folder or robots_dir())  # the header names the URDF by this relative path
    text = poe.Model.from_urdf(urdf).export_c(name)
    committed = (ROOT / "examples" / "servo" / f"{name}.h").read_text()
    assert text == committed, f"examples/servo/{name}.h is stale: run make servo-model"
