"""What the UI shows and what it reports: frames with their layout, touches, status.

The app hands the UI `ViewFrame`s (a BGR image, its time, its index and the body layout computed
on that very frame) through a `LatestFrame` slot, which keeps only the newest: a slow page skips
frames instead of queueing them. Touches, from the page's mouse or touch screen or from the
webcam tracker, come back as `ScreenTouch` events in view pixels and frame coordinates, with the
box hit on the body layout of the frame that was on screen. `overlay_of` turns a layout into
the overlay the page draws; `hit_box` asks the layout which box a frame point is in.
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from hapticchat.body.layout import BodyLayout, Hit
from hapticchat.ui.letterbox import FramePoint

__all__ = [
    "LatestFrame",
    "Overlay",
    "OverlayBox",
    "Phase",
    "ScreenTouch",
    "Status",
    "TouchSink",
    "TouchSource",
    "ViewFrame",
    "hit_box",
    "overlay_of",
]

Phase = Literal["down", "move", "up"]
TouchSource = Literal["mouse", "touch", "camera", "script"]


@dataclass(frozen=True)
class ViewFrame:
    """One remote frame to display, with the body layout found on it (or None)."""

    image: np.ndarray
    t_ms: float
    index: int
    layout: BodyLayout | None = None


@dataclass(frozen=True)
class OverlayBox:
    """One region as the page draws it: normalised frame coordinates, id 0 = face."""

    id: int
    x: float
    y: float
    w: float
    h: float
    label: str


@dataclass(frozen=True)
class Overlay:
    boxes: tuple[OverlayBox, ...]
    #: The face was not found on this frame and the layout is held from an earlier one.
    held: bool = False

    def to_json(self) -> list[dict[str, float | int | str]]:
        return [{"id": b.id, "x": b.x, "y": b.y, "w": b.w, "h": b.h, "label": b.label}
                for b in self.boxes]


@dataclass(frozen=True)
class ScreenTouch:
    """A touch event in the view: pixels, frame coordinates and the box under it.

    `frame` is None when no frame was on screen; `box` is None outside every region (or on the
    letterbox bars). `frame_index` names the frame whose layout was hit.
    """

    phase: Phase
    x_px: float
    y_px: float
    view_w_px: float
    view_h_px: float
    t_ms: float
    source: TouchSource
    frame: FramePoint | None = None
    box: int | None = None
    frame_index: int | None = None
    layout: BodyLayout | None = field(default=None, compare=False, repr=False)
    hit: Hit | None = field(default=None, compare=False)


TouchSink = Callable[[ScreenTouch], None]


@dataclass(frozen=True)
class Status:
    """The status bar's fields the app sets; fps and latency the UI measures itself."""

    call: str = "idle"
    peer: str = ""
    jacket: str = ""
    muted: bool = False
    warning: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"call": self.call, "peer": self.peer, "jacket": self.jacket,
                "muted": self.muted, "warning": self.warning}


def overlay_of(layout: BodyLayout | None) -> Overlay | None:
    """The face and torso boxes of a body layout as the page draws them."""
    if layout is None:
        return None
    return Overlay(tuple(OverlayBox(b.id, b.x, b.y, b.w, b.h, b.label)
                         for b in layout.all_boxes), held=layout.held)


def hit_box(layout: BodyLayout | None, fx: float, fy: float) -> Hit | None:
    """The layout's hit (box id, position in the box) at a frame point, or None."""
    return None if layout is None else layout.hit(fx, fy)


class LatestFrame:
    """A one-frame mailbox: `put` overwrites, readers wait for a frame newer than theirs.

    Frames get a sequence number on `put` (the page acknowledges by it). The last few are kept,
    not queued for display, so a touch is hit-tested against the layout of the frame the user
    saw even if a newer one arrived meanwhile.
    """

    def __init__(self, *, keep: int = 8) -> None:
        self._recent: deque[tuple[int, ViewFrame]] = deque(maxlen=keep)
        self._seq = 0
        self._changed = asyncio.Event()

    @property
    def latest(self) -> tuple[int, ViewFrame] | None:
        return self._recent[-1] if self._recent else None

    def put(self, frame: ViewFrame) -> int:
        """Publish a frame (on the event loop's thread); returns its sequence number."""
        self._seq += 1
        self._recent.append((self._seq, frame))
        changed, self._changed = self._changed, asyncio.Event()
        changed.set()
        return self._seq

    def find(self, seq: int) -> ViewFrame | None:
        for number, frame in reversed(self._recent):
            if number == seq:
                return frame
        return None

    async def newer_than(self, seq: int) -> tuple[int, ViewFrame]:
        """The newest frame put after `seq`, waiting for one if there is none yet."""
        while True:
            latest = self.latest
            if latest is not None and latest[0] > seq:
                return latest
            await self._changed.wait()
