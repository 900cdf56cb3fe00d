"""`BestTracker` (`method: best`): up to two touches per image, hover rejected.

Per frame: the fingers crossing the border, each tip mapped to the screen plane by a homography
fitted to the reference touches. When the caller passes what the screen displayed and the
calibration holds the screen model, each finger is found by its silhouette against the
predicted empty screen (`hapticchat.touch.best.silhouette`) and a finger whose tip does not meet
its mirror image is hovering. Otherwise fingers are found by colour
(`hapticchat.touch.best.finger`) and a finger that is much wider in mm than the references', or
whose colour ends well above the row where a touching finger of its width has its tip, is
hovering. `process` returns the first touch as the paper's `Touch` (so the bench and the CLI take
either tracker); `process_all` returns every touch. No state between frames:
`TouchStateMachine` (`hapticchat.touch.events`) does that.
"""
from __future__ import annotations

import cv2
import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.touch.best.calibration import (
    BestCalibration,
    finger_width_mm,
    locate_fingers,
    tip_predictor,
    to_screen_mm,
    width_mm_at,
)
from hapticchat.touch.best.finger import BestFinger, FingerParams
from hapticchat.touch.best.screen_model import ContentPyramid, ExpectFn
from hapticchat.touch.best.silhouette import SilhouetteParams
from hapticchat.touch.finger import FingerObservation
from hapticchat.touch.tracker import Touch

__all__ = ["BestTracker"]


class BestTracker:
    """The improved tracker (`method: best`)."""

    def __init__(self, calibration: BestCalibration, params: FingerParams | None = None, *,
                 hover_width_ratio: float = 1.6, hover_gap: float = 0.5,
                 silhouette: SilhouetteParams | None = None,
                 hover_mirror_contrast: float = 1.0, hover_faint_mirror: float = 1.4,
                 hover_faint_width_ratio: float = 1.4) -> None:
        self.calibration = calibration
        self.params = params or FingerParams()
        self.silhouette = silhouette or SilhouetteParams()
        self.hover_width_ratio = hover_width_ratio
        self.hover_gap = hover_gap
        self.hover_mirror_contrast = hover_mirror_contrast
        self.hover_faint_mirror = hover_faint_mirror
        self.hover_faint_width_ratio = hover_faint_width_ratio
        self._shown: tuple[np.ndarray, ContentPyramid] | None = None
        self._predict = tip_predictor(calibration.homography, calibration.touch_width_mm,
                                      calibration.border_a_px, calibration.camera_height_px)

    def process_all(self, image: np.ndarray, t_ms: float,
                    displayed: np.ndarray | None = None) -> list[Touch]:
        """Every touch (0–2) in one BGR image taken at `t_ms`; `displayed` is what the screen
        showed meanwhile (BGR, any size: it is stretched to the screen), when it is known.

        With `displayed` and a calibration holding the screen model, fingers are found by
        their silhouette against the predicted empty screen; otherwise by colour."""
        cal = self.calibration
        if image.shape[0] != cal.camera_height_px or image.shape[1] != cal.camera_width_px:
            raise CalibrationError(
                f"image is {image.shape[1]}×{image.shape[0]} but the calibration was made at "
                f"{cal.camera_width_px}×{cal.camera_height_px}: set the camera to that size or "
                "calibrate again")
        expect = self._expect(displayed)
        homography, touch_width = cal.homography, cal.touch_width_mm
        black = None
        if expect is not None and cal.silhouette is not None:
            homography, touch_width = cal.silhouette.homography, cal.silhouette.touch_width_mm
            black = cal.silhouette.model.black_light
        touches = []

        def width_ratio_at(u: float, v: float, width_px: float) -> float:
            # How much wider the finger looks there than a touching one would (a waist where it
            # looks far wider is content behind it, not the tip).
            return width_mm_at(homography, u, v, width_px) / touch_width

        for finger in locate_fingers(image, cal.band_rows, cal.empty_band, cal.border_a_px,
                                     cal.border_b, self.params, self._predict, expect,
                                     self.silhouette, width_ratio_at, black):
            width_ratio = finger_width_mm(homography, finger) / touch_width
            if self._hovering(finger, width_ratio):
                continue
            x_mm, y_mm = to_screen_mm(homography, finger.tip_u_px, finger.tip_v_px)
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

    def _expect(self, displayed: np.ndarray | None) -> ExpectFn | None:
        silhouette = self.calibration.silhouette
        if displayed is None or silhouette is None:
            return None
        if self._shown is None or self._shown[0] is not displayed:
            screen = self.calibration.screen
            shown = displayed if displayed.ndim == 3 else np.dstack([displayed] * 3)
            if shown.shape[:2] != (screen.height_px, screen.width_px):
                shown = cv2.resize(shown, (screen.width_px, screen.height_px),
                                   interpolation=cv2.INTER_AREA)
            # Kept with its source array: the same displayed image is prepared once.
            self._shown = (displayed, ContentPyramid(shown))
        return silhouette.model.expect(self._shown[1])

    def _hovering(self, finger: BestFinger, width_ratio: float) -> bool:
        """Whether `finger` hovers: by its mirror (silhouette) or by its width and colour end."""
        if finger.width_px is not None:
            # A touching tip meets its mirror: the screen right under it is changed. A faint
            # mirror (a dark finger) counts as a hover only with a finger that also looks too
            # wide for a touch at its row; widths alone vary too much between hands.
            contrast = finger.mirror_contrast
            if contrast is None:
                return False
            return contrast < self.hover_mirror_contrast or (
                contrast < self.hover_faint_mirror and
                width_ratio > self.hover_faint_width_ratio)
        return width_ratio > self.hover_width_ratio or self._gap(finger) > self.hover_gap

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

    def process(self, image: np.ndarray, t_ms: float,
                displayed: np.ndarray | None = None) -> Touch | None:
        """The (first) touch in one BGR image, or None."""
        touches = self.process_all(image, t_ms, displayed)
        return touches[0] if touches else None

