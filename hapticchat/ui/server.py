"""The local UI server: aiohttp on loopback, static pages, one WebSocket per open page.

`UIServer` takes everything it shows and reports as constructor parameters, so each app wires
it the same way: `frames` (a `LatestFrame` the app puts remote frames into, each with its body
layout), `on_touch` (where touches from the page, and from the webcam via `submit_touch`, go as
`ScreenTouch` events) and `on_control` (buttons, mute, consent answers). Per page the video is
paced by acknowledgements: a frame is sent only after the page drew the previous one, and the
newest frame is always the one sent, so a slow page drops frames and never adds more than one
frame of latency. The server measures the page's displayed fps and the capture-to-display
latency from those acknowledgements and shows them in the status bar.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import webbrowser
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from aiohttp import WSMsgType, web

from hapticchat import clock
from hapticchat.errors import UIError
from hapticchat.settings import UISettings
from hapticchat.ui.letterbox import fit
from hapticchat.ui.view import (
    LatestFrame,
    ScreenTouch,
    Status,
    TouchSink,
    TouchSource,
    ViewFrame,
    hit_box,
    overlay_of,
)
from hapticchat.ui.wire import PageMessage, encode_frame, parse_page_message

__all__ = ["STATIC_DIR", "ControlEvent", "UIServer"]

STATIC_DIR = Path(__file__).resolve().parent / "static"
_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ControlEvent:
    """A button or switch on the page: `name` (e.g. "mute", "consent", "start") and its value."""

    name: str
    value: str | float | bool | None


ControlSink = Callable[[ControlEvent], None]


class _Page:
    """One connected page: its socket, view size and the frame it has on screen."""

    def __init__(self, ws: web.WebSocketResponse) -> None:
        self.ws = ws
        self.view_w_px = 0.0
        self.view_h_px = 0.0
        self.acked = asyncio.Event()
        self.acked.set()
        self.sent: dict[int, float] = {}


class UIServer:
    """Serves the pages in `static/` and speaks the `wire` protocol with each open page."""

    def __init__(self, settings: UISettings, *, frames: LatestFrame | None = None,
                 on_touch: TouchSink | None = None, on_control: ControlSink | None = None,
                 page: str = "call.html", jpeg_quality: int = 80) -> None:
        self.settings = settings
        self.frames = frames if frames is not None else LatestFrame()
        self._on_touch = on_touch
        self._on_control = on_control
        self._page = page
        self._jpeg_quality = jpeg_quality
        self._status = Status()
        self._pages: set[_Page] = set()
        self._runner: web.AppRunner | None = None
        self._url = ""
        self._shown: deque[float] = deque(maxlen=60)
        self._latency_ms: deque[float] = deque(maxlen=30)
        #: Every displayed frame's capture-to-drawn latency (for `hapticchat bench ui`).
        self.latency_log_ms: deque[float] = deque(maxlen=100_000)
        self.frames_drawn = 0
        self._encoded: tuple[int, bytes] | None = None
        self._sending: set[asyncio.Future[None]] = set()
        self._consent: asyncio.Future[bool] | None = None
        self._status_task: asyncio.Task[None] | None = None
        self._drawn_seq = 0
        self._drawn = asyncio.Event()
        self.invalid_messages = 0

    # --- lifecycle --------------------------------------------------------------------------

    @property
    def url(self) -> str:
        return self._url

    async def start(self) -> str:
        app = web.Application(client_max_size=64 * 1024)
        app.router.add_get("/", self._index)
        app.router.add_get("/ws", self._websocket)
        app.router.add_static("/static/", STATIC_DIR, show_index=False)
        self._runner = web.AppRunner(app, access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.settings.host, self.settings.port)
        try:
            await site.start()
        except OSError as exc:
            await self._runner.cleanup()
            raise UIError(
                f"UI: cannot listen on {self.settings.host}:{self.settings.port} ({exc.strerror});"
                " set ui.port to a free port or 0"
            ) from exc
        server = site._server
        sockets = getattr(server, "sockets", None) or []
        port = sockets[0].getsockname()[1] if sockets else self.settings.port
        self._url = f"http://{self.settings.host}:{port}/"
        self._status_task = asyncio.create_task(self._status_loop())
        if self.settings.open_browser:
            webbrowser.open(self._url)
        return self._url

    async def stop(self) -> None:
        task = self._status_task
        if task is not None:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task
        for page in list(self._pages):
            await page.ws.close()
        if self._runner is not None:
            await self._runner.cleanup()
            self._runner = None

    # --- what the app calls -----------------------------------------------------------------

    def set_status(self, **fields: Any) -> None:
        """Change status bar fields (`call`, `peer`, `jacket`, `muted`, `warning`)."""
        self._status = replace(self._status, **fields)
        self.publish("status", self._status_json())

    @property
    def status(self) -> Status:
        return self._status

    def publish(self, kind: str, data: Mapping[str, Any]) -> None:
        """Send a JSON message `{"type": kind, ...data}` to every open page."""
        message = {"type": kind, **data}
        for page in list(self._pages):
            if not page.ws.closed:
                task = asyncio.ensure_future(self._send_json(page, message))
                self._sending.add(task)
                task.add_done_callback(self._sending.discard)

    def submit_touch(self, phase: str, x_px: float, y_px: float, view_w_px: float,
                     view_h_px: float, *, source: TouchSource = "camera",
                     seq: int | None = None) -> ScreenTouch:
        """Feed a touch (e.g. from the webcam tracker) through the same path as page touches."""
        if phase not in ("down", "move", "up"):
            raise UIError(f"touch phase must be down, move or up, not {phase!r}")
        latest = self.frames.latest
        if seq is None:
            seq = latest[0] if latest else 0
        frame = self.frames.find(seq)
        point = hit = index = layout = None
        if frame is not None:
            height_px, width_px = frame.image.shape[:2]
            point = fit(view_w_px, view_h_px, width_px, height_px).to_frame(x_px, y_px)
            layout, index = frame.layout, frame.index
            if point.inside:
                hit = hit_box(layout, point.fx, point.fy)
        box = None if hit is None else hit.box_id
        touch = ScreenTouch(phase, x_px, y_px, view_w_px, view_h_px,  # type: ignore[arg-type]
                            clock.now_ms(), source, point, box, index, layout, hit)
        self.publish("touch", {
            "phase": phase, "x": x_px / view_w_px, "y": y_px / view_h_px, "box": box,
            "label": None if hit is None else hit.box.label,
            "fx": None if point is None else point.fx, "fy": None if point is None else point.fy,
            "source": source,
        })
        if self._on_touch is not None:
            self._on_touch(touch)
        return touch

    async def ask_consent(self, peer: str, *, timeout_s: float = 60.0) -> bool:
        """Show the wearer's consent prompt on every page; False on "no" or on timeout."""
        answer: asyncio.Future[bool] = asyncio.get_running_loop().create_future()
        self._consent = answer
        self.publish("consent", {"peer": peer})
        try:
            return await asyncio.wait_for(answer, timeout_s)
        except TimeoutError:
            return False
        finally:
            self._consent = None
            self.publish("consent_done", {})

    async def wait_drawn(self, seq: int, *, timeout_s: float = 10.0) -> bool:
        """Wait until a page has drawn frame `seq` (or a later one); False on timeout."""
        deadline = clock.now_ms() + timeout_s * 1000.0
        while self._drawn_seq < seq:
            remaining_s = (deadline - clock.now_ms()) / 1000.0
            if remaining_s <= 0:
                return False
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._drawn.wait(), remaining_s)
        return True

    # --- HTTP and WebSocket -----------------------------------------------------------------

    async def _index(self, request: web.Request) -> web.StreamResponse:
        raise web.HTTPFound(f"/static/{self._page}")

    async def _websocket(self, request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(heartbeat=10.0, max_msg_size=64 * 1024)
        await ws.prepare(request)
        page = _Page(ws)
        self._pages.add(page)
        await self._send_json(page, {"type": "status", **self._status_json()})
        sender = asyncio.create_task(self._send_frames(page))
        try:
            async for message in ws:
                if message.type != WSMsgType.TEXT:
                    self.invalid_messages += 1
                    continue
                try:
                    self._handle(page, parse_page_message(message.data))
                except ValueError as exc:
                    self.invalid_messages += 1
                    _log.debug("UI: dropped a page message (%s)", exc)
        finally:
            sender.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await sender
            self._pages.discard(page)
        return ws

    def _handle(self, page: _Page, message: PageMessage) -> None:
        if message.kind == "hello":
            page.view_w_px, page.view_h_px = message.view_w_px, message.view_h_px
        elif message.kind == "ack":
            sent = page.sent.pop(message.seq, None)
            frame = self.frames.find(message.seq)
            if message.seq > self._drawn_seq:
                self._drawn_seq = message.seq
                drawn, self._drawn = self._drawn, asyncio.Event()
                drawn.set()
            if sent is not None:
                now = clock.now_ms()
                self._shown.append(now)
                self.frames_drawn += 1
                if frame is not None:
                    self._latency_ms.append(now - frame.t_ms)
                    self.latency_log_ms.append(now - frame.t_ms)
                page.acked.set()
        elif message.kind == "touch":
            self.submit_touch(message.phase, message.x_px, message.y_px, message.view_w_px,
                              message.view_h_px, source=message.source,  # type: ignore[arg-type]
                              seq=message.seq or None)
        else:
            self._control(ControlEvent(message.name, message.value))

    def _control(self, event: ControlEvent) -> None:
        if event.name == "mute":
            self.set_status(muted=bool(event.value))
        consent = self._consent
        if event.name == "consent" and consent is not None and not consent.done():
            consent.set_result(event.value is True)
        if self._on_control is not None:
            self._on_control(event)

    async def _send_frames(self, page: _Page) -> None:
        seq = 0
        while not page.ws.closed:
            # One frame in flight per page: wait for the ack (or a timeout, so a lost ack
            # cannot stall the view), then take whatever frame is newest at that moment.
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(page.acked.wait(), 1.0)
            seq, frame = await self.frames.newer_than(seq)
            packet = await self._encode(seq, frame)
            page.acked.clear()
            page.sent = {seq: clock.now_ms()}
            try:
                await page.ws.send_bytes(packet)
            except ConnectionError:
                return

    async def _encode(self, seq: int, frame: ViewFrame) -> bytes:
        cached = self._encoded
        if cached is not None and cached[0] == seq:
            return cached[1]
        packet = await asyncio.to_thread(encode_frame, seq, frame, overlay_of(frame.layout),
                                         jpeg_quality=self._jpeg_quality)
        self._encoded = (seq, packet)
        return packet

    async def _send_json(self, page: _Page, message: Mapping[str, Any]) -> None:
        with contextlib.suppress(ConnectionError, RuntimeError):
            await page.ws.send_json(message)

    def _status_json(self) -> dict[str, Any]:
        now = clock.now_ms()
        recent = [t for t in self._shown if now - t <= 2000.0]
        fps = 0.0
        if len(recent) >= 2 and recent[-1] > recent[0]:
            fps = (len(recent) - 1) * 1000.0 / (recent[-1] - recent[0])
        latency = sorted(self._latency_ms)[len(self._latency_ms) // 2] if self._latency_ms else None
        return {**self._status.to_json(), "fps": round(fps, 1),
                "latency_ms": None if latency is None else round(latency, 1)}

    async def _status_loop(self) -> None:
        while True:
            await asyncio.sleep(0.5)
            self.publish("status", self._status_json())


