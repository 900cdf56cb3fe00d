"""The camera-bumped watch on a real photograph: a shift of the image's rows is noticed, jitter
and changing content elsewhere are not."""

from __future__ import annotations

import cv2
import numpy as np
from skimage import data

from hapticchat.touch.border_watch import BorderWatch

PHOTO = cv2.resize(cv2.cvtColor(data.coffee(), cv2.COLOR_RGB2BGR), (640, 480))
CALL = cv2.resize(cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR), (640, 480))


def scene(shift_px: int, rng: np.random.Generator, content_shift_px: int = 0) -> np.ndarray:
    """The photo as the room above row 250 and a changing "screen image" below it."""
    moved = np.roll(PHOTO, shift_px, axis=0)
    screen = np.roll(CALL, content_shift_px, axis=1)
    moved[250 + shift_px:] = screen[250 + shift_px:]
    noisy = moved.astype(np.int16) + rng.normal(0, 3, moved.shape).astype(np.int16)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def test_a_bump_of_six_rows_is_noticed_with_its_size() -> None:
    rng = np.random.default_rng(1)
    watch = BorderWatch(250.0)
    for _ in range(5 + 9):
        watch.update(scene(0, rng))
    assert not watch.moved and watch.shift_px == 0.0
    for k in range(9):
        watch.update(scene(6, rng, content_shift_px=11 * k))
    assert watch.moved and watch.shift_px == 6.0


def test_wobble_and_a_changing_screen_image_are_not_a_bump() -> None:
    rng = np.random.default_rng(2)
    watch = BorderWatch(250.0)
    for k in range(30):
        watch.update(scene(k % 2, rng, content_shift_px=7 * k))
    assert not watch.moved and abs(watch.shift_px) <= 1.0
