"""The pieces `hapticchat call`, `demo` and `bench call` share: regions on the remote video,
the screen-to-frame mapping, and the toucher's path from a touch on the screen to the channel.

`RemoteRegions` runs `BodyRegions` on the peer's newest remote frame in one worker thread (off
the event loop) at up to `rate_hz`, so the layout follows the person while the video plays at
full rate. `screen_to_frame`/`frame_to_screen` convert between the toucher's screen (millimetres,
the remote video shown full-screen, letterboxed by the UI's `letterbox.fit`, so the page and the
toucher agree) and normalised frame coordinates. `Toucher`
takes touch samples in screen millimetres, hit-tests them on the current layout and sends them
over the call; a stroke that leaves every box sends `box: null`, which releases the jacket.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
from dataclasses import dataclass

from hapticchat import clock
from hapticchat.body import BodyLayout, BodyRegions, Hit
from hapticchat.call.media import LocalVideo
from hapticchat.call.peer import CallPeer
from hapticchat.call.schema import LayoutBox, Phase
from hapticchat.settings import BodySettings, ScreenSettings
from hapticchat.ui.letterbox import fit

__all__ = [
    "LayoutSharer",
    "RemoteRegions",
    "SentTouch",
    "Toucher",
    "frame_to_screen",
    "screen_to_frame",
]


def screen_to_frame(x_mm: float, y_mm: float, screen: ScreenSettings, frame_w_px: int,
                    frame_h_px: int) -> tuple[float, float] | None:
    """Frame coordinates under a screen point, or None in the letterbox bars."""
    box = fit(screen.width_px, screen.height_px, frame_w_px, frame_h_px)
    point = box.to_frame(x_mm / screen.mm_per_px_x, y_mm / screen.mm_per_px_y)
    fx, fy = point.fx, point.fy
    return (fx, fy) if 0.0 <= fx < 1.0 and 0.0 <= fy < 1.0 else None


def frame_to_screen(fx: float, fy: float, screen: ScreenSettings, frame_w_px: int,
                    frame_h_px: int) -> tuple[float, float]:
    x_px, y_px = fit(screen.width_px, screen.height_px, frame_w_px, frame_h_px).to_view(fx, fy)
    return x_px * screen.mm_per_px_x, y_px * screen.mm_per_px_y


class RemoteRegions:
    """Body regions on a peer's remote video, updated in a worker thread."""

    def __init__(self, peer: CallPeer, settings: BodySettings, *, rate_hz: float = 15.0) -> None:
        self.peer = peer
        self.regions = BodyRegions(settings)
        self.rate_hz = rate_hz
        self.layout: BodyLayout | None = None
        self.updates = 0
        self._pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="regions")
        self._task: asyncio.Task[None] | None = None

    def start(self) -> None:
        self._task = asyncio.create_task(self._run(), name="remote-regions")

    async def _run(self) -> None:
        loop = asyncio.get_running_loop()
        seen = -1
        remote = self.peer.remote
        while True:
            await asyncio.sleep(1.0 / self.rate_hz)
            if self.peer.remote is not remote:  # a new call: a new person, maybe
                remote = self.peer.remote
                self.regions.reset()
                self.layout = None
            if remote.frames == seen:
                continue
            seen = remote.frames
            image = await loop.run_in_executor(self._pool, remote.image)
            if image is None:
                continue
            self.layout = await loop.run_in_executor(self._pool, self.regions.process, image,
                                                     clock.now_ms())
            self.updates += 1

    async def close(self) -> None:
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
        self._pool.shutdown(wait=True)


class LayoutSharer:
    """Finds our own body boxes on our outgoing video and shares them with the peer.

    A browser toucher has no face detector; the wearer knows its own picture, so it sends the
    layout (`haptics/1` `layout`) a few times a second.
    """

    def __init__(self, peer: CallPeer, video: LocalVideo, settings: BodySettings, *,
                 rate_hz: float = 4.0) -> None:
        self.peer = peer
        self.video = video
        self.regions = BodyRegions(settings)
        self.rate_hz = rate_hz
        self.shared = 0
        self._pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="own-regions")
        self._task: asyncio.Task[None] | None = None

    def start(self) -> None:
        self._task = asyncio.create_task(self._run(), name="layout-sharer")

    async def _run(self) -> None:
        loop = asyncio.get_running_loop()
        while True:
            await asyncio.sleep(1.0 / self.rate_hz)
            if not self.peer.connected.is_set():
                continue
            layout = await loop.run_in_executor(self._pool, self.regions.process,
                                                self.video.latest(), clock.now_ms())
            if layout is not None and self.peer.share_layout(tuple(
                    LayoutBox(b.id, b.x, b.y, b.w, b.h) for b in layout.all_boxes)):
                self.shared += 1

    async def close(self) -> None:
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
        self._pool.shutdown(wait=True)


@dataclass(frozen=True)
class SentTouch:
    """One touch sample as the toucher sent it."""

    phase: Phase
    x_mm: float
    y_mm: float
    hit: Hit | None
    t_ms: float
    sent: bool


class Toucher:
    """Screen touches -> frame -> hit test -> the call's data channel."""

    def __init__(self, peer: CallPeer, regions: RemoteRegions, screen: ScreenSettings) -> None:
        self.peer = peer
        self.regions = regions
        self.screen = screen

    def frame_size(self) -> tuple[int, int]:
        return self.peer.remote.size or (640, 480)

    def feed(self, phase: Phase, x_mm: float, y_mm: float, *,
             intensity: float = 1.0) -> SentTouch:
        width_px, height_px = self.frame_size()
        point = screen_to_frame(x_mm, y_mm, self.screen, width_px, height_px)
        layout = self.regions.layout
        hit = layout.hit(*point) if layout is not None and point is not None else None
        fx, fy = point if point is not None else (0.0, 0.0)
        box = hit.box_id if hit is not None and phase != "up" else None
        sent = self.peer.touch(phase, box, fx, fy,
                               bx=hit.u_in_box if hit is not None else 0.5,
                               by=hit.v_in_box if hit is not None else 0.5,
                               intensity=intensity)
        return SentTouch(phase, x_mm, y_mm, hit, clock.now_ms(), sent)
