"""The servo loop's model (examples/servo/puma762.h) is what `poe export-c`
makes of data/models/puma762.urdf today: regenerate it with `make
servo-model` after a change to either."""
from __future__ import annotations

from pathlib import Path

import pytest

import poe

ROOT = Path(__file__).resolve().parents[2]


def test_servo_model_is_up_to_date(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)  # the header names the URDF by this relative path
    text = poe.Model.from_urdf("data/models/puma762.urdf").export_c("puma762")
    committed = (ROOT / "examples" / "servo" / "puma762.h").read_text()
    assert text == committed, "examples/servo/puma762.h is stale: run make servo-model"
