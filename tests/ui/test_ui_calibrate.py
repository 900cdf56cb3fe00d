"""The live calibration flows end to end in real Chromium, the synthetic renderer as the touch
camera and a scripted finger touching each displayed dot. Paper: border, references,
verification (median error ≤ 3 mm), saved YAML that the tracker loads. Best (the default):
border, the five plain screens, nine references, verification by the best tracker told the
displayed dot screen, a saved calibration folder that refits to the same calibration."""

from __future__ import annotations

import asyncio
import dataclasses
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from hapticchat.apps.calibrate_best_live import BestLiveCalibration
from hapticchat.apps.calibrate_live import LiveCalibration
from hapticchat.apps.calibration_store import BEST_PATTERNS, SUMMARY_NAME, load_best_calibration
from hapticchat.apps.touch_camera import DotFollowingCamera
from hapticchat.apps.tracking import load_calibration
from hapticchat.settings import Config, UISettings
from hapticchat.sim.touchset import read_touchset
from hapticchat.ui.screens import best_reference_points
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
    paper = dataclasses.replace(config.tracker, method="paper")
    flow = LiveCalibration(server, camera, config.screen, paper, out=out, steady_frames=4)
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


async def test_the_best_calibration_flow_saves_a_folder_that_refits_the_same(
        page: Any, ui_settings: UISettings, tmp_path: Path) -> None:
    config = Config()
    assert config.tracker.method == "best"  # the default
    out = tmp_path / "calib"
    camera = DotFollowingCamera(config.screen, seed=3)
    flow: BestLiveCalibration
    server = UIServer(ui_settings, on_control=lambda e: flow.on_control(e),
                      page="calibrate.html", jpeg_quality=95)
    flow = BestLiveCalibration(server, camera, config.screen, config.tracker, out=out,
                               steady_frames=4)
    flow.display.listeners.append(camera.shown)
    url = await server.start()
    started = time.perf_counter()
    run = asyncio.ensure_future(flow.run())
    try:
        await page.goto(url)
        await click_when_shown(page, "start", 5000)
        await click_when_shown(page, "continue", 60000)
        await page.wait_for_selector("#btn-save", state="visible", timeout=240000)
        assert not out.exists()  # nothing is saved before the user says so
        await page.click("#btn-save")
        calibration = await asyncio.wait_for(run, 30)
    finally:
        if not run.done():
            run.cancel()
        await server.stop()
    print(f"best calibration flow: {time.perf_counter() - started:.1f} s")
    assert calibration is not None
    errors = [r.error_mm for r in flow.results]
    assert all(e is not None for e in errors), errors
    median = statistics.median(e for e in errors if e is not None)
    assert median <= 2.0, errors  # the best tracker, on the dot screens it was told
    assert await page.locator("#results tbody tr").count() == 5
    # The folder: a touchset of the captures, no test frames, nothing else left beside it.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["calib"]
    touchset = read_touchset(out)
    points = best_reference_points(config.screen)
    assert touchset.frames == ()
    assert [p.name for p in touchset.patterns][:6] == list(BEST_PATTERNS)
    assert [(r.x_px, r.y_px) for r in touchset.references] == [
        (round(p.x_px, 3), round(p.y_px, 3)) for p in points]
    assert len(points) == 9
    # The map is fitted to the references within 3 mm of it (the scripted finger's tremor and
    # the frames it lands on vary from run to run: one may fall out).
    assert calibration.references_used >= 7 and calibration.residual_mm <= 1.0
    # The finger stayed when its dot was taken away: every reference was captured on black.
    assert [r.displayed for r in touchset.references] == ["black"] * 9
    for name, bgr in (("white", 255), ("black", 0)):
        assert np.all(touchset.load_image(touchset.pattern(name).displayed) == bgr)
    summary = yaml.safe_load((out / SUMMARY_NAME).read_text())
    assert summary["format"] == "hapticchat-best-calibration/1"
    assert summary["verification"]["median_error_mm"] == pytest.approx(median, abs=0.01)
    # Loading refits from the captures: the very calibration that was verified.
    loaded = load_best_calibration(out)
    assert np.array_equal(loaded.homography, calibration.homography)
    assert loaded.silhouette is not None and calibration.silhouette is not None
    assert np.array_equal(loaded.silhouette.homography, calibration.silhouette.homography)
