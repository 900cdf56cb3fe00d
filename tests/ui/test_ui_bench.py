"""`hapticchat bench ui` as a user runs it (real Chromium, real server, one JSON line)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import require_tools

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.browser
def test_bench_ui_reports_fps_latency_and_drops() -> None:
    require_tools("chromium", install="apt-get install chromium")
    result = subprocess.run(
        [sys.executable, "-m", "hapticchat", "bench", "ui", "--seconds", "1.5", "--fps", "20",
         "--json"], capture_output=True, text=True, cwd=ROOT, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert 29 <= report["frames_put"] <= 31  # 1.5 s at 20 fps
    assert report["frames_drawn"] + report["dropped"] == report["frames_put"]
    assert report["frames_drawn"] >= 15  # 20 fps of 640x480 is easy even on a shared machine
    assert 0 < report["latency_ms"]["p50"] <= report["latency_ms"]["p95"] < 1000


def test_bench_ui_without_chromium_is_one_clear_line(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "hapticchat", "bench", "ui", "--seconds", "0.2",
         "--chromium", str(tmp_path / "no-chromium")],
        capture_output=True, text=True, cwd=ROOT, timeout=120, check=False)
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1].startswith(f"{tmp_path / 'no-chromium'}: cannot")
    assert "Traceback" not in result.stderr
