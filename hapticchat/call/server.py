"""The signaling server: aiohttp WebSocket endpoint `/ws`, `/health`, and the rules of admission.

A peer connects, sends `join` (room + token) within the join timeout and is admitted to a room of
two (`RoomHub`); offers, answers and byes are relayed with the sender stamped by the server. Any
breach ends the connection with a `refused` message naming the reason, then a close frame (code
4000) carrying the same reason: a bad or expired token, a full room, a message over 64 KiB, more
than 20 messages in one second, a malformed message, or silence longer than the idle timeout.
WebSocket pings (aiohttp's heartbeat) drop peers whose TCP connection died without a close.
"""

from __future__ import annotations

import collections
import logging
import time
from dataclasses import dataclass
from pathlib import Path

from aiohttp import WSMsgType, web

from hapticchat.call.messages import SignalMessage
from hapticchat.call.rooms import RoomHub
from hapticchat.call.tokens import verify_token
from hapticchat.errors import SignalingError

__all__ = ["BROWSER_PAGE_DIR", "HUB_KEY", "REFUSED_CLOSE_CODE", "ServerOptions", "make_app"]

log = logging.getLogger(__name__)

REFUSED_CLOSE_CODE = 4000
#: The browser peer (index.html + peer.js), served at `/`.
BROWSER_PAGE_DIR = Path(__file__).resolve().parent / "static"
HUB_KEY = web.AppKey("hub", RoomHub)


@dataclass(frozen=True)
class ServerOptions:
    """Admission rules; `secret=None` is the explicit `--open` mode (no token needed)."""

    secret: bytes | None
    max_message_bytes: int = 64 * 1024
    max_messages_per_s: int = 20
    heartbeat_s: float = 10.0
    idle_timeout_s: float = 60.0
    join_timeout_s: float = 10.0
    static_dir: Path | None = BROWSER_PAGE_DIR


class _WsEndpoint:
    def __init__(self, ws: web.WebSocketResponse, peer_id: str) -> None:
        self.ws = ws
        self.peer_id = peer_id

    async def deliver(self, message: SignalMessage) -> None:
        if not self.ws.closed:
            await self.ws.send_str(message.to_json())


class _Refusal(Exception):
    """Internal: end this connection with the given reason."""


async def _refuse(ws: web.WebSocketResponse, reason: str) -> None:
    if ws.closed:
        return
    await ws.send_str(SignalMessage("refused", reason=reason).to_json())
    # A close reason must fit in 123 bytes.
    await ws.close(code=REFUSED_CLOSE_CODE, message=reason.encode("utf-8")[:123])


class _Connection:
    def __init__(self, ws: web.WebSocketResponse, hub: RoomHub, options: ServerOptions) -> None:
        self.ws = ws
        self.hub = hub
        self.options = options
        self.endpoint = _WsEndpoint(ws, hub.new_peer_id())
        self.room = ""
        self._recent: collections.deque[float] = collections.deque()

    async def next_message(self, timeout_s: float, what: str) -> SignalMessage | None:
        try:
            msg = await self.ws.receive(timeout=timeout_s)
        except TimeoutError as exc:
            raise _Refusal(f"idle: no {what} for {timeout_s:g} s") from exc
        if msg.type in (WSMsgType.CLOSE, WSMsgType.CLOSING, WSMsgType.CLOSED, WSMsgType.ERROR):
            return None
        if msg.type is not WSMsgType.TEXT:
            raise _Refusal("malformed message: binary frames are not accepted")
        text: str = msg.data
        size = len(text.encode("utf-8"))
        if size > self.options.max_message_bytes:
            raise _Refusal(f"message too large: {size} bytes > "
                           f"{self.options.max_message_bytes} bytes")
        now = time.monotonic()
        self._recent.append(now)
        while self._recent and now - self._recent[0] > 1.0:
            self._recent.popleft()
        if len(self._recent) > self.options.max_messages_per_s:
            raise _Refusal(f"too many messages: more than {self.options.max_messages_per_s} "
                           "in one second")
        try:
            return SignalMessage.parse(text)
        except SignalingError as exc:
            raise _Refusal(str(exc)) from exc

    async def run(self) -> None:
        join = await self.next_message(self.options.join_timeout_s, "join")
        if join is None:
            return
        if join.type != "join":
            raise _Refusal(f"refused: the first message must be join, not {join.type}")
        if self.options.secret is not None:
            try:
                verify_token(self.options.secret, join.token, join.room, now_s=time.time())
            except SignalingError as exc:
                raise _Refusal(str(exc)) from exc
        try:
            await self.hub.join(join.room, self.endpoint)
        except SignalingError as exc:
            raise _Refusal(str(exc)) from exc
        self.room = join.room
        log.info("signal: %s joined room %r", self.endpoint.peer_id, self.room)
        while True:
            msg = await self.next_message(self.options.idle_timeout_s, "message")
            if msg is None:
                return
            if msg.type == "ping":
                await self.endpoint.deliver(SignalMessage("pong"))
            elif msg.type == "join":
                raise _Refusal("refused: already joined")
            else:
                try:
                    await self.hub.relay(self.room, self.endpoint, msg)
                except SignalingError as exc:
                    raise _Refusal(str(exc)) from exc


def make_app(options: ServerOptions, hub: RoomHub | None = None) -> web.Application:
    """The aiohttp application; `app[HUB_KEY]` is its `RoomHub` (tests inspect it)."""
    room_hub = hub or RoomHub(idle_timeout_s=options.idle_timeout_s)

    async def websocket(request: web.Request) -> web.WebSocketResponse:
        # aiohttp itself drops frames beyond 4x the limit; below that we refuse with a reason.
        ws = web.WebSocketResponse(heartbeat=options.heartbeat_s,
                                   max_msg_size=4 * options.max_message_bytes)
        await ws.prepare(request)
        connection = _Connection(ws, room_hub, options)
        try:
            await connection.run()
        except _Refusal as refusal:
            log.info("signal: refused %s: %s", connection.endpoint.peer_id, refusal)
            await _refuse(ws, str(refusal))
        finally:
            if connection.room:
                await room_hub.leave(connection.room, connection.endpoint)
                log.info("signal: %s left room %r", connection.endpoint.peer_id,
                         connection.room)
            await ws.close()
        return ws

    async def health(request: web.Request) -> web.Response:
        return web.json_response({"status": "ok", "rooms": room_hub.room_count,
                                  "peers": room_hub.peer_count,
                                  "open": options.secret is None})

    app = web.Application()
    app[HUB_KEY] = room_hub
    app.router.add_get("/ws", websocket)
    app.router.add_get("/health", health)
    if options.static_dir is not None and options.static_dir.is_dir():
        static = options.static_dir

        async def index(request: web.Request) -> web.FileResponse:
            return web.FileResponse(static / "index.html")

        app.router.add_get("/", index)
        app.router.add_static("/static/", static)
    return app
