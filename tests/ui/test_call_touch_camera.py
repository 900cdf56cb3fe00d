"""`hapticchat call --touch-camera FILE --calib FILE --ui`: webcam frames become touches on the
call view through the tracker, at the screen point the finger touched."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from hapticchat.apps.call import _camera_touches
from hapticchat.paths import project_root
from hapticchat.settings import Config, UISettings
from hapticchat.sim.renderer import Renderer
from hapticchat.sim.scene import Finger, SceneSpec
from hapticchat.ui.server import UIServer
from hapticchat.ui.view import ScreenTouch


@pytest.mark.slow
async def test_webcam_touches_reach_the_call_view_where_the_finger_is(
        tmp_path: Path, ui_settings: UISettings) -> None:
    config = Config()
    touchset, calib = tmp_path / "ts", tmp_path / "calib.yaml"
    for args in (["touchset", "render", "paper-desktop", "--out", str(touchset), "--limit", "1"],
                 ["calibrate", "--touchset", str(touchset), "--out", str(calib)]):
        done = subprocess.run([sys.executable, "-m", "hapticchat", *args], cwd=project_root(),
                              capture_output=True, text=True, timeout=300, check=False)
        assert done.returncode == 0, done.stderr
    # The same camera as the touchset: a finger resting at a known point on black content.
    scene = SceneSpec.default_for(config.screen)
    renderer, rng = Renderer(scene), np.random.default_rng(4)
    black = np.zeros((config.screen.height_px, config.screen.width_px, 3), np.uint8)
    finger = Finger(x_mm=200.0, y_mm=200.0)
    video = tmp_path / "touch.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 30,
                             (scene.camera.width_px, scene.camera.height_px))
    for _ in range(12):
        writer.write(renderer.render(black, finger, rng).image)
    writer.release()

    touches: list[ScreenTouch] = []
    server = UIServer(ui_settings, on_touch=touches.append)
    await server.start()
    camera = _camera_touches(config, str(video), calib, server)
    try:
        camera.start()
        for _ in range(200):
            if any(t.phase == "up" for t in touches):
                break
            await asyncio.sleep(0.05)
    finally:
        await camera.stop()
        await server.stop()
    assert camera.error is None
    assert [t.phase for t in touches][:1] == ["down"] and touches[-1].phase == "up"
    assert all(t.source == "camera" for t in touches)
    x_mm = np.median([t.x_px for t in touches]) * config.screen.mm_per_px_x
    y_mm = np.median([t.y_px for t in touches]) * config.screen.mm_per_px_y
    # The paper's method on black content: within a few millimetres (docs/evaluation.md).
    assert abs(x_mm - 200.0) < 8.0 and abs(y_mm - 200.0) < 8.0, (x_mm, y_mm)


def test_touch_camera_without_calibration_or_ui_is_one_clear_line(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "hapticchat", "call", "--room", "r", "--signal",
         "ws://127.0.0.1:9/ws", "--touch-camera", "0", "--jacket", "none"],
        cwd=project_root(), capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [
        "--touch-camera needs --calib FILE (from `hapticchat calibrate`) and --ui (the call "
        "view is the screen your finger touches)"]
