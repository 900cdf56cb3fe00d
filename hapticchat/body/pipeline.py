"""`BodyRegions`: one object that turns each remote video frame into a `BodyLayout`.

It wires the parts in the order the call needs them: while a face is tracked, the cascade searches
only around it (a few milliseconds); when that finds nothing, or nothing is tracked, it searches
the whole downscaled frame; the tracker smooths, holds or rejects; the layout is hung on the
tracked face box. One instance follows one video stream: it keeps state between frames and is not
thread-safe, so the caller runs it in one worker thread (OpenCV releases the GIL while it
detects), e.g. `await loop.run_in_executor(pool, regions.process, image, t_ms)` at ≥ 10 Hz while
the video itself plays at full rate. No asyncio, no I/O here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hapticchat.body.face import FaceCandidate, FaceDetector
from hapticchat.body.layout import BodyLayout, build_layout
from hapticchat.body.tracking import FaceTracker
from hapticchat.errors import BodyError
from hapticchat.settings import BodySettings

__all__ = ["BodyRegions"]


class BodyRegions:
    """Face detection, tracking and layout for one stream of frames."""

    def __init__(self, settings: BodySettings | None = None, *,
                 cascade_path: str | Path | None = None) -> None:
        self.settings = settings if settings is not None else BodySettings()
        self.detector = FaceDetector(self.settings, cascade_path=cascade_path)
        self.tracker = FaceTracker(self.settings)
        self._frame_size: tuple[int, int] | None = None
        self.last_layout: BodyLayout | None = None

    def reset(self) -> None:
        """Forget the tracked face (a new call, a cut in the video)."""
        self.tracker.reset()
        self._frame_size = None
        self.last_layout = None

    def process(self, image_bgr: np.ndarray, t_ms: float) -> BodyLayout | None:
        """The layout on this frame (taken at `t_ms`), or None when no face is tracked."""
        if image_bgr.ndim not in (2, 3) or image_bgr.size == 0:
            raise BodyError(f"body regions need a BGR image, got shape {image_bgr.shape}")
        height_px, width_px = image_bgr.shape[:2]
        if self._frame_size != (width_px, height_px):
            # A new resolution invalidates pixel-space tracking state.
            self.tracker.reset()
            self._frame_size = (width_px, height_px)
        candidates: tuple[FaceCandidate, ...] = ()
        prior = self.tracker.predict(t_ms)
        if prior is not None and self.settings.roi_search:
            candidates = self.detector.detect_near(image_bgr, prior)
        if not candidates:
            candidates = self.detector.detect(image_bgr)
        face = self.tracker.update(candidates, t_ms)
        if face is None:
            self.last_layout = None
            return None
        layout = build_layout((face.x_px, face.y_px, face.w_px, face.h_px), width_px, height_px,
                              self.settings, t_ms=t_ms, held=face.held)
        self.last_layout = layout
        return layout
