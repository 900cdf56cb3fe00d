"""Border detection and finger segmentation on numpy-drawn pinhole scenes with known truth."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from hapticchat.errors import CalibrationError
from hapticchat.settings import TrackerSettings
from hapticchat.touch.border import detect_border
from hapticchat.touch.finger import find_finger, finger_edges
from touch.scene import SKIN_BGR, Pinhole, finger_image, triangle_capture

CAM = Pinhole()
SETTINGS = TrackerSettings()


@pytest.mark.parametrize("cam", [Pinhole(), Pinhole(zc_mm=28.0, e_mm=15.0, cy_px=300.0)])
def test_border_row_is_within_1px_of_the_pinhole_border(cam: Pinhole) -> None:
    border = detect_border(triangle_capture(cam))
    assert abs(border.v_px - cam.border_v) <= 1.0
    assert abs(border.apex_u_px - cam.cx_px) <= 15.0
    assert abs(border.roll_deg) <= 1.0


def test_a_rolled_camera_shows_in_the_roll_hint() -> None:
    image = triangle_capture(CAM)
    matrix = np.array([[np.cos(np.radians(2.5)), -np.sin(np.radians(2.5)), 0.0],
                       [np.sin(np.radians(2.5)), np.cos(np.radians(2.5)), 0.0]])
    centre = np.array([CAM.cx_px, CAM.border_v])
    matrix[:, 2] = centre - matrix[:, :2] @ centre
    rolled = cv2.warpAffine(image, matrix, (CAM.image_w, CAM.image_h), borderValue=(90, 90, 90))
    border = detect_border(rolled)
    assert abs(abs(border.roll_deg) - 2.5) <= 1.0


def test_a_capture_without_the_triangle_is_a_calibration_error() -> None:
    with pytest.raises(CalibrationError, match="capture again"):
        detect_border(np.full((720, 1280, 3), 128, np.uint8))


def test_coarse_then_fine_edges_find_a_step_within_2px() -> None:
    row = np.full(1280, 20, np.uint8)
    row[613:671] = 205
    edges = finger_edges(row, SETTINGS)
    assert edges is not None
    assert abs(edges[0] - 613) <= 2 and abs(edges[1] - 671) <= 2


def test_a_segment_narrower_than_the_minimum_width_is_no_finger() -> None:
    row = np.full(1280, 20, np.uint8)
    row[600:605] = 205
    assert finger_edges(row, dataclasses.replace(SETTINGS, min_finger_width_px=8)) is None


@pytest.mark.parametrize(("u", "y_mm", "width"), [(640.0, 100.0, 60.0), (420.0, 230.0, 30.0),
                                                   (900.0, 180.0, 40.0)])
def test_finger_tip_edges_and_length_on_a_clean_scene(u: float, y_mm: float,
                                                      width: float) -> None:
    tip_v = round(CAM.v(y_mm))
    image = finger_image(CAM, u, tip_v, width)
    finger = find_finger(image, CAM.border_v, SETTINGS)
    assert finger is not None
    assert abs(finger.left_u_px - (u - width / 2)) <= 2.0
    assert abs(finger.right_u_px - (u + width / 2)) <= 2.0
    assert abs(finger.tip_v_px - tip_v) <= 1.0
    assert abs(finger.length_px - (tip_v - CAM.border_v)) <= 1.0
    assert abs(finger.tip_u_px - u) <= 2.0


def test_no_finger_on_an_empty_scene() -> None:
    image = finger_image(CAM, 640.0, CAM.border_v - 100, 0.0)
    assert find_finger(image, CAM.border_v, SETTINGS) is None


def tapered_finger_with_mirror(tip_v: int) -> np.ndarray:
    """A 40 px finger whose last 8 rows narrow to 16 px, and its 40 px mirror image below."""
    image = finger_image(CAM, 640.0, tip_v, 40.0)
    image[tip_v - 7: tip_v + 1, 620:661] = 0
    image[tip_v - 7: tip_v + 1, 632:648] = SKIN_BGR
    image[tip_v + 1: tip_v + 31, 620:661] = tuple(int(c * 0.8) for c in SKIN_BGR)
    return image


def test_the_shape_filter_stops_at_a_widening_mirror_finger() -> None:
    tip_v = round(CAM.v(150.0))
    image = tapered_finger_with_mirror(tip_v)
    settings = dataclasses.replace(SETTINGS, continuity_filter=False)
    on = find_finger(image, CAM.border_v, settings)
    assert on is not None and abs(on.tip_v_px - tip_v) <= 1.0 and on.stopped_by == "shape"
    off = find_finger(image, CAM.border_v, dataclasses.replace(settings, shape_filter=False))
    assert off is not None and off.tip_v_px >= tip_v + 25


def test_the_continuity_filter_stops_at_a_detached_blob() -> None:
    tip_v = round(CAM.v(150.0))
    image = finger_image(CAM, 640.0, tip_v, 40.0)
    # The finger's last rows keep to its left quarter; a finger-coloured blob below spans it all.
    image[tip_v - 7: tip_v + 1, 632:661] = 0
    image[tip_v + 1: tip_v + 20, 620:661] = SKIN_BGR
    settings = dataclasses.replace(SETTINGS, shape_filter=False)
    on = find_finger(image, CAM.border_v, settings)
    assert on is not None and abs(on.tip_v_px - tip_v) <= 1.0 and on.stopped_by == "continuity"
    off = find_finger(image, CAM.border_v, dataclasses.replace(settings, continuity_filter=False))
    assert off is not None and off.tip_v_px >= tip_v + 15


def test_hue_wraps_around_red() -> None:
    # Standard hue ≈ 178 (purplish red); a pixel at hue ≈ 2 is 4 units away, not 176.
    tip_v = round(CAM.v(150.0))
    image = finger_image(CAM, 640.0, tip_v, 40.0)
    cols = slice(620, 661)
    image[int(CAM.border_v) - 80: tip_v + 1, cols] = (75, 60, 200)    # hue ≈ 177
    image[int(CAM.border_v) + 10: tip_v + 1, cols] = (60, 75, 200)    # hue ≈ 3
    finger = find_finger(image, CAM.border_v, SETTINGS)
    assert finger is not None and abs(finger.tip_v_px - tip_v) <= 1.0
    # The wrapped distance is ≈ 6 units: a 3-unit tolerance ends the finger where the hue flips.
    narrow = find_finger(image, CAM.border_v, dataclasses.replace(SETTINGS, hue_threshold=3))
    assert narrow is not None and narrow.tip_v_px <= CAM.border_v + 12


def test_an_empty_border_row_with_weak_steps_is_no_finger() -> None:
    rng = np.random.default_rng(0)
    row = np.clip(30 + rng.normal(0, 2, 1280), 0, 255).astype(np.uint8)
    assert finger_edges(row, SETTINGS) is None
    row[600:660] = 34                       # a 4-level step: below min_edge_step (6)
    assert finger_edges(row, SETTINGS) is None
    assert finger_edges(row, dataclasses.replace(SETTINGS, min_edge_step=2)) is not None
    row[600:660] = 60
    assert finger_edges(row, SETTINGS) is not None


def test_a_border_segment_wider_than_a_finger_is_no_finger() -> None:
    row = np.full(1280, 20, np.uint8)
    row[300:900] = 205
    assert finger_edges(row, SETTINGS) is None
    assert finger_edges(row, dataclasses.replace(SETTINGS, max_finger_width_px=700)) is not None


def test_a_long_minimum_row_count_still_finds_a_long_finger() -> None:
    tip_v = round(CAM.v(100.0))
    image = finger_image(CAM, 640.0, tip_v, 60.0)
    finger = find_finger(image, CAM.border_v, dataclasses.replace(SETTINGS, min_finger_rows=40))
    assert finger is not None and abs(finger.tip_v_px - tip_v) <= 1.0
