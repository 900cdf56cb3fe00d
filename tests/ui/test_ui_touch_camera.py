"""The synthetic touch camera of the guided flows: it renders what the display shows and a
finger that lifts when a new dot appears and then rests on it."""

from __future__ import annotations

import numpy as np
import pytest

from hapticchat.apps.touch_camera import DotFollowingCamera, open_touch_camera, shown_listener
from hapticchat.errors import CameraError
from hapticchat.settings import Config, ScreenSettings
from hapticchat.ui.screens import ScreenPoint, dot_screen

SCREEN = ScreenSettings()


def test_the_finger_lifts_then_rests_on_the_displayed_dot() -> None:
    camera = DotFollowingCamera(SCREEN, seed=2, lift_frames=2, tremor_mm=0.3)
    dot = ScreenPoint(700.0, 600.0)
    camera.shown(dot_screen(SCREEN, dot), dot)
    truths = []
    for _ in range(5):
        frame = camera.read()
        assert frame is not None and frame.image.shape == (720, 1280, 3)
        assert camera.camera.last is not None
        truths.append(camera.camera.last.truth.touch_mm)
    assert truths[:2] == [None, None]
    for truth in truths[2:]:
        assert truth is not None
        assert truth.x_mm == pytest.approx(700.0 * SCREEN.mm_per_px_x, abs=1.5)
        assert truth.y_mm == pytest.approx(600.0 * SCREEN.mm_per_px_y, abs=1.5)
    camera.shown(dot_screen(SCREEN, None), None)  # no dot: no finger
    camera.read()
    assert camera.camera.last is not None and camera.camera.last.truth.touch_mm is None


def test_the_rendered_screen_is_what_was_shown() -> None:
    camera = DotFollowingCamera(SCREEN, seed=1)
    camera.shown(np.zeros((1024, 1280, 3), np.uint8), None)
    dark = camera.read()
    camera.shown(np.full((1024, 1280, 3), 255, np.uint8), None)
    bright = camera.read()
    assert dark is not None and bright is not None
    # The screen's image lies below the bottom border row in the camera.
    row = round(camera.camera.last.truth.border_v) + 60 if camera.camera.last else 600
    assert bright.image[row].mean() > dark.image[row].mean() + 40


def test_open_touch_camera_names_the_synthetic_one_and_rejects_a_missing_file() -> None:
    camera = open_touch_camera(Config(), "synthetic")
    assert shown_listener(camera) is not None
    with pytest.raises(CameraError, match="cannot be opened"):
        open_touch_camera(Config(), "/nonexistent/video.mp4")
