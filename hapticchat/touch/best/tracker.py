"""`BestTracker` (`method: best`): up to two touches per image, hover rejected.

Per frame: the fingers crossing the border (`hapticchat.touch.best.finger`), each tip mapped to
the screen plane by the calibration's homography. A finger whose width near the tip, in mm at
the tip's apparent depth, exceeds `hover_width_ratio` × the references' width, or whose colour
ends well above the row where a touching finger of its width has its tip (the gap between a
hovering finger and its mirror), is hovering and is not a touch. `process` returns the first touch
as the paper's `Touch` (so the bench and the CLI take either tracker); `process_all` returns
every touch. No state between frames: `TouchStateMachine` (`hapticchat.touch.events`) does that.
"""

from __future__ import annotations

import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.touch.best.calibration import (
    BestCalibration,
    finger_width_mm,
    locate_fingers,
    tip_predictor,
    to_screen_mm,
)
from hapticchat.touch.best.finger import BestFinger, FingerParams
from hapticchat.touch.finger import FingerObservation
from hapticchat.touch.tracker import Touch

__all__ = ["BestTracker"]


class BestTracker:
    """The improved tracker (`method: best`)."""

    def __init__(self, calibration: BestCalibration, params: FingerParams | None = None, *,
                 hover_width_ratio: float = 1.6, hover_gap: float = 0.5) -> None:
        self.calibration = calibration
        self.params = params or FingerParams()
        self.hover_width_ratio = hover_width_ratio
        self.hover_gap = hover_gap
        self._predict = tip_predictor(calibration.homography, calibration.touch_width_mm,
                                      calibration.border_a_px, calibration.camera_height_px)

    def process_all(self, image: np.ndarray, t_ms: float) -> list[Touch]:
        """Every touch (0–2) in one BGR image taken at `t_ms`."""
        cal = self.calibration
        if image.shape[0] != cal.camera_height_px or image.shape[1] != cal.camera_width_px:
            raise CalibrationError(
                f"image is {image.shape[1]}×{image.shape[0]} but the calibration was made at "
                f"{cal.camera_width_px}×{cal.camera_height_px}: set the camera to that size or "
                "calibrate again")
        touches = []
        for finger in locate_fingers(image, cal.band_rows, cal.empty_band, cal.border_a_px,
                                     cal.border_b, self.params, self._predict):
            width_ratio = finger_width_mm(cal.homography, finger) / cal.touch_width_mm
            if width_ratio > self.hover_width_ratio or self._gap(finger) > self.hover_gap:
                continue
            x_mm, y_mm = to_screen_mm(cal.homography, finger.tip_u_px, finger.tip_v_px)
            border_v = cal.border_a_px + cal.border_b * finger.tip_u_px
            observation = FingerObservation(
                tip_u_px=finger.tip_u_px, tip_v_px=finger.tip_v_px,
                length_px=finger.tip_v_px - border_v, left_u_px=finger.left_u_px,
                right_u_px=finger.right_u_px, rows=finger.rows, fill=1.0,
                stopped_by="gap")
            touches.append(Touch(
                t_ms=t_ms, x_mm=x_mm, y_mm=y_mm, x_px=x_mm / cal.screen.mm_per_px_x,
                y_px=y_mm / cal.screen.mm_per_px_y, observation=observation,
                confidence=float(max(0.0, 1.0 - abs(width_ratio - 1.0)))))
        return touches

    def _gap(self, finger: BestFinger) -> float:
        """How far the finger's colour ends above the row where a touching finger of its width
        has its tip, as a share of that row's distance to the horizon (≈ the tip's height over
        the glass ÷ the camera's): 0 for a touch, about hover/z_c for a hovering finger."""
        if finger.predicted_v_px is None:
            return 0.0
        h = self.calibration.homography
        horizon_v = -(h[2, 0] * finger.tip_u_px + h[2, 2]) / h[2, 1]
        depth = finger.predicted_v_px - horizon_v
        return float((finger.predicted_v_px - finger.follow_v_px) / depth) if depth > 0 else 0.0

    def process(self, image: np.ndarray, t_ms: float) -> Touch | None:
        """The (first) touch in one BGR image, or None."""
        touches = self.process_all(image, t_ms)
        return touches[0] if touches else None
