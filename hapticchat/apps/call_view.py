"""The call view as one object for `hapticchat call --ui` (and any app that shows a call).

`CallView` owns the UI server, runs `BodyRegions` on the remote frames in a worker thread and
puts each frame into the UI together with the layout found on that very frame, so the overlay
always matches the picture (body detection takes ~5-15 ms; a frame that arrives while the worker
is busy replaces the pending one, so frames are dropped, never queued). Touches from the page (or
from the webcam through `ui_touch_sink(view.server, screen)`) arrive in `view.touches`, an
asyncio queue of `ScreenTouch` with the box already hit-tested; page controls (mute, consent,
recalibrate) arrive in `view.controls`.
"""

from __future__ import annotations

import asyncio
import logging
import threading

import numpy as np

from hapticchat.body import BodyRegions
from hapticchat.settings import BodySettings, UISettings
from hapticchat.ui.server import ControlEvent, UIServer
from hapticchat.ui.view import LatestFrame, ScreenTouch, ViewFrame

__all__ = ["CallView"]

_log = logging.getLogger(__name__)


class CallView:
    """UI server + body regions on the remote video + touch and control queues."""

    def __init__(self, ui: UISettings, body: BodySettings | None = None) -> None:
        self.frames = LatestFrame()
        self.touches: asyncio.Queue[ScreenTouch] = asyncio.Queue()
        self.controls: asyncio.Queue[ControlEvent] = asyncio.Queue()
        self.server = UIServer(ui, frames=self.frames, on_touch=self.touches.put_nowait,
                               on_control=self.controls.put_nowait)
        self.regions = BodyRegions(body)
        self._pending: tuple[np.ndarray, float, int] | None = None
        self._wake = threading.Condition()
        self._stop = False
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._index = 0
        self.frames_in = 0
        self.frames_shown = 0

    async def start(self) -> str:
        self._loop = asyncio.get_running_loop()
        self._thread = threading.Thread(target=self._work, name="body-regions", daemon=True)
        self._thread.start()
        return await self.server.start()

    async def stop(self) -> None:
        with self._wake:
            self._stop = True
            self._wake.notify()
        if self._thread is not None:
            await asyncio.to_thread(self._thread.join, 5.0)
        await self.server.stop()

    def submit(self, image_bgr: np.ndarray, t_ms: float) -> None:
        """A decoded remote frame (BGR) taken at `t_ms` (`hapticchat.clock` time)."""
        with self._wake:
            self._index += 1
            self.frames_in += 1
            self._pending = (image_bgr, t_ms, self._index)
            self._wake.notify()

    def _work(self) -> None:
        while True:
            with self._wake:
                while self._pending is None and not self._stop:
                    self._wake.wait()
                if self._stop:
                    return
                assert self._pending is not None
                image, t_ms, index = self._pending
                self._pending = None
            try:
                layout = self.regions.process(image, t_ms)
            except Exception as exc:  # a bad frame must not end the view
                _log.warning("body regions failed on frame %d: %s", index, exc)
                layout = None
            loop = self._loop
            if loop is not None and not loop.is_closed():
                loop.call_soon_threadsafe(self._show, ViewFrame(image, t_ms, index, layout))

    def _show(self, frame: ViewFrame) -> None:
        self.frames_shown += 1
        self.frames.put(frame)
