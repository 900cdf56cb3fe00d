"""Keep WebRTC on this machine: ICE host candidates on 127.0.0.1 only, no STUN/TURN.

Tests, the demo and the bench call `restrict_ice_to_loopback()` before creating peers: aioice
otherwise gathers every interface address (and aiortc, without `iceServers=[]`, asks a public
STUN server). The replacement keeps aioice's signature (`use_ipv4`, `use_ipv6` keywords).
"""

from __future__ import annotations

from collections.abc import Callable

import aioice.ice

__all__ = ["restore_ice_addresses", "restrict_ice_to_loopback"]

_ORIGINAL: Callable[..., list[str]] = aioice.ice.get_host_addresses


def _loopback_addresses(use_ipv4: bool, use_ipv6: bool) -> list[str]:
    return ["127.0.0.1"]


def restrict_ice_to_loopback() -> None:
    aioice.ice.get_host_addresses = _loopback_addresses


def restore_ice_addresses() -> None:
    aioice.ice.get_host_addresses = _ORIGINAL
