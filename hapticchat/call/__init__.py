"""The call: signaling (server, client, in-memory fake), the aiortc peer and the haptics schema.

Public entry points: `CallPeer` (one side of a call), `LocalVideo`/`RemoteVideo` (media),
`HapticsPolicy`/`HapticSink`/`Activation` (the wearer's side), `haptics/1` in `schema`,
`make_app`/`ServerOptions` (the signaling server), `WebSocketSignaling` and
`MemorySignalingServer` (the two `Signaling` implementations).
"""

from __future__ import annotations

from hapticchat.call.client import Signaling, WebSocketSignaling
from hapticchat.call.fake import MemorySignaling, MemorySignalingServer
from hapticchat.call.loopback import restore_ice_addresses, restrict_ice_to_loopback
from hapticchat.call.media import LocalVideo, RemoteVideo, SourceVideoTrack
from hapticchat.call.messages import SignalMessage
from hapticchat.call.peer import CallPeer, HapticRecord, PeerStats
from hapticchat.call.policy import (
    Activation,
    HapticsCaps,
    HapticSink,
    HapticsPolicy,
    MemorySink,
    RateLimiter,
)
from hapticchat.call.rooms import RoomHub
from hapticchat.call.schema import Hello, MessageError, Stop, Touch, decode, encode
from hapticchat.call.server import HUB_KEY, ServerOptions, make_app
from hapticchat.call.tokens import load_or_create_secret, make_token, verify_token

__all__ = [
    "HUB_KEY",
    "Activation",
    "CallPeer",
    "HapticRecord",
    "HapticSink",
    "HapticsCaps",
    "HapticsPolicy",
    "Hello",
    "LocalVideo",
    "MemorySignaling",
    "MemorySignalingServer",
    "MemorySink",
    "MessageError",
    "PeerStats",
    "RateLimiter",
    "RemoteVideo",
    "RoomHub",
    "ServerOptions",
    "SignalMessage",
    "Signaling",
    "SourceVideoTrack",
    "Stop",
    "Touch",
    "WebSocketSignaling",
    "decode",
    "encode",
    "load_or_create_secret",
    "make_app",
    "make_token",
    "restore_ice_addresses",
    "restrict_ice_to_loopback",
    "verify_token",
]
