"""`hapticchat record` end to end in real Chromium with the synthetic touch camera: the page
shows the triangle, the references and the test dots; the touchset written is valid, and the
tracker calibrated from it locates its own frames."""

from __future__ import annotations

import asyncio
import math
from pathlib import Path
from typing import Any

import pytest

from hapticchat.apps.record import Background, TouchsetRecording, dot_grid
from hapticchat.apps.touch_camera import DotFollowingCamera
from hapticchat.settings import Config, ScreenSettings, UISettings
from hapticchat.sim.touchset import read_touchset
from hapticchat.touch.calibration import ReferenceCapture, calibrate
from hapticchat.touch.tracker import TouchTracker
from hapticchat.ui.server import UIServer


def test_the_dot_grid_lies_in_the_lower_screen_and_widens_downward() -> None:
    screen = ScreenSettings()
    points = dot_grid(screen, 30.0)
    assert len(points) > 20
    rows: dict[float, list[float]] = {}
    for p in points:
        rows.setdefault(round(p.y_px, 3), []).append(p.x_px)
    ys = sorted(rows)
    assert ys[0] >= 0.4 * screen.height_px - 1e-6
    assert len(rows[ys[-1]]) > len(rows[ys[0]])  # the visible triangle widens toward the bottom


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.asyncio(loop_scope="session")
async def test_a_recorded_touchset_is_valid_and_calibrates_the_tracker(
        page: Any, ui_settings: UISettings, tmp_path: Path) -> None:
    config = Config()
    out = tmp_path / "mine"
    camera = DotFollowingCamera(config.screen, seed=1)
    flow: TouchsetRecording
    server = UIServer(ui_settings, on_control=lambda e: flow.on_control(e),
                      page="calibrate.html", jpeg_quality=95)
    flow = TouchsetRecording(server, camera, config.screen, config.tracker, out=out,
                             backgrounds=[Background("black", None)], limit=3, steady_frames=4)
    flow.display.listeners.append(camera.shown)
    url = await server.start()
    run = asyncio.ensure_future(flow.run())
    try:
        await page.goto(url)
        await page.wait_for_selector("#btn-start", state="visible", timeout=5000)
        await page.click("#btn-start")
        await page.wait_for_selector("#btn-continue", state="visible", timeout=60000)
        await page.click("#btn-continue")
        await asyncio.wait_for(run, 120)
    finally:
        if not run.done():
            run.cancel()
        await server.stop()
    touchset = read_touchset(out)
    assert [p.name for p in touchset.patterns] == ["triangle"]
    assert len(touchset.references) == 2
    touches = [f for f in touchset.frames if f.touch is not None]
    assert len(touches) == 3 and len(touchset.frames) == 4  # plus one empty frame
    references = [ReferenceCapture(touchset.load_image(r.image), r.x_px, r.y_px)
                  for r in touchset.references]
    triangle = touchset.load_image(touchset.pattern("triangle").captured)
    tracker = TouchTracker(calibrate(triangle, references, config.screen, config.tracker),
                           config.tracker)
    for entry in touches:
        assert entry.touch is not None
        found = tracker.process(touchset.load_image(entry.image), 0.0)
        assert found is not None
        error_mm = math.hypot((found.x_px - entry.touch.x_px) * config.screen.mm_per_px_x,
                              (found.y_px - entry.touch.y_px) * config.screen.mm_per_px_y)
        # Half the 30 mm grid: each frame's truth is its own dot, not a neighbour's.
        assert error_mm < 15.0, (entry, found)
