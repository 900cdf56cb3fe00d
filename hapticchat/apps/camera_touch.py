"""Webcam touches into the UI: a thread reads the touch camera, locates the finger, and feeds
down/move/up events to the event loop.

`CameraTouches` owns the loop of reading frames from a `FrameSource` (blocking, so it runs in a
thread), calling a locator (the `TouchTracker`: image, t_ms -> a touch with `x_px`, `y_px` in
screen pixels, or None), turning the per-frame results into `TouchEvent`s with the
`TouchStateMachine`, and handing each event to a sink on the asyncio loop. `ui_touch_sink`
makes that sink feed `UIServer.submit_touch`, so webcam touches take the same path as the
page's mouse (the physical screen is the view: the page is full-screen on it).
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
from hapticchat.ui.server import UIServer

__all__ = ["CameraTouches", "Locator", "border_warning", "ui_touch_sink"]

_log = logging.getLogger(__name__)


class Locator(Protocol):
    def process(self, image: np.ndarray, t_ms: float) -> Any | None:
        """A touch with `x_px`, `y_px` (screen pixels), or None."""
        ...


EventSink = Callable[[TouchEvent], None]
FrameHook = Callable[[CapturedFrame], None]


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
                 on_frame: FrameHook | None = None) -> None:
        self._source = source
        self._locator = locator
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
                touch = self._locator.process(frame.image, frame.t_ms)
                samples = [] if touch is None else [TouchSample(touch.x_px, touch.y_px)]
                self._emit(self._machine.update(samples, frame.t_ms))
        except Exception as exc:  # reported by the app; the thread must not die silently
            self.error = exc
            _log.error("touch camera stopped: %s", exc)
        finally:
            self._emit(self._machine.reset(clock.now_ms()))
