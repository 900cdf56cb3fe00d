"""The live calibration flow end to end in real Chromium, the synthetic renderer as the touch
camera and a scripted finger touching each displayed dot: border, references, verification
(median error ≤ 3 mm), saved calibration that the tracker loads."""

from __future__ import annotations

import asyncio
import statistics
from pathlib import Path
from typing import Any

import pytest

from hapticchat.apps.calibrate_live import LiveCalibration
from hapticchat.apps.touch_camera import DotFollowingCamera
from hapticchat.apps.tracking import load_calibration
from hapticchat.settings import Config, UISettings
from hapticchat.ui.server import UIServer

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.asyncio(loop_scope="session")]


async def click_when_shown(page: Any, button: str, timeout_ms: float = 60000) -> None:
    await page.wait_for_selector(f"#btn-{button}", state="visible", timeout=timeout_ms)
    await page.click(f"#btn-{button}")


async def test_the_calibration_flow_runs_end_to_end_with_the_synthetic_camera(
        page: Any, ui_settings: UISettings, tmp_path: Path) -> None:
    config = Config()
    out = tmp_path / "calib.yaml"
    camera = DotFollowingCamera(config.screen, seed=3)
    flow: LiveCalibration
    server = UIServer(ui_settings, on_control=lambda e: flow.on_control(e),
                      page="calibrate.html", jpeg_quality=95)
    flow = LiveCalibration(server, camera, config.screen, config.tracker, out=out,
                           steady_frames=4)
    flow.display.listeners.append(camera.shown)
    url = await server.start()
    run = asyncio.ensure_future(flow.run())
    try:
        await page.goto(url)
        await click_when_shown(page, "start", 5000)
        # The border step shows the camera preview with the detected border.
        await page.wait_for_selector("#btn-continue", state="visible", timeout=60000)
        await page.wait_for_function("window.hcCalib.previews > 0", timeout=5000)
        assert await page.is_visible("#preview") and flow.border_v_px is not None
        await page.screenshot(path=str(tmp_path / "border.png"))
        await page.click("#btn-continue")
        await click_when_shown(page, "save", 120000)
        calibration = await asyncio.wait_for(run, 10)
    finally:
        if not run.done():
            run.cancel()
        await server.stop()
    assert calibration is not None
    errors = [r.error_mm for r in flow.results]
    assert all(e is not None for e in errors), errors
    median = statistics.median(e for e in errors if e is not None)
    assert median <= 3.0, errors
    rows = await page.locator("#results tbody tr").count()
    assert rows == 5
    loaded = load_calibration(out)
    assert loaded.border_v_px == pytest.approx(calibration.border_v_px, abs=0.01)
