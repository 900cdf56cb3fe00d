"""Screen <-> frame mapping of the toucher's full-screen, letterboxed video; `call` errors."""

from __future__ import annotations

import subprocess
import sys

import pytest

from hapticchat.apps.callparts import frame_to_screen, screen_to_frame
from hapticchat.paths import project_root
from hapticchat.settings import ScreenSettings

SCREEN = ScreenSettings()  # the paper's Dell: 380 x 300 mm, 1280 x 1024 px


def test_letterbox_bars_map_to_no_frame_point() -> None:
    # 640x480 scaled by 2 fills 1280x960: 32 px bars at top and bottom = 9.375 mm each.
    bar_mm = 32 * 300.0 / 1024
    assert screen_to_frame(190.0, bar_mm - 0.1, SCREEN, 640, 480) is None
    assert screen_to_frame(190.0, 300.0 - bar_mm + 0.1, SCREEN, 640, 480) is None
    fx, fy = screen_to_frame(0.0, bar_mm, SCREEN, 640, 480) or (-1.0, -1.0)
    assert (fx, fy) == (pytest.approx(0.0), pytest.approx(0.0, abs=1e-12))


def test_frame_and_screen_round_trip_in_millimetres() -> None:
    for fx, fy in ((0.5, 0.5), (0.1, 0.9), (0.99, 0.01)):
        x_mm, y_mm = frame_to_screen(fx, fy, SCREEN, 640, 480)
        assert screen_to_frame(x_mm, y_mm, SCREEN, 640, 480) == (
            pytest.approx(fx), pytest.approx(fy))
    x_mm, y_mm = frame_to_screen(0.5, 0.5, SCREEN, 640, 480)
    assert (x_mm, y_mm) == (pytest.approx(190.0), pytest.approx(150.0))


def test_call_without_a_server_is_one_line_and_exit_1() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "hapticchat", "call", "--signal", "ws://127.0.0.1:1/ws",
         "--chat-camera", "demo", "--jacket", "none", "--loopback"],
        cwd=project_root(), capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("signaling server ws://127.0.0.1:1/ws unreachable")
    assert "Traceback" not in result.stderr
