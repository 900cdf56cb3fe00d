"""The drawing app's model (the paper's §4.3.2): buttons, smoothed strokes, the PNG.

Everything is in normalised view coordinates (`x`, `y` in [0, 1] of the screen), so a touch from
the webcam tracker (screen pixels) and a touch from the page's mouse (CSS pixels of whatever
window size) land on the same drawing. A touch that goes down on a button presses it; otherwise,
while drawing is started, a touch draws a stroke. Points are smoothed causally (an exponential
moving average, so a point once sent to the page never changes) and points closer than
`min_step` are skipped. The buttons sit along the bottom of the screen because the touch camera
on the top bezel sees the lower part of the screen best (docs/geometry.md, "Visible region").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

__all__ = ["BOARD_BGR", "BUTTONS", "INK_BGR", "Button", "Drawing", "Stroke"]


@dataclass(frozen=True)
class Button:
    name: str
    label: str
    x: float
    y: float
    w: float
    h: float

    def contains(self, x: float, y: float) -> bool:
        return self.x <= x <= self.x + self.w and self.y <= y <= self.y + self.h

    def to_json(self) -> dict[str, object]:
        return {"name": self.name, "label": self.label, "x": self.x, "y": self.y,
                "w": self.w, "h": self.h}


#: The page's colours (static/draw.js): a dark board, so the paper's tracker sees the finger.
BOARD_BGR = (23, 19, 16)
INK_BGR = (255, 216, 143)

BUTTONS: tuple[Button, ...] = (
    Button("start", "Start", 0.20, 0.80, 0.13, 0.09),
    Button("stop", "Stop", 0.35, 0.80, 0.13, 0.09),
    Button("clear", "Clear", 0.52, 0.80, 0.13, 0.09),
    Button("save", "Save PNG", 0.67, 0.80, 0.13, 0.09),
)


@dataclass
class Stroke:
    points: list[tuple[float, float]] = field(default_factory=list)


class Drawing:
    """Strokes plus the started/stopped state; `touch` returns what changed for the page."""

    def __init__(self, *, smoothing: float = 0.5, min_step: float = 0.002,
                 buttons: tuple[Button, ...] = BUTTONS) -> None:
        if not 0.0 <= smoothing < 1.0:
            raise ValueError("smoothing must be in [0, 1)")
        self.smoothing = smoothing
        self.min_step = min_step
        self.buttons = buttons
        self.drawing = False
        self.strokes: list[Stroke] = []
        self._pen: Stroke | None = None
        self._smoothed: tuple[float, float] = (0.0, 0.0)

    def button_at(self, x: float, y: float) -> Button | None:
        return next((b for b in self.buttons if b.contains(x, y)), None)

    def press(self, name: str) -> None:
        if name == "start":
            self.drawing = True
        elif name == "stop":
            self.drawing = False
            self._pen = None
        elif name == "clear":
            self.strokes.clear()
            self._pen = None

    def touch(self, phase: str, x: float, y: float) -> tuple[str, int, tuple[float, float]] | None:
        """Apply one touch; returns ("start"|"point", stroke index, point) when ink was added.

        A button press is reported by `button_at` beforehand; the caller calls `press`.
        """
        if phase == "up":
            self._pen = None
            return None
        if phase == "down":
            if not self.drawing or self.button_at(x, y) is not None:
                return None
            self._pen = Stroke([(x, y)])
            self.strokes.append(self._pen)
            self._smoothed = (x, y)
            return ("start", len(self.strokes) - 1, (x, y))
        if self._pen is None:
            return None
        a = self.smoothing
        sx = a * self._smoothed[0] + (1.0 - a) * x
        sy = a * self._smoothed[1] + (1.0 - a) * y
        self._smoothed = (sx, sy)
        last = self._pen.points[-1]
        if abs(sx - last[0]) < self.min_step and abs(sy - last[1]) < self.min_step:
            return None
        self._pen.points.append((sx, sy))
        return ("point", len(self.strokes) - 1, (sx, sy))

    def to_json(self) -> dict[str, object]:
        return {"drawing": self.drawing, "buttons": [b.to_json() for b in self.buttons],
                "strokes": [[list(p) for p in s.points] for s in self.strokes]}

    def render(self, width_px: int, height_px: int, *, line_px: int = 4) -> np.ndarray:
        """The strokes as the page shows them, as a BGR image (the saved PNG)."""
        image = np.full((height_px, width_px, 3), BOARD_BGR, np.uint8)
        scale = np.array([width_px, height_px], np.float64)
        for stroke in self.strokes:
            points = np.round(np.array(stroke.points) * scale * 16).astype(np.int32)
            if len(points) == 1:
                centre = (int(points[0][0]), int(points[0][1]))
                cv2.circle(image, centre, line_px * 8, INK_BGR, -1, cv2.LINE_AA, 4)
            else:
                cv2.polylines(image, [points.reshape(-1, 1, 2)], False, INK_BGR, line_px,
                              cv2.LINE_AA, 4)
        return image
