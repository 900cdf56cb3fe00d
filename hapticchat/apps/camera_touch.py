"""Webcam touches into the UI: a thread reads the touch camera, locates the finger, and feeds
down/move/up events to the event loop.

`CameraTouches` owns the loop of reading frames from a `FrameSource` (blocking, so it runs in a
thread), calling a locator (either tracker: image, t_ms, what the screen displayed -> a touch
with `x_px`, `y_px` in screen pixels, or None), turning the per-frame results into
`TouchEvent`s with the `TouchStateMachine`, and handing each event to a sink on the asyncio
loop. What the screen displayed comes from an optional provider asked once per camera frame:
`ViewOnScreen` gives the call view's latest remote frame letterboxed as the page draws it (the
best tracker then finds fingers by their silhouette against it). `ui_touch_sink` makes the sink
feed `UIServer.submit_touch`, so webcam touches take the same path as the page's mouse (the
physical screen is the view: the page is full-screen on it).
"""

from __future__ import annotations

import asyncio
import logging
import threading
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from hapticchat import clock
from hapticchat.settings import ScreenSettings
from hapticchat.sources import CapturedFrame, FrameSource
from hapticchat.touch.border_watch import BorderWatch
from hapticchat.touch.events import TouchEvent, TouchSample, TouchStateMachine
from hapticchat.ui.letterbox import letterboxed
from hapticchat.ui.server import UIServer
from hapticchat.ui.view import LatestFrame

__all__ = ["CameraTouches", "Displayed", "Locator", "ViewOnScreen", "border_warning",
           "ui_touch_sink"]

_log = logging.getLogger(__name__)


class Locator(Protocol):
    def process(self, image: np.ndarray, t_ms: float,
                displayed: np.ndarray | None = None) -> Any | None:
        """A touch with `x_px`, `y_px` (screen pixels), or None."""
        ...


EventSink = Callable[[TouchEvent], None]
FrameHook = Callable[[CapturedFrame], None]
Displayed = Callable[[], np.ndarray | None]   # what the screen shows now, if known


class ViewOnScreen:
    """What a full-screen view shows: its latest frame letterboxed onto the screen.

    The page draws the remote video exactly so (`hapticchat.ui.letterbox.fit`); its overlay
    outlines, the touched box's number and the status bar are not in this image. The same array
    is returned until a new frame is put, so the best tracker prepares each frame once. Called
    on the camera thread; `LatestFrame.latest` is a single read of a deque's last item."""

    def __init__(self, frames: LatestFrame, screen: ScreenSettings) -> None:
        self._frames = frames
        self._screen = screen
        self._seq = -1
        self._image: np.ndarray | None = None

    def __call__(self) -> np.ndarray | None:
        latest = self._frames.latest
        if latest is None:
            return None
        seq, frame = latest
        if seq != self._seq:
            self._image = letterboxed(frame.image, self._screen)
            self._seq = seq
        return self._image


def ui_touch_sink(server: UIServer, screen: ScreenSettings) -> EventSink:
    """Feed the first finger's events into the UI as camera touches on the full screen.

    A second finger (the tracker may see two) is ignored until the first lifts: the UI has one
    pointer, like a mouse.
    """
    primary: list[int] = []

    def sink(event: TouchEvent) -> None:
        if event.phase == "down" and not primary:
            primary.append(event.touch_id)
        if not primary or event.touch_id != primary[0]:
            return
        if event.phase == "up":
            primary.clear()
        server.submit_touch(event.phase, event.x_px, event.y_px, screen.width_px,
                            screen.height_px, source="camera")
    return sink


MOVED_WARNING = "The touch camera moved since calibration: touches may land wrong."


def border_warning(server: UIServer, border_v_px: float, *,
                   every_n_frames: int = 5) -> FrameHook:
    """A frame hook that watches the border and shows (or clears) the call view's warning.

    Runs on the camera thread; the status change is handed to the event loop.
    """
    watch = BorderWatch(border_v_px)
    loop = asyncio.get_running_loop()
    shown = [False]

    def hook(frame: CapturedFrame) -> None:
        if frame.index % every_n_frames:
            return
        watch.update(frame.image)
        if watch.moved != shown[0]:
            shown[0] = watch.moved
            text = f"{MOVED_WARNING} (border {watch.shift_px:+.0f} px)" if watch.moved else ""
            loop.call_soon_threadsafe(lambda: server.set_status(warning=text))
    return hook


class CameraTouches:
    """Runs `source` -> `locator` -> `TouchStateMachine` in a thread; events go to `sink`."""

    def __init__(self, source: FrameSource, locator: Locator, sink: EventSink, *,
                 machine: TouchStateMachine | None = None,
                 on_frame: FrameHook | None = None, displayed: Displayed | None = None) -> None:
        self._source = source
        self._locator = locator
        self._displayed = displayed
        self._sink = sink
        self._machine = machine or TouchStateMachine()
        self._on_frame = on_frame
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self.frames = 0
        self.error: BaseException | None = None

    def start(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._thread = threading.Thread(target=self._run, name="touch-camera", daemon=True)
        self._thread.start()

    async def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            await asyncio.to_thread(self._thread.join, 5.0)
        self._source.close()

    def _emit(self, events: list[TouchEvent]) -> None:
        loop = self._loop
        if loop is None or loop.is_closed():
            return
        for event in events:
            loop.call_soon_threadsafe(self._sink, event)

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                frame = self._source.read()
                if frame is None:
                    break
                self.frames += 1
                if self._on_frame is not None:
                    self._on_frame(frame)
                shown = None if self._displayed is None else self._displayed()
                touch = self._locator.process(frame.image, frame.t_ms, shown)
                samples = [] if touch is None else [TouchSample(touch.x_px, touch.y_px)]
                self._emit(self._machine.update(samples, frame.t_ms))
        except Exception as exc:  # reported by the app; the thread must not die silently
            self.error = exc
            _log.error("touch camera stopped: %s", exc)
        finally:
            self._emit(self._machine.reset(clock.now_ms()))
