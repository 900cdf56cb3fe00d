"""`hapticchat record` end to end in real Chromium with the synthetic touch camera: the page
shows the triangle, the plain screens, nine references and the test dots; the touchset written
is valid, and both trackers calibrated from it (the paper's from the triangle and the first two
references, the best from every capture) locate its own frames."""

from __future__ import annotations

import asyncio
import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pytest

from hapticchat.apps.calibration_store import BEST_PATTERNS
from hapticchat.apps.record import Background, TouchsetRecording, dot_grid, load_backgrounds
from hapticchat.apps.touch_camera import DotFollowingCamera
from hapticchat.bench.accuracy import DisplayedImages, evaluate
from hapticchat.errors import CameraError
from hapticchat.settings import Config, ScreenSettings, TrackerSettings, UISettings
from hapticchat.sim.backgrounds import load_background
from hapticchat.sim.touchset import read_touchset
from hapticchat.touch.best.setup import best_calibration_from_touchset
from hapticchat.touch.best.tracker import BestTracker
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


def recording(ui_settings: UISettings, camera: DotFollowingCamera, out: Path,
              backgrounds: list[Background], limit: int) -> tuple[UIServer, TouchsetRecording]:
    """A recording flow on the calibration page, its display rendered by `camera`."""
    config = Config()
    flow: TouchsetRecording
    server = UIServer(ui_settings, on_control=lambda e: flow.on_control(e),
                      page="calibrate.html", jpeg_quality=95)
    flow = TouchsetRecording(server, camera, config.screen, config.tracker, out=out,
                             backgrounds=backgrounds, limit=limit, steady_frames=4)
    flow.display.listeners.append(camera.shown)
    return server, flow


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.asyncio(loop_scope="session")
async def test_a_recorded_touchset_is_valid_and_calibrates_the_tracker(
        page: Any, ui_settings: UISettings, tmp_path: Path) -> None:
    config = Config()
    out = tmp_path / "mine"
    camera = DotFollowingCamera(config.screen, seed=1)
    photo = load_background("chat-2", config.screen)
    server, flow = recording(ui_settings, camera, out,
                             [Background("black", None), Background("photo", photo)], limit=3)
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
    # The calibration screens, then each background as the pattern its frames showed.
    assert [p.name for p in touchset.patterns] == [*BEST_PATTERNS, "photo"]
    assert np.array_equal(touchset.load_image(touchset.pattern("photo").displayed), photo)
    assert len(touchset.references) == 9  # the paper's two first, then seven more
    assert [r.displayed for r in touchset.references] == ["black"] * 9  # dot taken away
    touches = [f for f in touchset.frames if f.touch is not None]
    assert len(touches) == 6 and len(touchset.frames) == 8  # plus one empty frame each
    assert {touchset.displayed_name(f) for f in touchset.frames} == {"black", "photo"}
    # The paper's method: the triangle and the first two references.
    paper = TrackerSettings(method="paper")
    references = [ReferenceCapture(touchset.load_image(r.image), r.x_px, r.y_px)
                  for r in touchset.references[:2]]
    triangle = touchset.load_image(touchset.pattern("triangle").captured)
    tracker = TouchTracker(calibrate(triangle, references, config.screen, paper), paper)
    for entry in touches:
        assert entry.touch is not None
        if entry.background != "black":
            continue  # the paper's method on a photo is scored by the bench, not here
        found = tracker.process(touchset.load_image(entry.image), 0.0)
        assert found is not None
        error_mm = math.hypot((found.x_px - entry.touch.x_px) * config.screen.mm_per_px_x,
                              (found.y_px - entry.touch.y_px) * config.screen.mm_per_px_y)
        # Half the 30 mm grid: each frame's truth is its own dot, not a neighbour's.
        assert error_mm < 15.0, (entry, found)
    # The best tracker from every capture, told what each frame's screen showed.
    best = BestTracker(best_calibration_from_touchset(touchset))
    assert best.calibration.references_used >= 7 and best.calibration.silhouette is not None
    shown = DisplayedImages(touchset)
    for entry in touches:
        assert entry.touch is not None
        found = best.process(touchset.load_image(entry.image), 0.0, shown.get(entry))
        assert found is not None, entry
        error_mm = math.hypot((found.x_px - entry.touch.x_px) * config.screen.mm_per_px_x,
                              (found.y_px - entry.touch.y_px) * config.screen.mm_per_px_y)
        assert error_mm < 3.0, (entry, found, error_mm)
    # `bench accuracy` scores it with either method; best is the default.
    methods: tuple[Literal["best", "paper"], ...] = ("best", "paper")
    for method in methods:
        report = evaluate(out, TrackerSettings(method=method), progress=None)
        assert report.method == method and report.total.n == 6
        assert report.references_used == (2 if method == "paper" else 9)
    assert evaluate(out, TrackerSettings(), progress=None).total.failures == 0


def test_a_background_named_like_a_calibration_screen_is_refused(tmp_path: Path) -> None:
    import cv2

    image = tmp_path / "red.png"
    cv2.imwrite(str(image), np.zeros((8, 8, 3), np.uint8))
    with pytest.raises(CameraError, match=r"a background named 'red' would be taken for the "
                       r"calibration screen of that name; rename the file"):
        load_backgrounds([str(image)])


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.asyncio(loop_scope="session")
async def test_skip_dot_is_shown_on_a_dot_and_skips_it(
        page: Any, ui_settings: UISettings, tmp_path: Path) -> None:
    """The dot steps hide the panel; their Skip button stays on screen in the corner, and a dot
    the finger cannot reach is skipped with it."""
    config = Config()
    camera = DotFollowingCamera(config.screen, seed=2)
    server, flow = recording(ui_settings, camera, tmp_path / "mine",
                             [Background("black", None)], limit=2)
    url = await server.start()
    run = asyncio.ensure_future(flow.run())
    try:
        await page.goto(url)
        await page.click("#btn-start")
        await page.wait_for_selector("#btn-continue", state="visible", timeout=60000)
        await page.click("#btn-continue")
        await page.wait_for_selector("#btn-skip", state="visible", timeout=60000)
        assert await page.is_hidden("#panel")
        lift = camera.lift_frames
        camera.lift_frames = 10 ** 9            # the finger cannot reach this dot
        await page.click("#btn-skip")
        await page.wait_for_function(
            "document.getElementById('countdown').textContent.includes('dot 2 of 2')",
            timeout=30000)
        camera.lift_frames = lift               # ... but reaches the next
        await asyncio.wait_for(run, 120)
    finally:
        if not run.done():
            run.cancel()
        await server.stop()
    assert flow.skipped == 1
    touches = [f for f in read_touchset(tmp_path / "mine").frames if f.touch is not None]
    assert len(touches) == 1
