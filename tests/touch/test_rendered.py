"""Each step of the paper's tracker on rendered images with known truth (hapticchat.sim).

Clean renders: no sensor noise, no JPEG, no defocus. Border row within 1 px of the truth, finger
edges on the border within 2 px of the finger mask, the visible finger length within 1 px, and
the whole tracker within a few mm on the paper-desktop preset's camera.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hapticchat.settings import ScreenSettings, TrackerSettings
from hapticchat.sim import Finger, Renderer, SceneSpec, SensorSpec
from hapticchat.sim.backgrounds import triangle_pattern
from hapticchat.touch.border import detect_border
from hapticchat.touch.calibration import ReferenceCapture, calibrate
from hapticchat.touch.finger import find_finger
from hapticchat.touch.tracker import TouchTracker

SCREEN = ScreenSettings()
CLEAN = SensorSpec(noise_sigma=0.0, jpeg_quality=None, defocus_px=0.0)
SETTINGS = TrackerSettings()
# (x_mm, y_mm, sideways tilt in degrees) inside the camera's visible triangle.
POINTS = [(190.0, 100.0, 0.0), (215.0, 220.0, 0.0), (120.0, 250.0, 10.0), (260.0, 180.0, -15.0),
          (150.0, 150.0, 20.0)]


def screen_of(bgr: tuple[int, int, int]) -> np.ndarray:
    image = np.empty((SCREEN.height_px, SCREEN.width_px, 3), np.uint8)
    image[:] = bgr
    return image


@pytest.fixture(scope="module")
def clean() -> Renderer:
    return Renderer(dataclasses.replace(SceneSpec.default_for(SCREEN), sensor=CLEAN))


@pytest.mark.parametrize("sensor", [CLEAN, SensorSpec()])
def test_border_row_within_1px(sensor: SensorSpec) -> None:
    renderer = Renderer(dataclasses.replace(SceneSpec.default_for(SCREEN), sensor=sensor))
    render = renderer.render(triangle_pattern(SCREEN), None, np.random.default_rng(0))
    border = detect_border(render.image)
    assert abs(border.v_px - render.truth.border_v) <= 1.0
    assert abs(border.roll_deg) <= 1.0


@pytest.mark.parametrize(("x_mm", "y_mm", "tilt_deg"), POINTS)
def test_finger_edges_on_the_border_within_2px(clean: Renderer, x_mm: float, y_mm: float,
                                               tilt_deg: float) -> None:
    render = clean.render(screen_of((0, 0, 0)), Finger(x_mm, y_mm, tilt_deg=tilt_deg),
                          np.random.default_rng(1))
    truth = render.truth
    columns = np.flatnonzero(truth.finger_mask[round(truth.border_v)])
    finger = find_finger(render.image, truth.border_v, SETTINGS)
    assert finger is not None
    assert abs(finger.left_u_px - columns.min()) <= 2.0
    assert abs(finger.right_u_px - (columns.max() + 1)) <= 2.0


@pytest.mark.parametrize(("x_mm", "y_mm", "tilt_deg"), POINTS)
def test_finger_length_within_1px_on_clean_renders(clean: Renderer, x_mm: float, y_mm: float,
                                                   tilt_deg: float) -> None:
    # Mid-grey content lights the fingertip, so the paper's colour test (±50 R) holds down to the
    # tip. On black content the shadowed underside falls outside ±50 R and the finger ends
    # several rows early: the paper's behaviour, measured in docs/evaluation.md.
    render = clean.render(screen_of((128, 128, 128)), Finger(x_mm, y_mm, tilt_deg=tilt_deg),
                          np.random.default_rng(2))
    truth = render.truth
    mask_rows = np.flatnonzero(truth.finger_mask.any(axis=1))
    finger = find_finger(render.image, truth.border_v, SETTINGS)
    assert finger is not None
    assert abs(finger.length_px - (mask_rows.max() - truth.border_v)) <= 1.0


def test_on_black_content_the_colour_test_ends_the_finger_above_its_tip(clean: Renderer) -> None:
    render = clean.render(screen_of((0, 0, 0)), Finger(190.0, 100.0), np.random.default_rng(3))
    finger = find_finger(render.image, render.truth.border_v, SETTINGS)
    mask_bottom = np.flatnonzero(render.truth.finger_mask.any(axis=1)).max()
    assert finger is not None and finger.stopped_by == "no finger colour"
    assert 3 <= mask_bottom - finger.tip_v_px <= 20


def test_tracker_on_clean_renders_within_a_few_mm(clean: Renderer) -> None:
    rng = np.random.default_rng(4)
    black = screen_of((0, 0, 0))
    triangle = clean.render(triangle_pattern(SCREEN), None, rng).image
    h, w = SCREEN.height_px, SCREEN.width_px
    refs = [(w / 2, h / 3), (w / 2 + 101 * w / 1280, 22 * h / 30)]
    captures = [ReferenceCapture(clean.render(black, Finger(x * SCREEN.mm_per_px_x,
                                                            y * SCREEN.mm_per_px_y), rng).image,
                                 x, y) for x, y in refs]
    tracker = TouchTracker(calibrate(triangle, captures, SCREEN, SETTINGS), SETTINGS)
    for x_mm, y_mm in ((190.0, 130.0), (150.0, 200.0), (240.0, 240.0), (110.0, 230.0)):
        touch = tracker.process(clean.render(black, Finger(x_mm, y_mm), rng).image, 0.0)
        assert touch is not None
        # Within the paper's own 90th percentiles (7.82 mm vertical, 6.58 mm horizontal).
        assert abs(touch.y_mm - y_mm) <= 7.8 and abs(touch.x_mm - x_mm) <= 6.5
    assert tracker.process(clean.render(black, None, rng).image, 0.0) is None
