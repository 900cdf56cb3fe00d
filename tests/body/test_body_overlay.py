"""The overlay of Figs. 17–18: colours where the boxes are, the touched number large."""

from __future__ import annotations

import numpy as np

from hapticchat.body import build_layout, draw_overlay
from hapticchat.body.layout import BodyLayout
from hapticchat.body.overlay import FACE_COLOUR_BGR, TORSO_COLOUR_BGR
from hapticchat.settings import BodySettings

W, H = 640, 480


def grey() -> np.ndarray:
    return np.full((H, W, 3), 128, np.uint8)


def layout() -> BodyLayout:
    return build_layout((280.0, 60.0, 80.0, 80.0), W, H, BodySettings())


def share(image: np.ndarray, colour: tuple[int, int, int], x0: int, y0: int, x1: int,
          y1: int) -> float:
    """Share of the pixels in [x0, x1) x [y0, y1) within 40 of `colour` in every channel."""
    patch = image[y0:y1, x0:x1].astype(int)
    return float(np.all(np.abs(patch - np.array(colour)) < 40, axis=2).mean())


def test_face_is_yellow_and_boxes_are_red_on_their_borders() -> None:
    source = grey()
    out = draw_overlay(source, layout())
    assert np.all(source == 128), "the input must not be drawn on"
    # Face box 280..360 x 60..140: its left border column is yellow, its middle untouched.
    assert share(out, FACE_COLOUR_BGR, 280, 70, 281, 130) > 0.95
    assert share(out, (128, 128, 128), 300, 100, 340, 130) == 1.0
    # Box 1 at 220..260 x 160..200, box 10 at 380..420 x 200..240: red top borders.
    assert share(out, TORSO_COLOUR_BGR, 225, 160, 255, 161) > 0.95
    assert share(out, TORSO_COLOUR_BGR, 385, 200, 415, 201) > 0.95


def test_touched_box_shows_its_number_large() -> None:
    plain = draw_overlay(grey(), layout())
    touched = draw_overlay(grey(), layout(), touched=8)
    # Box 8 is 300..340 x 200..240; below its small corner number, the large "08" in red.
    middle = (310, 219, 330, 230)
    assert share(plain, TORSO_COLOUR_BGR, *middle) == 0.0
    assert share(touched, TORSO_COLOUR_BGR, *middle) > 0.15
    # Other boxes are unchanged by the touch (box 2's middle stays grey in both).
    assert np.array_equal(plain[215:225, 270:290], touched[215:225, 270:290])


def test_touched_face_and_touch_point() -> None:
    out = draw_overlay(grey(), layout(), touched=0, point=(0.8, 0.8))
    assert share(out, FACE_COLOUR_BGR, 305, 90, 335, 110) > 0.1
    px, py = round(0.8 * W), round(0.8 * H)
    assert share(out, (255, 255, 255), px - 1, py - 1, px + 2, py + 2) > 0.5


def test_no_layout_returns_an_unchanged_copy() -> None:
    source = grey()
    out = draw_overlay(source, None)
    assert out is not source and np.array_equal(out, source)


def test_grey_input_gives_a_colour_overlay() -> None:
    out = draw_overlay(np.full((H, W), 128, np.uint8), layout())
    assert out.shape == (H, W, 3)
    assert share(out, FACE_COLOUR_BGR, 280, 70, 281, 130) > 0.95
