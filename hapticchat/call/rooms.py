"""Rooms of exactly two peers: who is here, who offers, and relaying between the two.

`RoomHub` is the signaling server's logic without the WebSocket: the aiohttp server and the
in-memory fake (`hapticchat.call.fake`) both drive it, so the fake used by unit tests behaves as
the real server does. The first peer in a room waits; when the second arrives the waiting one is
told to offer and the newcomer to answer. Relayed messages get the sender's id stamped here,
never taken from the client. A third peer is refused.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Protocol

from hapticchat.call.messages import RELAYED_TYPES, SignalMessage
from hapticchat.errors import SignalingError

__all__ = ["Endpoint", "RoomHub"]


class Endpoint(Protocol):
    """One connected peer as the hub sees it."""

    peer_id: str

    async def deliver(self, message: SignalMessage) -> None: ...


@dataclass
class _Room:
    members: list[Endpoint] = field(default_factory=list)


class RoomHub:
    """Room membership and relaying; every method is called from the event loop."""

    def __init__(self, *, idle_timeout_s: float = 60.0) -> None:
        self._rooms: dict[str, _Room] = {}
        self._ids = itertools.count(1)
        self.idle_timeout_s = idle_timeout_s

    def new_peer_id(self) -> str:
        return f"p{next(self._ids)}"

    @property
    def room_count(self) -> int:
        return len(self._rooms)

    @property
    def peer_count(self) -> int:
        return sum(len(room.members) for room in self._rooms.values())

    def members(self, room: str) -> list[str]:
        return [member.peer_id for member in self._rooms.get(room, _Room()).members]

    async def join(self, room: str, endpoint: Endpoint) -> None:
        """Admit `endpoint` to `room`; raises `SignalingError` when the room already has two."""
        if not room:
            raise SignalingError("refused: join needs a room name")
        state = self._rooms.setdefault(room, _Room())
        if len(state.members) >= 2:
            raise SignalingError(f"refused: room {room!r} is full (a call holds two peers)")
        state.members.append(endpoint)
        waiting = len(state.members) == 1
        await endpoint.deliver(SignalMessage("joined", room=room, peer=endpoint.peer_id,
                                             waiting=waiting,
                                             idle_timeout_s=self.idle_timeout_s))
        if not waiting:
            first, second = state.members
            # The peer that waited offers: it is ready, and the newcomer only has to answer.
            await first.deliver(SignalMessage("start", room=room, role="offer",
                                              peer=second.peer_id))
            await second.deliver(SignalMessage("start", room=room, role="answer",
                                               peer=first.peer_id))

    async def relay(self, room: str, sender: Endpoint, message: SignalMessage) -> None:
        """Pass an offer/answer/bye to the other peer, stamped with the sender's id."""
        if message.type not in RELAYED_TYPES:
            raise SignalingError(f"refused: {message.type!r} cannot be relayed")
        other = self._other(room, sender)
        if other is not None:
            await other.deliver(SignalMessage(message.type, room=room, sdp=message.sdp,
                                              reason=message.reason, sender=sender.peer_id))

    async def leave(self, room: str, endpoint: Endpoint) -> None:
        """Remove `endpoint`; the other peer (if any) hears `peer-left` and waits again."""
        state = self._rooms.get(room)
        if state is None or endpoint not in state.members:
            return
        state.members.remove(endpoint)
        if not state.members:
            del self._rooms[room]
            return
        for other in state.members:
            await other.deliver(SignalMessage("peer-left", room=room, sender=endpoint.peer_id))

    def _other(self, room: str, endpoint: Endpoint) -> Endpoint | None:
        state = self._rooms.get(room)
        if state is None:
            return None
        return next((m for m in state.members if m is not endpoint), None)
