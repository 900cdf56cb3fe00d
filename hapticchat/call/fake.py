"""In-memory signaling for unit tests: the real `RoomHub` rules without sockets.

`MemorySignalingServer` owns a `RoomHub`; `server.client(room)` returns a `MemorySignaling` that
implements `Signaling`. Peers in one process meet through it exactly as through
`hapticchat signal` (same roles, stamping, refusals of a third peer); `drop()` ends a
connection abruptly, as a crashed peer would.
"""

from __future__ import annotations

import asyncio

from hapticchat.call.messages import SignalMessage
from hapticchat.call.rooms import RoomHub
from hapticchat.errors import SignalingError

__all__ = ["MemorySignaling", "MemorySignalingServer"]


class MemorySignalingServer:
    def __init__(self) -> None:
        self.hub = RoomHub(idle_timeout_s=0.0)

    def client(self, room: str) -> MemorySignaling:
        return MemorySignaling(self.hub, room)


class MemorySignaling:
    """`Signaling` through an in-process `RoomHub`."""

    def __init__(self, hub: RoomHub, room: str) -> None:
        self._hub = hub
        self.room = room
        self.peer_id = hub.new_peer_id()
        self._inbox: asyncio.Queue[SignalMessage | None] = asyncio.Queue()
        self._joined = False
        self._closed = False

    async def deliver(self, message: SignalMessage) -> None:
        self._inbox.put_nowait(message)

    async def connect(self) -> SignalMessage:
        await self._hub.join(self.room, self)
        self._joined = True
        return await self.receive()

    async def send(self, message: SignalMessage) -> None:
        if self._closed or not self._joined:
            raise SignalingError("signaling connection is closed")
        if message.type == "ping":
            return
        await self._hub.relay(self.room, self, message)

    async def receive(self) -> SignalMessage:
        if self._closed:
            raise SignalingError("signaling connection is closed")
        message = await self._inbox.get()
        if message is None:
            raise SignalingError("signaling connection closed")
        return message

    async def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._joined:
            await self._hub.leave(self.room, self)
        self._inbox.put_nowait(None)

    async def drop(self) -> None:
        """End the connection as a crash would (the hub sees the peer leave)."""
        await self.close()
