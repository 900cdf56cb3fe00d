"""`hapticchat call --touch-camera FILE --calib PATH --ui`: webcam frames become touches on the
call view through the tracker, at the screen point the finger touched. With a calibration
folder the best tracker runs and is told, each frame, what the view shows: the latest remote
frame letterboxed onto the screen (`ViewOnScreen`)."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from hapticchat.apps.calibration_store import load_tracker
from hapticchat.apps.call import _camera_touches
from hapticchat.apps.camera_touch import ViewOnScreen
from hapticchat.paths import asset_path, project_root
from hapticchat.settings import Config, ScreenSettings, UISettings
from hapticchat.sim.presets import load_preset
from hapticchat.sim.renderer import Renderer
from hapticchat.sim.scene import Finger, SceneSpec
from hapticchat.ui.letterbox import fit, letterboxed
from hapticchat.ui.server import UIServer
from hapticchat.ui.view import LatestFrame, ScreenTouch, ViewFrame


def render_touchset_and_calibrate(out: Path, *calibrate: str) -> None:
    for args in (["touchset", "render", "paper-desktop", "--out", str(out / "ts"), "--limit",
                  "1"], ["calibrate", "--touchset", str(out / "ts"), *calibrate]):
        done = subprocess.run([sys.executable, "-m", "hapticchat", *args], cwd=project_root(),
                              capture_output=True, text=True, timeout=300, check=False)
        assert done.returncode == 0, done.stderr


def write_video(path: Path, renderer: Renderer, shown: np.ndarray, finger: Finger) -> None:
    rng = np.random.default_rng(4)
    camera = renderer.scene.camera
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30,
                             (camera.width_px, camera.height_px))
    for _ in range(12):
        writer.write(renderer.render(shown, finger, rng).image)
    writer.release()


async def wait_for_lift(touches: list[ScreenTouch]) -> None:
    for _ in range(200):
        if any(t.phase == "up" for t in touches):
            break
        await asyncio.sleep(0.05)


async def touches_on_the_view(config: Config, video: Path, calib: Path,
                              ui_settings: UISettings,
                              frames: LatestFrame | None) -> tuple[str, list[ScreenTouch]]:
    """Run the call's webcam touches from `video` until the finger lifts: (the method that ran,
    the touches the view received)."""
    touches: list[ScreenTouch] = []
    server = UIServer(ui_settings, on_touch=touches.append)
    await server.start()
    camera, method = _camera_touches(config, str(video), calib, server, frames)
    try:
        camera.start()
        await wait_for_lift(touches)
    finally:
        await camera.stop()
        await server.stop()
    assert camera.error is None
    return method, touches


@pytest.mark.slow
async def test_webcam_touches_reach_the_call_view_where_the_finger_is(
        tmp_path: Path, ui_settings: UISettings) -> None:
    config = Config()
    calib = tmp_path / "calib.yaml"
    render_touchset_and_calibrate(tmp_path, "--out", str(calib), "--method", "paper")
    # The same camera as the touchset: a finger resting at a known point on black content.
    scene = SceneSpec.default_for(config.screen)
    black = np.zeros((config.screen.height_px, config.screen.width_px, 3), np.uint8)
    video = tmp_path / "touch.avi"
    write_video(video, Renderer(scene), black, Finger(x_mm=200.0, y_mm=200.0))

    method, touches = await touches_on_the_view(config, video, calib, ui_settings, None)
    assert method == "paper"  # a YAML file is the paper's calibration, whatever the default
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
        "--touch-camera needs --calib PATH (from `hapticchat calibrate`) and --ui (the call "
        "view is the screen your finger touches)"]


@pytest.mark.slow
async def test_the_best_tracker_is_told_the_remote_video_the_view_shows(
        tmp_path: Path, ui_settings: UISettings) -> None:
    config = Config()
    calib = tmp_path / "calib"
    render_touchset_and_calibrate(tmp_path, "--out", str(calib))  # the default: best
    # A finger on the remote person, shown letterboxed, seen by the touchset's own camera. At
    # this point the person's colours mislead the colour path: only the displayed image helps.
    remote = cv2.imread(str(asset_path("demo/astronaut-sway/frame-000.jpg")), cv2.IMREAD_COLOR)
    shown = letterboxed(remote, config.screen)
    renderer = Renderer(load_preset("paper-desktop").scene)
    x_mm, y_mm = 260.0, 230.0
    video = tmp_path / "touch.avi"
    write_video(video, renderer, shown, Finger(x_mm=x_mm, y_mm=y_mm))
    first = cv2.VideoCapture(str(video)).read()[1]
    blind = load_tracker(calib, config.tracker).tracker.process(first, 0.0)
    assert blind is None or abs(blind.y_mm - y_mm) > 10.0, blind

    frames = LatestFrame()
    frames.put(ViewFrame(remote, 0.0, 1))
    method, touches = await touches_on_the_view(config, video, calib, ui_settings, frames)
    assert method == "best"
    assert [t.phase for t in touches][:1] == ["down"] and touches[-1].phase == "up"
    found_x = np.median([t.x_px for t in touches]) * config.screen.mm_per_px_x
    found_y = np.median([t.y_px for t in touches]) * config.screen.mm_per_px_y
    assert abs(found_x - x_mm) < 3.0 and abs(found_y - y_mm) < 3.0, (found_x, found_y)


async def test_the_view_on_screen_is_the_latest_frame_letterboxed_and_prepared_once() -> None:
    screen = ScreenSettings()
    frames = LatestFrame()
    view = ViewOnScreen(frames, screen)
    assert view() is None  # nothing shown yet: the tracker finds fingers by colour
    remote = np.full((480, 640, 3), (10, 200, 30), np.uint8)
    frames.put(ViewFrame(remote, 0.0, 1))
    image = view()
    assert image is not None and image.shape == (1024, 1280, 3)
    box = fit(1280, 1024, 640, 480)  # 1280 × 960, centred: bars of 32 rows
    assert box.top_px == 32.0 and box.height_px == 960.0
    assert np.all(image[:32] == 0) and np.all(image[-32:] == 0)
    assert np.all(image[32:992] == (10, 200, 30))
    assert view() is image  # the same frame: the same array (the tracker's cache key)
    frames.put(ViewFrame(np.zeros((480, 640, 3), np.uint8), 33.0, 2))
    newer = view()
    assert newer is not image and newer is not None and not newer.any()
