"""The URDF fuzz corpus and the inputs of crashes found by fuzzing (and
fixed) replayed through the fuzz harness's invariant (tests/fuzz/fuzz_urdf.py):
each input gives a Model or a ModelError with a message, and every
algorithm on a Model gives finite numbers or a ValueError with a message."""
from __future__ import annotations

from pathlib import Path
from typing import List

import fuzz_urdf  # tests/fuzz, on pytest's pythonpath (pytest.ini)
import pytest

ROOT = Path(__file__).resolve().parents[2]

INPUTS: List[Path] = sorted(p for d in ("corpus", "regressions")
                            for p in (ROOT / "tests" / "fuzz" / d / "urdf").glob("*")
                            if p.is_file() and not p.name.startswith("."))


def test_corpus_is_there() -> None:
    assert len(INPUTS) >= 10, f"{len(INPUTS)} URDF fuzz inputs in tests/fuzz"


@pytest.mark.parametrize("path", INPUTS, ids=[p.name[:24] for p in INPUTS])
def test_fuzz_input(path: Path) -> None:
    fuzz_urdf.check(path.read_bytes())


def test_mutation_loop_runs(tmp_path: Path) -> None:
    """The fallback without atheris: a few hundred mutants, no finding."""
    seeds = ROOT / "tests" / "fuzz" / "corpus" / "urdf"
    assert fuzz_urdf._fallback(["-runs=300", "-seed=7",
                                f"-artifact_prefix={tmp_path}/", str(seeds)]) == 0
