"""`TouchTracker`: one camera image in, one touch (or none) out — the paper's method (§3).

The tracker holds a `Calibration` and the `TrackerSettings`; `process(image, t_ms)` finds the
finger below the calibrated border row (`hapticchat.touch.finger`), then converts its length
with eq. (5) and its tip column with eqs. (12)–(14) into screen millimetres and pixels. It keeps
no state between frames (touch events and smoothing live elsewhere) and does no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.settings import TrackerSettings
from hapticchat.touch.calibration import Calibration
from hapticchat.touch.finger import FingerObservation, find_finger
from hapticchat.touch.geometry import horizontal_mm, vertical_mm

__all__ = ["Touch", "TouchTracker"]


@dataclass(frozen=True)
class Touch:
    """A located touch: screen position (mm from the top-left, and screen px) and what was seen."""

    t_ms: float
    x_mm: float
    y_mm: float
    x_px: float
    y_px: float
    observation: FingerObservation
    confidence: float


class TouchTracker:
    """The paper's touch tracker (`method: paper`)."""

    def __init__(self, calibration: Calibration, settings: TrackerSettings) -> None:
        self.calibration = calibration
        self.settings = settings

    def process(self, image: np.ndarray, t_ms: float,
                displayed: np.ndarray | None = None) -> Touch | None:
        """The touch in one BGR camera image taken at `t_ms`, or None when no finger touches.

        `displayed` (what the screen showed) is accepted for the trackers' common interface;
        the paper's method does not use it."""
        cal = self.calibration
        if image.shape[0] != cal.camera_height_px or image.shape[1] != cal.camera_width_px:
            raise CalibrationError(
                f"image is {image.shape[1]}×{image.shape[0]} but the calibration was made at "
                f"{cal.camera_width_px}×{cal.camera_height_px}: set the camera to that size or "
                "calibrate again")
        finger = find_finger(image, cal.border_v_px, self.settings)
        if finger is None or finger.length_px <= 0:
            return None
        y_mm = vertical_mm(finger.length_px, cal.vertical)                 # eq. (5)
        x_mm = horizontal_mm(finger.tip_u_px, y_mm, cal.d_mm, cal.horizontal)  # eqs. (12)–(14)
        screen = cal.screen
        return Touch(
            t_ms=t_ms, x_mm=x_mm, y_mm=y_mm,
            x_px=x_mm / screen.mm_per_px_x, y_px=y_mm / screen.mm_per_px_y,
            observation=finger, confidence=finger.fill,
        )
