"""Drawing the body regions over a frame, as in the paper's Figs. 17–18.

The face box is yellow, the numbered torso boxes red with their two-digit id in a corner; an
optional touch point is marked with a white ring; the touched box (if any) is tinted, drawn
thicker and shows its number large across its middle, drawn last so nothing hides it. Line widths
and text scale with the image, so the same call serves a 320 px thumbnail and a full-screen
frame. The input image is never modified; a copy is returned.
"""

from __future__ import annotations

import cv2
import numpy as np

from hapticchat.body.layout import BodyLayout, Box

__all__ = ["FACE_COLOUR_BGR", "TORSO_COLOUR_BGR", "TOUCH_COLOUR_BGR", "draw_overlay"]

FACE_COLOUR_BGR = (0, 255, 255)
TORSO_COLOUR_BGR = (0, 0, 255)
TOUCH_COLOUR_BGR = (255, 255, 255)
_FONT = cv2.FONT_HERSHEY_SIMPLEX


def draw_overlay(image_bgr: np.ndarray, layout: BodyLayout | None, touched: int | None = None,
                 *, point: tuple[float, float] | None = None,
                 show_numbers: bool = True) -> np.ndarray:
    """A copy of `image_bgr` with the layout drawn; `touched` is a box id, `point` frame coords."""
    out = image_bgr.copy() if image_bgr.ndim == 3 else cv2.cvtColor(image_bgr, cv2.COLOR_GRAY2BGR)
    if layout is None:
        return out
    height_px, width_px = out.shape[:2]
    unit = max(1.0, min(width_px, height_px) / 480.0)
    thin = max(1, round(2 * unit))
    for box in layout.all_boxes:
        colour = FACE_COLOUR_BGR if box.id == 0 else TORSO_COLOUR_BGR
        x0, y0, x1, y1 = _corners(box, width_px, height_px)
        cv2.rectangle(out, (x0, y0), (x1, y1), colour, thin, cv2.LINE_AA)
        if show_numbers and box.id != touched:
            scale = 0.45 * unit
            (_, th), _ = cv2.getTextSize(box.number, _FONT, scale, thin)
            cv2.putText(out, box.number, (x0 + 3 * thin, y0 + th + 3 * thin), _FONT, scale,
                        colour, max(1, thin // 2 + 1), cv2.LINE_AA)
    if point is not None:
        px, py = round(point[0] * width_px), round(point[1] * height_px)
        cv2.circle(out, (px, py), 4 * thin, TOUCH_COLOUR_BGR, thin, cv2.LINE_AA)
        cv2.circle(out, (px, py), thin, TOUCH_COLOUR_BGR, -1, cv2.LINE_AA)
    # Last, so the touch mark never hides the number.
    if touched is not None and 0 <= touched < len(layout.all_boxes):
        _draw_touched(out, layout.box(touched), width_px, height_px, thin)
    return out


def _draw_touched(out: np.ndarray, box: Box, width_px: int, height_px: int, thin: int) -> None:
    colour = FACE_COLOUR_BGR if box.id == 0 else TORSO_COLOUR_BGR
    x0, y0, x1, y1 = _corners(box, width_px, height_px)
    # A light wash makes the touched box readable on any clothing.
    tint = out.copy()
    cv2.rectangle(tint, (x0, y0), (x1, y1), colour, -1)
    cv2.addWeighted(tint, 0.25, out, 0.75, 0.0, dst=out)
    cv2.rectangle(out, (x0, y0), (x1, y1), colour, 2 * thin, cv2.LINE_AA)
    # The number fills about 80 % of the box width, as "08" in Fig. 18.
    weight = 2 * thin
    (tw, th), _ = cv2.getTextSize(box.number, _FONT, 1.0, weight)
    scale = max(0.4, 0.8 * (x1 - x0) / max(tw, 1))
    (tw, th), _ = cv2.getTextSize(box.number, _FONT, scale, weight)
    origin = ((x0 + x1 - tw) // 2, (y0 + y1 + th) // 2)
    cv2.putText(out, box.number, origin, _FONT, scale, (0, 0, 0), weight + 2 * thin, cv2.LINE_AA)
    cv2.putText(out, box.number, origin, _FONT, scale, colour, weight, cv2.LINE_AA)


def _corners(box: Box, width_px: int, height_px: int) -> tuple[int, int, int, int]:
    return (round(box.x * width_px), round(box.y * height_px),
            round((box.x + box.w) * width_px) - 1, round((box.y + box.h) * height_px) - 1)
