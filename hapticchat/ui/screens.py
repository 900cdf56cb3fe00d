"""What the screen shows during calibration and recording, rendered at the screen's pixels.

The calibration page displays exactly these images (sent as frames and stretched to the
full-screen view, so screen pixel (x, y) is where the user sees it), and the touchset records
exactly these as `displayed`, so a recorded or synthetic capture always matches its pattern.
The reference points are the paper's (docs/geometry.md and the touchset format): the
horizontal midpoint at 1/3 of the height, and 101 px (of 1280, scaled) right of it at 22/30 of
the height; the best tracker takes seven more spread over the camera's view
(`best_reference_points`). The five verification dots (the paper's Fig. 12 procedure) lie inside the
camera's visible triangle. `Steadiness` decides when a finger has rested on a dot long
enough to capture.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.settings import ScreenSettings

__all__ = [
    "ScreenPoint",
    "Steadiness",
    "best_reference_points",
    "dot_screen",
    "reference_points",
    "triangle_pattern",
    "verification_points",
]


@dataclass(frozen=True)
class ScreenPoint:
    """A point on the screen in screen pixels."""

    x_px: float
    y_px: float


def triangle_pattern(screen: ScreenSettings) -> np.ndarray:
    """White screen, black triangle: top-left, top-right and bottom-middle corners."""
    w, h = screen.width_px, screen.height_px
    image = np.full((h, w, 3), 255, np.uint8)
    corners = np.array([[0, 0], [w - 1, 0], [(w - 1) // 2, h - 1]], np.int32)
    cv2.fillPoly(image, [corners], (0, 0, 0), cv2.LINE_8)
    return image


def reference_points(screen: ScreenSettings) -> tuple[ScreenPoint, ScreenPoint]:
    """The paper's two references (§3.4.1-3.4.2)."""
    w, h = screen.width_px, screen.height_px
    return (ScreenPoint(w / 2.0, h / 3.0),
            ScreenPoint(w / 2.0 + 101.0 * w / 1280.0, 22.0 * h / 30.0))


def best_reference_points(screen: ScreenSettings) -> tuple[ScreenPoint, ...]:
    """The paper's two references, then 7 of a 3×3 grid inside the camera's visible triangle.

    The best tracker fits a homography to every reference (≥ 4, up to the touchset's 9), so they
    should spread over the region touched. The grid's rows lie at 40 %, 63 % and 86 % of the
    height, its columns on the midline and at ±60 % of the half-width a 60° webcam about 20 mm
    above the screen sees at that row (`hapticchat.apps.record.dot_grid`'s rule); the top- and
    middle-centre points are left out because the paper's two already sample there (as the
    rendered touchsets' references, docs/renderer.md). Every point is a whole pixel: the dot is
    drawn centred on one (`dot_screen`), and a saved touchset keeps it exactly.
    """
    mm_x, mm_y = screen.mm_per_px_x, screen.mm_per_px_y
    points = [(p.x_px, p.y_px) for p in reference_points(screen)]
    for row, fy in enumerate((0.40, 0.63, 0.86)):
        y_mm = fy * screen.height_mm
        half_mm = min(0.5 * (y_mm + 20.0), screen.width_mm / 2 - 15.0)
        for col in (-0.6, 0.0, 0.6):
            if col == 0.0 and row < 2:
                continue
            points.append(((screen.width_mm / 2 + col * half_mm) / mm_x, y_mm / mm_y))
    return tuple(ScreenPoint(float(round(x)), float(round(y))) for x, y in points)


def verification_points(screen: ScreenSettings) -> tuple[ScreenPoint, ...]:
    """Five dots between the two references' rows (1/3 and 22/30 of the height).

    That is the band the paper's two references calibrate, where the call view's body boxes
    usually are; below it the finger is only a few pixels long in the camera and the vertical
    error grows (docs/ui.md gives numbers), so it is verified separately by `hapticchat bench`.
    """
    w, h = screen.width_px, screen.height_px
    return tuple(ScreenPoint(fx * w, fy * h) for fx, fy in (
        (0.50, 0.45), (0.40, 0.58), (0.60, 0.58), (0.35, 0.70), (0.65, 0.70)))


def dot_screen(screen: ScreenSettings, point: ScreenPoint | None, *,
               background: np.ndarray | None = None, radius_px: int = 9) -> np.ndarray:
    """A background (default black) with a target dot: white ring, red centre."""
    w, h = screen.width_px, screen.height_px
    image: np.ndarray = (np.zeros((h, w, 3), np.uint8) if background is None else
                         cv2.resize(background, (w, h), interpolation=cv2.INTER_AREA))
    if point is not None:
        centre = (round(point.x_px), round(point.y_px))
        cv2.circle(image, centre, radius_px + 5, (255, 255, 255), 2, cv2.LINE_AA)
        cv2.circle(image, centre, radius_px // 2, (40, 40, 255), -1, cv2.LINE_AA)
    return image


class Steadiness:
    """True once the last `frames` observations are all present and within `tolerance_px`.

    Fed one observed point (a fingertip in camera pixels, or a located touch in screen pixels)
    or None per frame. `lifted` tells whether the last `frames_absent` frames had no point: the
    flow waits for it between dots, so the finger resting on the previous dot is never taken
    for the next one.
    """

    def __init__(self, *, frames: int = 6, tolerance_px: float = 2.0,
                 frames_absent: int = 2) -> None:
        self.frames = frames
        self.tolerance_px = tolerance_px
        self._points: deque[tuple[float, float] | None] = deque(maxlen=max(frames,
                                                                           frames_absent))
        self.frames_absent = frames_absent

    def reset(self) -> None:
        self._points.clear()

    def feed(self, point: tuple[float, float] | None) -> bool:
        self._points.append(point)
        return self.steady

    @property
    def steady(self) -> bool:
        recent = list(self._points)[-self.frames:]
        if len(recent) < self.frames or any(p is None for p in recent):
            return False
        points = np.array(recent, np.float64)
        spread = np.hypot(*(points - np.median(points, axis=0)).T)
        return bool(spread.max() <= self.tolerance_px)

    @property
    def lifted(self) -> bool:
        recent = list(self._points)[-self.frames_absent:]
        return len(recent) == self.frames_absent and all(p is None for p in recent)

    @property
    def median(self) -> tuple[float, float]:
        points = np.array([p for p in list(self._points)[-self.frames:] if p is not None])
        if len(points) == 0:
            return (math.nan, math.nan)
        return float(np.median(points[:, 0])), float(np.median(points[:, 1]))
