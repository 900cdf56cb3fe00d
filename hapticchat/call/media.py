"""Video in and out of a call: a paced local track from a `FrameSource`, and the remote drain.

`LocalVideo` reads its `FrameSource` off the event loop at the configured rate, scales each
frame to the call size (640×480 by default) and keeps only the newest; every call gets a fresh
`SourceVideoTrack` over it, so the camera stays open across calls. `RemoteVideo` always drains
the remote track (an undrained aiortc track queues frames without bound) and keeps only the
latest decoded frame, converting it to BGR lazily when someone asks; it also counts frames for
the fps figures the demo and bench report.
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import fractions
import logging

import av
import cv2
import numpy as np
from aiortc.mediastreams import MediaStreamError, MediaStreamTrack

from hapticchat import clock
from hapticchat.sources import FrameSource

__all__ = ["LocalVideo", "RemoteVideo", "SourceVideoTrack"]

log = logging.getLogger(__name__)

_CLOCK_RATE = 90_000
_TIME_BASE = fractions.Fraction(1, _CLOCK_RATE)


class LocalVideo:
    """The newest frame of a `FrameSource`, scaled to `width_px`×`height_px`, read at `fps`."""

    def __init__(self, source: FrameSource, *, width_px: int = 640, height_px: int = 480,
                 fps: int = 30) -> None:
        self.source = source
        self.width_px = width_px
        self.height_px = height_px
        self.fps = fps
        self._latest = np.zeros((height_px, width_px, 3), np.uint8)
        self._task: asyncio.Task[None] | None = None
        self.frames_read = 0

    def start(self) -> None:
        if self._task is None:
            self._task = asyncio.create_task(self._read_loop(), name="local-video")

    async def _read_loop(self) -> None:
        interval_s = 1.0 / self.fps
        loop = asyncio.get_running_loop()
        next_s = loop.time()
        while True:
            frame = await asyncio.to_thread(self.source.read)
            if frame is None:
                log.info("local video: source ended; holding its last frame")
                return
            image = frame.image
            if image.shape[1] != self.width_px or image.shape[0] != self.height_px:
                image = cv2.resize(image, (self.width_px, self.height_px),
                                   interpolation=cv2.INTER_AREA)
            self._latest = image
            self.frames_read += 1
            next_s += interval_s
            delay = next_s - loop.time()
            if delay < -interval_s:
                next_s = loop.time()  # fell behind (slow camera): do not burst to catch up
            await asyncio.sleep(max(0.0, delay))

    def latest(self) -> np.ndarray:
        return self._latest

    def track(self) -> SourceVideoTrack:
        self.start()
        return SourceVideoTrack(self)

    async def close(self) -> None:
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
            self._task = None
        self.source.close()


class SourceVideoTrack(MediaStreamTrack):
    """An aiortc video track sending `LocalVideo`'s newest frame at its rate."""

    kind = "video"

    def __init__(self, video: LocalVideo) -> None:
        super().__init__()
        self._video = video
        self._start_s: float | None = None
        self._count = 0

    async def recv(self) -> av.VideoFrame:
        if self.readyState != "live":
            raise MediaStreamError
        loop = asyncio.get_running_loop()
        if self._start_s is None:
            self._start_s = loop.time()
        else:
            wait_s = self._start_s + self._count / self._video.fps - loop.time()
            if wait_s > 0:
                await asyncio.sleep(wait_s)
        frame = av.VideoFrame.from_ndarray(self._video.latest(), format="bgr24")
        frame.pts = int(self._count * _CLOCK_RATE / self._video.fps)
        frame.time_base = _TIME_BASE
        self._count += 1
        return frame


class RemoteVideo:
    """Drains a remote track; the latest frame and the recent frame rate."""

    def __init__(self, window_ms: float = 2000.0) -> None:
        self._frame: av.VideoFrame | None = None
        self._image: np.ndarray | None = None
        self._arrivals: collections.deque[float] = collections.deque()
        self._window_ms = window_ms
        self.frames = 0
        self.first_ms: float | None = None
        self.last_ms: float | None = None
        self.size: tuple[int, int] | None = None  # (width, height)

    async def drain(self, track: MediaStreamTrack) -> None:
        """Receive until the track ends, keeping only the newest frame."""
        with contextlib.suppress(MediaStreamError):
            while True:
                frame = await track.recv()
                if not isinstance(frame, av.VideoFrame):
                    continue
                now = clock.now_ms()
                self._frame = frame
                self._image = None
                self.frames += 1
                self.size = (frame.width, frame.height)
                self.first_ms = now if self.first_ms is None else self.first_ms
                self.last_ms = now
                self._arrivals.append(now)
                while self._arrivals and now - self._arrivals[0] > self._window_ms:
                    self._arrivals.popleft()

    def image(self) -> np.ndarray | None:
        """The newest frame as a BGR array (converted once per new frame), or None."""
        frame, image = self._frame, self._image
        if image is None and frame is not None:
            # May run in a worker thread: cache only if no newer frame arrived meanwhile.
            image = frame.to_ndarray(format="bgr24")
            if self._frame is frame:
                self._image = image
        return image

    def fps(self) -> float:
        """Frames per second over the recent window (0 when nothing arrived lately)."""
        if len(self._arrivals) < 2:
            return 0.0
        span_ms = self._arrivals[-1] - self._arrivals[0]
        return 1000.0 * (len(self._arrivals) - 1) / span_ms if span_ms > 0 else 0.0

    def mean_fps(self) -> float:
        """Frames per second since the first frame."""
        if self.first_ms is None or self.last_ms is None or self.last_ms <= self.first_ms:
            return 0.0
        return 1000.0 * (self.frames - 1) / (self.last_ms - self.first_ms)
