"""Calibration screens and the steady-finger rule."""

from __future__ import annotations

import numpy as np
import pytest

from hapticchat.settings import ScreenSettings
from hapticchat.ui.screens import (
    ScreenPoint,
    Steadiness,
    dot_screen,
    reference_points,
    triangle_pattern,
    verification_points,
)

SCREEN = ScreenSettings()


def test_triangle_pattern_has_the_three_corners() -> None:
    image = triangle_pattern(SCREEN)
    assert image.shape == (1024, 1280, 3)
    assert image[2, 640].max() == 0 and image[1015, 640].max() == 0  # top edge, apex
    assert image[1015, 40].min() == 255 and image[1015, 1240].min() == 255  # white sides
    # The left edge runs from (0, 0) to (639.5, 1023): at mid-height it is at x ≈ 320.
    row = image[512, :, 0]
    assert abs(int(np.argmin(row)) - 320) <= 2


def test_reference_points_are_the_papers() -> None:
    first, second = reference_points(SCREEN)
    assert (first.x_px, first.y_px) == pytest.approx((640.0, 1024 / 3))
    assert (second.x_px, second.y_px) == pytest.approx((741.0, 1024 * 22 / 30))
    laptop = reference_points(ScreenSettings(width_px=1600, height_px=900))[1]
    assert laptop.x_px == pytest.approx(800 + 101 * 1600 / 1280)


def test_verification_dots_are_five_distinct_points_between_the_references() -> None:
    points = verification_points(SCREEN)
    first, second = reference_points(SCREEN)
    assert len({(p.x_px, p.y_px) for p in points}) == 5
    assert all(first.y_px < p.y_px < second.y_px for p in points)
    assert len({p.x_px < SCREEN.width_px / 2 for p in points}) == 2  # both halves


def test_dot_screen_draws_the_dot_where_asked() -> None:
    image = dot_screen(SCREEN, ScreenPoint(300.0, 700.0))
    assert tuple(image[700, 300]) == (40, 40, 255)
    assert image[100, 100].max() == 0


def test_steadiness_needs_n_close_frames_and_a_lift() -> None:
    rule = Steadiness(frames=4, tolerance_px=2.0, frames_absent=2)
    for point in [(10.0, 10.0), (11.0, 10.0), (10.5, 10.5)]:
        assert not rule.feed(point)
    assert rule.feed((10.0, 11.0))
    assert rule.median == pytest.approx((10.25, 10.25))
    assert not rule.feed((20.0, 10.0))  # the finger slid
    assert not rule.lifted
    rule.feed(None)
    assert not rule.lifted
    rule.feed(None)
    assert rule.lifted and not rule.steady
