"""Drawn scenes for the silhouette tests: a finger (a bar with a round cap) and its mirror image
on a known screen with the empty view given exactly, drawn change maps and silhouettes, and how
wide a touching finger looks (`WidthRatio`s)."""

from __future__ import annotations

import cv2
import numpy as np

from hapticchat.touch.best.silhouette import SilhouetteParams, WidthRatio
from hapticchat.touch.best.silhouette.changes import _Changes
from hapticchat.touch.best.silhouette.mask import _without_specks
from hapticchat.touch.best.silhouette.params import _Tip
from hapticchat.touch.best.silhouette.waist import _first_waist

HEIGHT, WIDTH = 300, 200


START, LEFT, RIGHT, CENTRE = 10, 70, 129, 99.5   # the finger crosses the border at 70..129


RADIUS = 30


SKIN = (120, 150, 200)                           # BGR


def finger_mask(tip_row: int) -> np.ndarray:
    """The finger crossing the border at LEFT..RIGHT: a bar with a round cap ending at
    `tip_row` (255 inside)."""
    finger = np.zeros((HEIGHT, WIDTH), np.uint8)
    cv2.rectangle(finger, (LEFT, 0), (RIGHT, tip_row - RADIUS), 255, -1)
    cv2.circle(finger, (int(CENTRE), tip_row - RADIUS), RADIUS, 255, -1)
    return finger


def scene(screen: np.ndarray, tip_row: int, *, gap_rows: int = 0,
          mirror_share: float = 0.3) -> np.ndarray:
    """`screen` with a finger whose cap ends at `tip_row` and its mirror image `gap_rows`
    below it (a hover), which adds `mirror_share` of the finger's light to the screen."""
    finger = finger_mask(tip_row)
    mirror = np.zeros_like(finger)
    flipped = finger[: tip_row + 1][::-1]
    top = tip_row + 1 + gap_rows
    rows = min(flipped.shape[0], HEIGHT - top)
    mirror[top: top + rows] = flipped[:rows]
    image = screen.astype(np.float32)
    image[mirror > 0] += mirror_share * np.array(SKIN, np.float32)
    image[finger > 0] = SKIN
    return np.clip(image, 0, 255).astype(np.uint8)


def flat_screen(bgr: tuple[int, int, int]) -> np.ndarray:
    screen = np.empty((HEIGHT, WIDTH, 3), np.uint8)
    screen[:] = bgr
    return screen


def exact(screen: np.ndarray):  # type: ignore[no-untyped-def]
    return lambda v0, v1, u0, u1: screen[v0:v1, u0:u1].astype(np.float32)


def touching_60px(u: float, v: float, width: float) -> float:
    """A touching finger looks 60 px wide everywhere."""
    return width / 60.0


def touching_100px(u: float, v: float, width: float) -> float:
    """A touching finger looks 100 px wide everywhere."""
    return width / 100.0


def as_wide_as_touching(u: float, v: float, width: float) -> float:
    """The finger looks as wide as a touching one, whatever its width."""
    return 1.0


def touching_60px_at(row: float) -> WidthRatio:
    """A touching finger looks 60 px wide at `row`, narrower above (as the fourth power of the
    row)."""
    def ratio(u: float, v: float, width: float) -> float:
        return width / (60.0 * (v / row) ** 4)
    return ratio


def drawn_finger_change(cap_level: float) -> np.ndarray:
    """A change map drawn directly (200 × 80): a finger 60 px wide changing the view by 50 down
    to row 80, then its round cap, ending at row 110, changing it by `cap_level`."""
    change = np.zeros((200, 80), np.float32)
    change[:80, 10:70] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39, 80), 30, 1, -1)
    cap[:80] = 0
    change[cap > 0] = cap_level
    return change


def draw_mirror(change: np.ndarray, top_row: int, centre_row: int) -> None:
    """Draw into `change` the mirror of the finger of `drawn_finger_change`, changing the view
    by 40 from `top_row` down: a round cap (radius 30) about `centre_row`, the finger's full
    width below it."""
    mirror = np.zeros(change.shape, np.uint8)
    cv2.circle(mirror, (39, centre_row), 30, 1, -1)
    change[top_row:][mirror[top_row:] > 0] = 40.0
    change[centre_row:, 10:70] = 40.0


def changes_of(change: np.ndarray) -> _Changes:
    """`change` as the silhouette's changes of rows 0.. (the frame and prediction unused)."""
    rows, cols = change.shape
    return _Changes(0, rows, np.zeros((rows, cols, 3), np.float32),
                    np.zeros((rows + 4, cols, 3), np.float32), change)


def drawn_first_waist(change: np.ndarray, params: SilhouetteParams,
                      width_ratio: WidthRatio) -> tuple[np.ndarray, _Changes,
                                                        tuple[int, _Tip] | None]:
    """The silhouette of a drawn change map (its finger 60 px wide), the map as the
    silhouette's changes, and the silhouette's first waist."""
    on = change >= params.change_level
    counts = on.sum(axis=1).astype(np.float64)
    found = _first_waist(on, counts, _without_specks(on, params.speck_px), 60.0, 0, 0, params,
                         width_ratio)
    return on, changes_of(change), found
