"""The results page of make demo (tools/demo.py write_page), opened in
headless Chromium (Debian's chromium, installed by tools/setup.sh): every
video on it decodes (its readyState and duration, which a script in the
page writes into the DOM that Chromium dumps), the screenshot is a picture,
and the page loads nothing from the network. The page comes from
tools/demo.py --quick (the weightlifter at 15 iterations, small videos)."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import List

import numpy as np
import pytest

import poe

ROOT = Path(__file__).resolve().parents[2]
REQUIRE = os.environ.get("POE_TESTS_REQUIRE_PIN") == "1"  # make test: tools/setup.sh installed it
if REQUIRE:
    import cv2
else:
    cv2 = pytest.importorskip("cv2")


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        exe = shutil.which(name)
        if exe:
            return exe
    if REQUIRE:
        raise RuntimeError("no chromium: apt-get install -y --no-install-recommends chromium "
                           "(tools/setup.sh)")
    pytest.skip("no chromium (apt-get install chromium)")


def headless(page: Path, profile: Path, *args: str) -> subprocess.CompletedProcess:
    """Chromium without a sandbox (root), GPU or any background network
    traffic, given 5 s of virtual time for the page's videos to load. The
    sanitizer runtime that make test-py-asan preloads into the interpreter
    is kept out of the browser, which it would stall."""
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS")}
    return subprocess.run(
        [chromium(), "--headless=new", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", "--no-first-run",
         "--no-default-browser-check", "--metrics-recording-only", f"--user-data-dir={profile}",
         "--virtual-time-budget=5000", *args, page.as_uri()],
        capture_output=True, text=True, timeout=120, env=env)


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("page")
    env = dict(os.environ, PYTHONPATH=str(Path(poe.__file__).resolve().parents[1]))
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "demo.py"), "--quick", "--out",
                          str(out)], capture_output=True, text=True, env=env, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert f"wrote {out}/results.md and {out}/index.html" in run.stdout, run.stdout
    return out / "index.html"


def test_every_video_decodes(page: Path, tmp_path: Path) -> None:
    run = headless(page, tmp_path / "profile", "--dump-dom")
    assert run.returncode == 0, run.stderr[-2000:]
    videos = re.findall(r'<video src="([^"]+)"[^>]*data-status="([^"]+)" '
                        r'data-expected="([0-9.]+)"', run.stdout)
    assert len(videos) == 2, f"{len(videos)} videos on the page"
    for src, status, expected in videos:
        found = re.search(rf'id="{re.escape(status)}">([^<]*)<', run.stdout)
        assert found, f"{src}: no status in the page"
        seen = re.fullmatch(r"readyState (\d) duration ([0-9.]+)", found.group(1))
        assert seen, f"{src}: the browser says {found.group(1)!r}"
        assert int(seen.group(1)) == 4, f"{src}: readyState {seen.group(1)}, expected 4 (enough)"
        assert abs(float(seen.group(2)) - float(expected)) < 0.05, \
            f"{src}: duration {seen.group(2)} s, written {expected} s"


def test_screenshot_is_a_picture(page: Path, tmp_path: Path) -> None:
    shot = tmp_path / "shot.png"
    run = headless(page, tmp_path / "profile", f"--screenshot={shot}", "--window-size=1200,1600")
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    img = cv2.imread(str(shot))
    assert img is not None and img.shape[:2] == (1600, 1200), None if img is None else img.shape
    inked = float(np.mean(np.any(img < 200, axis=2)))
    colours = len(np.unique(img.reshape(-1, 3) // 16, axis=0))
    assert inked > 0.03 and colours > 30, f"{inked:.3f} of it inked, {colours} colours"


def test_the_page_carries_its_pictures_and_fetches_nothing(page: Path) -> None:
    text = page.read_text()
    sources: List[str] = re.findall(r'(?:src|href)="([^"]+)"', text)
    assert sources and not [s for s in sources if re.match(r"[a-z]+://", s)], sources
    images = re.findall(r'<img src="([^"]{0,30})', text)
    assert len(images) == 2 and all(s.startswith("data:image/png;base64,") for s in images)
    for src in re.findall(r'<video src="([^"]+)"', text):
        assert (page.parent / src).is_file(), f"{src} is not beside the page"
    assert "<td>weightlifter" in text or '<a href="#weightlifter">weightlifter</a>' in text
