"""The signaling wire format: one JSON object per WebSocket text message.

Client to server: `join` (room, token), `offer`/`answer` (complete SDP: aiortc does not trickle
ICE), `bye`, `ping`. Server to client: `joined` (your id, whether you wait), `start` (a second
peer is here; `role` says whether you offer or answer), the relayed `offer`/`answer`/`bye` with
`from` stamped by the server, `peer-left`, `pong`, and `refused` (with `reason`) just before the
server closes the socket. `SignalMessage` is the one frozen dataclass for all of them; JSON
conversion happens only in `to_json`/`parse`.
"""

from __future__ import annotations

import json
import typing
from dataclasses import dataclass
from typing import Any, Literal

from hapticchat.errors import SignalingError

__all__ = ["CLIENT_TYPES", "RELAYED_TYPES", "SignalMessage"]

MessageType = Literal[
    "join", "joined", "start", "offer", "answer", "bye", "peer-left", "ping", "pong", "refused"
]
Role = Literal["offer", "answer"]

CLIENT_TYPES = frozenset({"join", "offer", "answer", "bye", "ping"})
RELAYED_TYPES = frozenset({"offer", "answer", "bye"})
_ALL_TYPES = frozenset(MessageType.__args__)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class SignalMessage:
    """One signaling message; fields that do not apply to its type stay at their defaults."""

    type: MessageType
    room: str = ""
    token: str = ""
    sdp: str = ""
    peer: str = ""  # joined: your id; start: the other peer's id
    sender: str = ""  # "from" on the wire, stamped by the server on relayed messages
    role: Role | None = None
    waiting: bool = False
    reason: str = ""
    idle_timeout_s: float = 0.0

    def to_json(self) -> str:
        out: dict[str, Any] = {"type": self.type}
        for name, wire in (("room", "room"), ("token", "token"), ("sdp", "sdp"),
                           ("peer", "peer"), ("sender", "from"), ("reason", "reason")):
            value = getattr(self, name)
            if value:
                out[wire] = value
        if self.role is not None:
            out["role"] = self.role
        if self.type == "joined":
            out["waiting"] = self.waiting
            out["idle_timeout_s"] = self.idle_timeout_s
        return json.dumps(out, separators=(",", ":"))

    @classmethod
    def parse(cls, text: str) -> SignalMessage:
        """Parse one wire message; raises `SignalingError` saying what is malformed."""
        try:
            data = json.loads(text)
        except ValueError as exc:
            raise SignalingError("malformed message: not JSON") from exc
        if not isinstance(data, dict):
            raise SignalingError("malformed message: not a JSON object")
        kind = data.get("type")
        if kind not in _ALL_TYPES:
            raise SignalingError(f"malformed message: unknown type {kind!r}")
        strings = {}
        for wire, name in (("room", "room"), ("token", "token"), ("sdp", "sdp"),
                           ("peer", "peer"), ("from", "sender"), ("reason", "reason")):
            value = data.get(wire, "")
            if not isinstance(value, str):
                raise SignalingError(f"malformed message: {wire!r} must be a string")
            strings[name] = value
        role = data.get("role")
        if role not in (None, "offer", "answer"):
            raise SignalingError(f"malformed message: bad role {role!r}")
        if kind in ("offer", "answer") and not strings["sdp"]:
            raise SignalingError(f"malformed message: {kind} without sdp")
        idle = data.get("idle_timeout_s", 0.0)
        if not isinstance(idle, int | float):
            raise SignalingError("malformed message: idle_timeout_s must be a number")
        return cls(type=typing.cast(MessageType, kind), role=role,
                   waiting=bool(data.get("waiting", False)), idle_timeout_s=float(idle),
                   **strings)
