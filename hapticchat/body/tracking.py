"""Temporal tracking of the one face the layout hangs on: smoothing, hold, jump rejection.

Haar boxes jitter by a few per cent from frame to frame and the cascade misses a face now and then
(a turned head, motion blur). `FaceTracker` keeps the face box steady and alive across those: an
alpha-beta filter on the box centre and size (gain `1 - smoothing`, velocity gain
`alpha² / (2 - alpha)`, the critically damped choice), so a face moving at constant speed is
followed without lag; a detection whose centre lies more than `max_jump_faces` face lengths from
the prediction, or whose size changes by more than `max_scale_change`, is rejected as implausible
(a second person, a poster); when no acceptable detection arrives the last box is held, still, for
`hold_ms`, then the track is dropped and the next detection starts a new one. Times are the
caller's `t_ms`; boxes are pixels of the full frame. Pure state, no I/O.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hapticchat.body.face import FaceCandidate
from hapticchat.settings import BodySettings

__all__ = ["FaceTracker", "TrackedFace"]

# A velocity estimated over less than this is noise: two frames cannot be closer in time.
_MIN_DT_MS = 1.0


@dataclass(frozen=True)
class TrackedFace:
    """The smoothed face box in pixels of the full frame; `held` when not seen in this frame."""

    x_px: float
    y_px: float
    w_px: float
    h_px: float
    held: bool
    seen_ms: float

    def as_candidate(self) -> FaceCandidate:
        return FaceCandidate(self.x_px, self.y_px, self.w_px, self.h_px)


class FaceTracker:
    """Follows one face across frames; feed it each frame's plausible detections."""

    def __init__(self, settings: BodySettings) -> None:
        self.settings = settings
        self.reset()

    def reset(self) -> None:
        """Forget the face: the next detection starts a new track."""
        self._state: np.ndarray | None = None  # centre x, centre y, width, height (px)
        self._velocity = np.zeros(4)  # px per ms
        self._updated_ms = 0.0
        self._seen_ms = 0.0
        self._moving = False  # the velocity is an estimate from consecutive detections
        self._held = False  # the last frame had no acceptable detection

    @property
    def tracking(self) -> bool:
        return self._state is not None

    def predict(self, t_ms: float) -> FaceCandidate | None:
        """Where the tracked face should be at `t_ms` (None without a track)."""
        if self._state is None:
            return None
        return _box(self._state + self._velocity * max(0.0, t_ms - self._updated_ms))

    def update(self, candidates: Sequence[FaceCandidate], t_ms: float) -> TrackedFace | None:
        """The tracked face after this frame's detections (largest first), or None."""
        s = self.settings
        if self._state is None:
            if not candidates:
                return None
            self._state = _vector(candidates[0])
            self._velocity = np.zeros(4)
            self._updated_ms = self._seen_ms = t_ms
            self._moving = self._held = False
            return self._result(held=False)
        dt_ms = max(0.0, t_ms - self._updated_ms)
        predicted = self._state + self._velocity * dt_ms
        match = next((c for c in candidates if self._plausible(c, predicted)), None)
        if match is None:
            if t_ms - self._seen_ms > s.hold_ms:
                self.reset()
                return None
            # Hold still: extrapolating a face nobody sees would walk the boxes off the body.
            self._velocity = np.zeros(4)
            self._updated_ms = t_ms
            self._moving = False
            self._held = True
            return self._result(held=True)
        if self._held:
            # Back after a gap: the held box is stale, smoothing towards it would only lag.
            self._state = _vector(match)
            self._velocity = np.zeros(4)
            self._moving = False
        else:
            alpha = 1.0 - s.smoothing
            beta = alpha * alpha / (2.0 - alpha)
            residual = _vector(match) - predicted
            self._state = predicted + alpha * residual
            if self._moving:
                self._velocity = self._velocity + beta * residual / max(dt_ms, _MIN_DT_MS)
            self._moving = True
        self._held = False
        self._updated_ms = self._seen_ms = t_ms
        return self._result(held=False)

    def _plausible(self, candidate: FaceCandidate, predicted: np.ndarray) -> bool:
        s = self.settings
        size_px = float(predicted[3])
        jump_px = float(np.hypot(candidate.cx_px - predicted[0], candidate.cy_px - predicted[1]))
        ratio = candidate.h_px / size_px if size_px > 0 else np.inf
        return jump_px <= s.max_jump_faces * size_px and (
            1.0 / s.max_scale_change <= ratio <= s.max_scale_change
        )

    def _result(self, *, held: bool) -> TrackedFace:
        assert self._state is not None
        box = _box(self._state)
        return TrackedFace(box.x_px, box.y_px, box.w_px, box.h_px, held, self._seen_ms)


def _vector(face: FaceCandidate) -> np.ndarray:
    return np.array([face.cx_px, face.cy_px, face.w_px, face.h_px], dtype=float)


def _box(state: np.ndarray) -> FaceCandidate:
    cx, cy, w, h = (float(v) for v in state)
    return FaceCandidate(cx - w / 2.0, cy - h / 2.0, w, h)
