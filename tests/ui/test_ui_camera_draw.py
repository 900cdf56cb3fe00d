"""Webcam touches into the UI: the synthetic touch camera taps the drawing app's Start button and
draws a stroke, through the tracker, the touch state machine and the UI's touch path."""

from __future__ import annotations

import asyncio
import dataclasses

import numpy as np
import pytest

from hapticchat.apps.camera_touch import CameraTouches, ui_touch_sink
from hapticchat.apps.draw import DrawApp
from hapticchat.settings import Config, UISettings
from hapticchat.sim.renderer import Renderer
from hapticchat.sim.scene import Finger, SceneSpec
from hapticchat.sim.source import SyntheticTouchCamera
from hapticchat.touch.calibration import ReferenceCapture, calibrate
from hapticchat.touch.tracker import TouchTracker
from hapticchat.ui.drawing import BOARD_BGR, BUTTONS
from hapticchat.ui.screens import dot_screen, reference_points, triangle_pattern

pytestmark = pytest.mark.slow


def synthetic_tracker(config: Config, renderer: Renderer) -> TouchTracker:
    """Calibrate the paper's way on rendered captures (triangle, then the two references)."""
    screen = config.screen
    rng = np.random.default_rng(4)
    triangle = renderer.render(triangle_pattern(screen), None, rng).image
    references = []
    for point in reference_points(screen):
        finger = Finger(point.x_px * screen.mm_per_px_x, point.y_px * screen.mm_per_px_y)
        image = renderer.render(dot_screen(screen, point), finger, rng).image
        references.append(ReferenceCapture(image, point.x_px, point.y_px))
    paper = dataclasses.replace(config.tracker, method="paper")
    return TouchTracker(calibrate(triangle, references, screen, paper), paper)


async def test_a_webcam_tap_presses_start_and_a_webcam_stroke_draws(
        ui_settings: UISettings, tmp_path: object) -> None:
    config = Config()
    screen = config.screen
    renderer = Renderer(SceneSpec.default_for(screen))
    tracker = synthetic_tracker(config, renderer)
    start = next(b for b in BUTTONS if b.name == "start")
    tap = Finger((start.x + start.w / 2) * screen.width_mm, (start.y + start.h / 2)
                 * screen.height_mm)
    line_from, line_to = (150.0, 170.0), (230.0, 200.0)
    # The finger comes straight down onto the screen (the paper's tracker cannot tell a hover
    # from a touch, so a hovering approach would draw; the improved tracker tells them apart).
    line = [Finger(line_from[0] + (line_to[0] - line_from[0]) * k / 13,
                   line_from[1] + (line_to[1] - line_from[1]) * k / 13) for k in range(14)]
    script = [None, None, *[tap] * 6, None, None, None, None, *line, None, None, None, None]
    board = np.full((screen.height_px, screen.width_px, 3), BOARD_BGR, np.uint8)  # the page
    camera = SyntheticTouchCamera(SceneSpec.default_for(screen), script, board, seed=5,
                                  renderer=renderer)
    app = DrawApp(ui_settings, out=tmp_path / "d.png",  # type: ignore[operator]
                  width_px=screen.width_px, height_px=screen.height_px)
    await app.start()
    touches = CameraTouches(camera, tracker, ui_touch_sink(app.server, screen))
    touches.start()
    try:
        for _ in range(600):
            if touches.frames >= len(script) or touches.error is not None:
                break
            await asyncio.sleep(0.05)
        await asyncio.sleep(0.1)
    finally:
        await touches.stop()
        await app.stop()
    assert touches.error is None
    assert app.model.drawing, "the webcam tap did not press Start"
    # One stroke carries the line; the paper's tracker may add a stray one-frame touch on the
    # empty board after the lift (its false-touch rate, scored by `hapticchat bench accuracy`).
    strokes = sorted(app.model.strokes, key=lambda s: len(s.points), reverse=True)
    assert strokes and all(len(s.points) <= 2 for s in strokes[1:]), strokes
    points = np.array(strokes[0].points) * [screen.width_mm, screen.height_mm]
    assert len(points) >= 5
    # The ink follows the finger's line within the tracker's accuracy (a few mm).
    direction = np.subtract(line_to, line_from) / np.linalg.norm(np.subtract(line_to, line_from))
    normal = np.array([-direction[1], direction[0]])
    offsets = (points - line_from) @ normal
    assert np.abs(offsets).max() < 8.0, offsets
    along = (points - line_from) @ direction
    assert along.max() - along.min() > 40.0  # most of the 85 mm line was drawn
