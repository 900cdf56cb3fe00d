"""Room tokens: HMAC-SHA256 signed `room` + expiry, made from the signaling server's secret.

A token is `base64url(payload) "." base64url(hmac)` where the payload is compact JSON
`{"room": R, "exp": unix_s}`. The server checks the signature in constant time, then the room and
the expiry; each failure raises `SignalingError` with the reason the peer is refused with. The
secret lives in a file (created with mode 0600 on first use) so `hapticchat signal token ROOM` and
the server agree without passing it on a command line.
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import json
import os
import secrets
from pathlib import Path

from hapticchat.errors import SignalingError

__all__ = ["load_or_create_secret", "make_token", "verify_token"]


def _b64(data: bytes) -> str:
    return base64.urlsafe_b64encode(data).rstrip(b"=").decode("ascii")


def _unb64(text: str) -> bytes:
    return base64.urlsafe_b64decode(text + "=" * (-len(text) % 4))


def _sign(secret: bytes, payload: bytes) -> bytes:
    return hmac.new(secret, payload, hashlib.sha256).digest()


def make_token(secret: bytes, room: str, *, ttl_s: float, now_s: float) -> str:
    """A token admitting its holder to `room` until `now_s + ttl_s` (unix seconds)."""
    payload = json.dumps({"room": room, "exp": int(now_s + ttl_s)}, separators=(",", ":"))
    raw = payload.encode("utf-8")
    return f"{_b64(raw)}.{_b64(_sign(secret, raw))}"


def verify_token(secret: bytes, token: str, room: str, *, now_s: float) -> None:
    """Raise `SignalingError` naming why `token` does not admit to `room` at `now_s`."""
    try:
        payload_text, signature_text = token.split(".")
        payload = _unb64(payload_text)
        signature = _unb64(signature_text)
    except ValueError as exc:
        raise SignalingError("bad token: not a room token (make one with "
                             "`hapticchat signal token ROOM`)") from exc
    if not hmac.compare_digest(signature, _sign(secret, payload)):
        raise SignalingError("bad token: signature does not match this server's secret")
    try:
        claims = json.loads(payload)
        token_room = str(claims["room"])
        expires_s = float(claims["exp"])
    except (ValueError, KeyError, TypeError) as exc:
        raise SignalingError("bad token: unreadable payload") from exc
    if token_room != room:
        raise SignalingError(f"bad token: it is for room {token_room!r}, not {room!r}")
    if expires_s <= now_s:
        raise SignalingError(f"token expired {now_s - expires_s:.0f} s ago: ask for a new one")


def load_or_create_secret(path: Path) -> bytes:
    """The server's secret from `path`, creating a random one (mode 0600) if it is missing."""
    try:
        if path.is_file():
            secret = path.read_bytes().strip()
            if len(secret) < 16:
                raise SignalingError(f"{path}: secret is shorter than 16 bytes; delete it to "
                                     "make a new one")
            return secret
        path.parent.mkdir(parents=True, exist_ok=True)
        secret = secrets.token_hex(32).encode("ascii")
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as handle:
            handle.write(secret + b"\n")
        return secret
    except OSError as exc:
        raise SignalingError(f"{path}: cannot read or create the secret ({exc.strerror})") from exc
