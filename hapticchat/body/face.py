"""Haar face detection on the remote video frame (the paper's §4.3.1, OpenCV's frontal cascade).

`FaceDetector` owns the cascade and two searches. `detect` scans the whole frame, downscaled to
`detect_width_px` and histogram-equalised, and is what finds a face in the first place;
`detect_near` scans only a margin around a face already tracked, rescaled so the face is
`roi_face_px` tall and limited to sizes within `max_scale_change` of it, which costs a fraction of
the full search. Both return `FaceCandidate`s in pixels of the full frame, the plausible ones only
(at least `min_support` of the strongest detection's neighbour count, which drops the weak false
positives the cascade finds on clothing and backgrounds), largest first. No state besides the
cascade.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from hapticchat.errors import BodyError
from hapticchat.settings import BodySettings

__all__ = ["FaceCandidate", "FaceDetector", "default_cascade_path"]

# The cascade was trained on 24 x 24 windows: nothing smaller can be found.
_CASCADE_WINDOW_PX = 24


def default_cascade_path() -> Path:
    """OpenCV's frontal-face cascade shipped with opencv-python(-headless) 4.x."""
    folder: str = cv2.data.haarcascades  # type: ignore[attr-defined]
    return Path(folder) / "haarcascade_frontalface_default.xml"


@dataclass(frozen=True)
class FaceCandidate:
    """One detected face box in pixels of the full frame, with the cascade's neighbour count."""

    x_px: float
    y_px: float
    w_px: float
    h_px: float
    neighbours: int = 0

    @property
    def cx_px(self) -> float:
        return self.x_px + self.w_px / 2.0

    @property
    def cy_px(self) -> float:
        return self.y_px + self.h_px / 2.0


def _grey(image: np.ndarray) -> np.ndarray:
    if image.ndim == 2:
        return image
    if image.ndim == 3 and image.shape[2] == 3:
        return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    if image.ndim == 3 and image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
    raise BodyError(f"face detection needs a BGR or grey image, got shape {image.shape}")


class FaceDetector:
    """The Haar cascade and the full-frame and around-a-face searches."""

    def __init__(self, settings: BodySettings, *, cascade_path: str | Path | None = None) -> None:
        path = Path(cascade_path) if cascade_path is not None else default_cascade_path()
        if not path.is_file():
            raise BodyError(
                f"face cascade not found: {path} (reinstall opencv-python-headless<5, "
                "which ships the Haar cascade files)"
            )
        try:
            self._cascade = cv2.CascadeClassifier(str(path))
            empty = self._cascade.empty()
        except (cv2.error, SystemError) as exc:  # a malformed XML surfaces as either
            raise BodyError(f"face cascade cannot be loaded: {path} (not an OpenCV cascade "
                            "file)") from exc
        if empty:
            raise BodyError(f"face cascade cannot be loaded: {path} (not an OpenCV cascade file)")
        self.settings = settings

    def detect(self, image: np.ndarray) -> tuple[FaceCandidate, ...]:
        """Plausible faces anywhere in the frame, largest first."""
        s = self.settings
        height_px, width_px = image.shape[:2]
        if height_px == 0 or width_px == 0:
            return ()
        scale = min(1.0, s.detect_width_px / width_px)
        # Grey first: resizing one channel costs a third of resizing three.
        grey = _grey(image)
        if scale < 1.0:
            size = (max(1, round(width_px * scale)), max(1, round(height_px * scale)))
            grey = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
        grey = cv2.equalizeHist(grey)
        min_px = max(_CASCADE_WINDOW_PX, s.min_face_px)
        return self._search(grey, s.scale_factor, min_px, 0, scale, 0.0, 0.0)

    def detect_near(self, image: np.ndarray, prior: FaceCandidate) -> tuple[FaceCandidate, ...]:
        """Faces of about `prior`'s size within `roi_margin_faces` of it; largest first."""
        s = self.settings
        height_px, width_px = image.shape[:2]
        margin = s.roi_margin_faces * prior.h_px
        x0 = max(0, int(np.floor(prior.x_px - margin)))
        y0 = max(0, int(np.floor(prior.y_px - margin)))
        x1 = min(width_px, int(np.ceil(prior.x_px + prior.w_px + margin)))
        y1 = min(height_px, int(np.ceil(prior.y_px + prior.h_px + margin)))
        if x1 - x0 < _CASCADE_WINDOW_PX or y1 - y0 < _CASCADE_WINDOW_PX or prior.h_px <= 0:
            return ()
        # Never upsample: a face smaller than roi_face_px is searched at its own resolution.
        scale = min(1.0, s.roi_face_px / prior.h_px)
        crop = _grey(image[y0:y1, x0:x1])
        if scale < 1.0:
            size = (max(1, round((x1 - x0) * scale)), max(1, round((y1 - y0) * scale)))
            crop = cv2.resize(crop, size, interpolation=cv2.INTER_AREA)
        grey = cv2.equalizeHist(crop)
        face_px = prior.h_px * scale
        min_px = max(_CASCADE_WINDOW_PX, int(np.floor(face_px / s.max_scale_change)))
        max_px = max(min_px, int(np.ceil(face_px * s.max_scale_change)))
        return self._search(grey, s.roi_scale_factor, min_px, max_px, scale, x0, y0)

    def _search(self, grey: np.ndarray, scale_factor: float, min_px: int, max_px: int,
                scale: float, x0: float, y0: float) -> tuple[FaceCandidate, ...]:
        if grey.shape[0] < min_px or grey.shape[1] < min_px:
            return ()
        rects, counts = self._cascade.detectMultiScale2(
            grey, scaleFactor=scale_factor, minNeighbors=self.settings.min_neighbors,
            minSize=(min_px, min_px), maxSize=(max_px, max_px),
        )
        if len(rects) == 0:
            return ()
        best = max(int(n) for n in counts)
        faces = [
            FaceCandidate(x0 + x / scale, y0 + y / scale, w / scale, h / scale, int(n))
            for (x, y, w, h), n in zip(np.asarray(rects).tolist(), np.ravel(counts), strict=True)
            if int(n) >= self.settings.min_support * best
        ]
        faces.sort(key=lambda f: f.h_px, reverse=True)
        return tuple(faces)
