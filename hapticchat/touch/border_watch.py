"""Has the touch camera moved since calibration? A watch on the bottom border's neighbourhood.

Every touch position depends on the bottom border row found at calibration (§3.2.1); a bumped
camera moves it and every touch goes wrong by millimetres. The pattern is not on screen during a
call, so the watch compares, frame by frame, the vertical-gradient profile of the rows just above
and at the calibrated border (mean |∂I/∂v| over the central columns: bezel, desk and room make a
stable signature there, while the screen's own image below changes with the call and is left
out) with the profile of the first frames after calibration, and finds the row shift that best
aligns them (normalised cross-correlation). A median shift over the last frames beyond
`tolerance_px` means the camera moved.
"""

from __future__ import annotations

from collections import deque

import cv2
import numpy as np

__all__ = ["BorderWatch"]


class BorderWatch:
    """Feed touch-camera frames; `moved` turns True when the border's rows shifted."""

    def __init__(self, border_v_px: float, *, search_px: int = 40, max_shift_px: int = 15,
                 tolerance_px: float = 3.0, baseline_frames: int = 5,
                 window_frames: int = 9) -> None:
        self.border_v_px = border_v_px
        self.search_px = search_px
        self.max_shift_px = max_shift_px
        self.tolerance_px = tolerance_px
        self.below_px = 4
        self._baseline: list[np.ndarray] = []
        self._baseline_frames = baseline_frames
        self._reference: np.ndarray | None = None
        self._shifts: deque[int] = deque(maxlen=window_frames)

    def _profile(self, image: np.ndarray) -> np.ndarray:
        # Rows above the border (bezel, desk, room: static) and a few below it; the screen's own
        # image lies further below and changes with the call, so it is left out.
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
        height, width = grey.shape
        m = self.max_shift_px
        first = round(self.border_v_px) - self.search_px - m
        last = round(self.border_v_px) + self.below_px + m
        profile = np.zeros(last - first, np.float32)
        top, bottom = max(0, first), min(height - 1, last + 1)
        if bottom - top >= 2:
            band = grey[top:bottom, width // 4: 3 * width // 4].astype(np.float32)
            gradient = np.abs(np.diff(band, axis=0)).mean(axis=1)
            count = min(len(gradient), len(profile) - (top - first))
            profile[top - first:top - first + count] = gradient[:count]
        return profile

    def update(self, image: np.ndarray) -> int | None:
        """The row shift of this frame against the calibration-time profile (None: learning)."""
        profile = self._profile(image)
        if self._reference is None:
            self._baseline.append(profile)
            if len(self._baseline) >= self._baseline_frames:
                self._reference = np.median(np.array(self._baseline), axis=0)
            return None
        reference = self._reference
        m = self.max_shift_px
        core = reference[m:len(reference) - m]
        core = (core - core.mean()) / (core.std() + 1e-6)
        best, best_score = 0, -np.inf
        for shift in range(-m, m + 1):
            window = profile[m + shift:m + shift + len(core)]
            score = float(np.dot(core, (window - window.mean()) / (window.std() + 1e-6)))
            if score > best_score:
                best, best_score = shift, score
        self._shifts.append(best)
        return best

    @property
    def shift_px(self) -> float:
        return float(np.median(self._shifts)) if self._shifts else 0.0

    @property
    def moved(self) -> bool:
        return len(self._shifts) == self._shifts.maxlen and abs(self.shift_px) > self.tolerance_px
