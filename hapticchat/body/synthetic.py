"""Synthetic remote-video clips with a known face position, for tests and `hapticchat bench body`.

`moving_photo_clip` pastes a photograph (e.g. a frontal portrait) onto a plain wall-like
background, scaled and translated along a smooth path from one pose to another, so the truth of
every frame is the photo's face box mapped by that frame's similarity transform
(`ClipFrame.map_box`). Frames listed in `hidden` show the background only: the person has stepped
out of view. Pure numpy/cv2; the caller supplies the photograph.
"""

from __future__ import annotations

from collections.abc import Container
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["BoxPx", "ClipFrame", "Pose", "moving_photo_clip"]

BoxPx = tuple[float, float, float, float]


@dataclass(frozen=True)
class Pose:
    """Photo scale and where the photo's centre lands in the frame (pixels)."""

    scale: float
    cx_px: float
    cy_px: float


@dataclass(frozen=True)
class ClipFrame:
    """One synthetic frame and the transform that placed the photo in it."""

    image: np.ndarray
    t_ms: float
    index: int
    scale: float
    offset_px: tuple[float, float]
    hidden: bool

    def map_box(self, box_px: BoxPx) -> BoxPx:
        """A box `x, y, w, h` in photo pixels, in pixels of this frame."""
        x, y, w, h = box_px
        return (self.offset_px[0] + self.scale * x, self.offset_px[1] + self.scale * y,
                self.scale * w, self.scale * h)


def _background(width_px: int, height_px: int) -> np.ndarray:
    # A softly lit wall: a vertical gradient, like the room behind a person in a call.
    ramp = np.linspace(150.0, 95.0, height_px, dtype=np.float32)[:, None, None]
    tone = np.array([0.92, 1.0, 1.05], dtype=np.float32)[None, None, :]
    wall = np.broadcast_to(ramp * tone, (height_px, width_px, 3))
    return np.clip(wall, 0, 255).astype(np.uint8)


def moving_photo_clip(photo_bgr: np.ndarray, *, start: Pose, end: Pose, frames: int,
                      size_px: tuple[int, int] = (640, 480), interval_ms: float = 1000.0 / 30.0,
                      hidden: Container[int] = ()) -> list[ClipFrame]:
    """`frames` frames moving the photo from `start` to `end` with smooth (cosine) easing."""
    width_px, height_px = size_px
    wall = _background(width_px, height_px)
    photo_h, photo_w = photo_bgr.shape[:2]
    clip: list[ClipFrame] = []
    for index in range(frames):
        t = 0.0 if frames == 1 else index / (frames - 1)
        ease = (1.0 - np.cos(np.pi * t)) / 2.0
        scale = start.scale + (end.scale - start.scale) * ease
        cx = start.cx_px + (end.cx_px - start.cx_px) * ease
        cy = start.cy_px + (end.cy_px - start.cy_px) * ease
        # Photo pixel centres: (photo_w - 1) / 2 maps to cx (OpenCV's integer-centre convention).
        offset = (cx - scale * (photo_w - 1) / 2.0, cy - scale * (photo_h - 1) / 2.0)
        image = wall.copy()
        is_hidden = index in hidden
        if not is_hidden:
            matrix = np.array([[scale, 0.0, offset[0]], [0.0, scale, offset[1]]])
            cv2.warpAffine(photo_bgr, matrix, (width_px, height_px), dst=image,
                           flags=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_TRANSPARENT)
        clip.append(ClipFrame(image, index * interval_ms, index, scale, offset, is_hidden))
    return clip
