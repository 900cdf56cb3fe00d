"""The peer's side of signaling: the `Signaling` interface and its WebSocket implementation.

`CallPeer` takes a factory of `Signaling` objects, one per stay in a room, so tests can hand it
the in-memory fake (`hapticchat.call.fake`) and the app the real `WebSocketSignaling`. A refusal
or a lost connection surfaces as `SignalingError` with the server's reason. The client sends an
application `ping` at a third of the server's idle timeout, so a healthy but quiet peer (waiting
alone in a room) is never dropped as idle.
"""

from __future__ import annotations

import asyncio
import contextlib
from typing import Protocol

import aiohttp

from hapticchat.call.messages import SignalMessage
from hapticchat.errors import SignalingError

__all__ = ["Signaling", "WebSocketSignaling"]


class Signaling(Protocol):
    """One connection to a signaling room."""

    async def connect(self) -> SignalMessage:
        """Join the room; returns the server's `joined` or raises `SignalingError`."""
        ...

    async def send(self, message: SignalMessage) -> None: ...

    async def receive(self) -> SignalMessage:
        """The next message for this peer; raises `SignalingError` once the connection ends."""
        ...

    async def close(self) -> None: ...


class WebSocketSignaling:
    """`Signaling` over the aiohttp WebSocket of `hapticchat signal`."""

    def __init__(self, url: str, room: str, token: str = "", *,
                 connect_timeout_s: float = 10.0) -> None:
        self.url = url
        self.room = room
        self._token = token
        self._connect_timeout_s = connect_timeout_s
        self._session: aiohttp.ClientSession | None = None
        self._ws: aiohttp.ClientWebSocketResponse | None = None
        self._keepalive: asyncio.Task[None] | None = None

    async def connect(self) -> SignalMessage:
        self._session = aiohttp.ClientSession()
        try:
            self._ws = await self._session.ws_connect(
                self.url, timeout=aiohttp.ClientWSTimeout(ws_close=2.0),
                heartbeat=None, autoping=True)
        except (aiohttp.ClientError, OSError, TimeoutError) as exc:
            await self.close()
            raise SignalingError(f"signaling server {self.url} unreachable ({exc}); is "
                                 "`hapticchat signal` running?") from exc
        await self.send(SignalMessage("join", room=self.room, token=self._token))
        try:
            joined = await asyncio.wait_for(self.receive(), self._connect_timeout_s)
        except TimeoutError as exc:
            await self.close()
            raise SignalingError(f"signaling server {self.url} did not answer the join") from exc
        except SignalingError:
            await self.close()
            raise
        if joined.type != "joined":
            await self.close()
            raise SignalingError(f"signaling: expected joined, got {joined.type}")
        if joined.idle_timeout_s > 0:
            self._keepalive = asyncio.create_task(self._ping_every(joined.idle_timeout_s / 3))
        return joined

    async def _ping_every(self, interval_s: float) -> None:
        with contextlib.suppress(SignalingError, ConnectionError):
            while True:
                await asyncio.sleep(interval_s)
                await self.send(SignalMessage("ping"))

    async def send(self, message: SignalMessage) -> None:
        if self._ws is None or self._ws.closed:
            raise SignalingError("signaling connection is closed")
        try:
            await self._ws.send_str(message.to_json())
        except (ConnectionError, aiohttp.ClientError) as exc:
            raise SignalingError(f"signaling connection lost ({exc})") from exc

    async def receive(self) -> SignalMessage:
        while True:
            if self._ws is None:
                raise SignalingError("signaling connection is closed")
            msg = await self._ws.receive()
            if msg.type is aiohttp.WSMsgType.TEXT:
                message = SignalMessage.parse(msg.data)
                if message.type == "pong":
                    continue
                if message.type == "refused":
                    raise SignalingError(f"signaling refused: {message.reason}")
                return message
            reason = self._ws.close_code
            extra = msg.extra if isinstance(msg.extra, str) else ""
            raise SignalingError(f"signaling connection closed (code {reason}) {extra}".strip())

    async def close(self) -> None:
        if self._keepalive is not None:
            self._keepalive.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._keepalive
            self._keepalive = None
        if self._ws is not None:
            await self._ws.close()
        if self._session is not None:
            await self._session.close()
        self._ws = None
        self._session = None
