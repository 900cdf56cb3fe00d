"""The letterbox: where a video frame sits on the screen, and screen px <-> frame coordinates.

The remote frame is scaled to fit the view (the full-screen page, or the physical screen when
touches come from the webcam) keeping its aspect ratio, and centred; the bars left over are not
part of the person. Touches arrive in view pixels (`x_px` right, `y_px` down from the view's
top-left) and body regions live in normalised frame coordinates (`fx`, `fy` in [0, 1]), so this
one small module converts between them. `static/letterbox.js` mirrors it line for line (the page
draws the overlay with it) and a browser test checks that the two agree. `letterboxed` draws a
frame onto the screen the same way: what the screen shows, for the best tracker and the demo.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.errors import UIError
from hapticchat.settings import ScreenSettings

__all__ = ["FramePoint", "Letterbox", "fit", "letterboxed"]


@dataclass(frozen=True)
class FramePoint:
    """A view point in normalised frame coordinates; `inside` is False on the letterbox bars."""

    fx: float
    fy: float
    inside: bool


@dataclass(frozen=True)
class Letterbox:
    """The displayed frame's rectangle inside the view, in view pixels."""

    view_w_px: float
    view_h_px: float
    left_px: float
    top_px: float
    width_px: float
    height_px: float

    def to_frame(self, x_px: float, y_px: float) -> FramePoint:
        fx = (x_px - self.left_px) / self.width_px
        fy = (y_px - self.top_px) / self.height_px
        return FramePoint(fx, fy, 0.0 <= fx <= 1.0 and 0.0 <= fy <= 1.0)

    def to_view(self, fx: float, fy: float) -> tuple[float, float]:
        return self.left_px + fx * self.width_px, self.top_px + fy * self.height_px


def fit(view_w_px: float, view_h_px: float, frame_w_px: float, frame_h_px: float) -> Letterbox:
    """The largest centred rectangle of the frame's aspect ratio that fits the view."""
    if min(view_w_px, view_h_px, frame_w_px, frame_h_px) <= 0:
        raise UIError(
            f"letterbox: sizes must be positive (view {view_w_px}x{view_h_px}, "
            f"frame {frame_w_px}x{frame_h_px})"
        )
    scale = min(view_w_px / frame_w_px, view_h_px / frame_h_px)
    width_px = frame_w_px * scale
    height_px = frame_h_px * scale
    return Letterbox(
        view_w_px, view_h_px,
        (view_w_px - width_px) / 2.0, (view_h_px - height_px) / 2.0,
        width_px, height_px,
    )


def letterboxed(frame: np.ndarray, screen: ScreenSettings) -> np.ndarray:
    """The whole screen showing `frame` full-screen with black bars (as the call's page does)."""
    h, w = frame.shape[:2]
    box = fit(screen.width_px, screen.height_px, w, h)
    x0, y0 = round(box.left_px), round(box.top_px)
    x1, y1 = round(box.left_px + box.width_px), round(box.top_px + box.height_px)
    out = np.zeros((screen.height_px, screen.width_px, 3), np.uint8)
    out[y0:y1, x0:x1] = cv2.resize(frame, (x1 - x0, y1 - y0), interpolation=cv2.INTER_LINEAR)
    return out
