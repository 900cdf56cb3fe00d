"""The `haptics/1` data-channel schema: `hello`, `touch` and `stop`, validated both ways.

Every message is one JSON object of at most 1 KiB with `"schema": "haptics/1"` and a `type`.
`hello` carries the sender's capabilities (jacket present, its layout and boxes, the wearer's caps,
the consent state); `touch` carries one touch sample (`seq`, `phase` down/move/up, the body `box`
hit or null, the position in the frame `fx, fy` and in the box `bx, by`, all in 0..1, the
requested `intensity` 0..255 and `lease_ms`, and the toucher's `t_ms`); `stop` ends every
activation; `layout` lets a wearer share the body boxes found on its own outgoing video (a
browser toucher has no face detector), each box as `[id, x, y, w, h]` in 0..1 of the frame.
`decode` turns untrusted text into one of the frozen dataclasses or raises
`MessageError` with the reason; values that are well-formed but greedy (intensity 255, a 60 s
lease) pass here and are clamped by the wearer's policy.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Literal

from hapticchat.errors import CallError

__all__ = [
    "MAX_MESSAGE_BYTES",
    "MAX_WIRE_LEASE_MS",
    "SCHEMA",
    "Consent",
    "HapticMessage",
    "Hello",
    "LayoutBox",
    "LayoutShare",
    "MessageError",
    "Phase",
    "Stop",
    "Touch",
    "decode",
    "encode",
]

SCHEMA = "haptics/1"
MAX_MESSAGE_BYTES = 1024
MAX_WIRE_LEASE_MS = 600_000
MAX_BOX_ID = 255

Phase = Literal["down", "move", "up"]
Consent = Literal["ask", "granted", "denied", "muted"]


class MessageError(CallError):
    """An incoming data-channel message that is not valid `haptics/1`."""


@dataclass(frozen=True)
class Hello:
    jacket: bool
    layout: str = ""
    boxes: tuple[int, ...] = ()
    max_intensity: float = 1.0
    max_lease_ms: int = 1000
    consent: Consent = "ask"


@dataclass(frozen=True)
class Touch:
    seq: int
    phase: Phase
    box: int | None
    fx: float
    fy: float
    bx: float = 0.5
    by: float = 0.5
    intensity: float = 1.0  # 0.0..1.0 here, 0..255 on the wire
    lease_ms: int = 300
    t_ms: float = 0.0


@dataclass(frozen=True)
class Stop:
    seq: int
    reason: str = ""


@dataclass(frozen=True)
class LayoutBox:
    id: int
    x: float
    y: float
    w: float
    h: float


@dataclass(frozen=True)
class LayoutShare:
    boxes: tuple[LayoutBox, ...]
    t_ms: float = 0.0


HapticMessage = Hello | Touch | Stop | LayoutShare
MAX_LAYOUT_BOXES = 50


def _wire_intensity(value: float) -> int:
    return max(0, min(255, round(value * 255)))


def encode(message: HapticMessage) -> str:
    """Compact JSON for the data channel."""
    out: dict[str, Any] = {"schema": SCHEMA}
    if isinstance(message, Hello):
        out.update(type="hello", jacket=message.jacket, layout=message.layout,
                   boxes=list(message.boxes), max_intensity=_wire_intensity(message.max_intensity),
                   max_lease_ms=message.max_lease_ms, consent=message.consent)
    elif isinstance(message, Touch):
        out.update(type="touch", seq=message.seq, phase=message.phase, box=message.box,
                   fx=round(message.fx, 4), fy=round(message.fy, 4), bx=round(message.bx, 4),
                   by=round(message.by, 4), intensity=_wire_intensity(message.intensity),
                   lease_ms=message.lease_ms, t_ms=round(message.t_ms, 3))
    elif isinstance(message, LayoutShare):
        out.update(type="layout", t_ms=round(message.t_ms, 1),
                   boxes=[[b.id, round(b.x, 4), round(b.y, 4), round(b.w, 4), round(b.h, 4)]
                          for b in message.boxes])
    else:
        out.update(type="stop", seq=message.seq, reason=message.reason)
    return json.dumps(out, separators=(",", ":"))


def _int(data: dict[str, Any], key: str, lo: int, hi: int) -> int:
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise MessageError(f"{key}: expected an integer {lo}..{hi}, got {value!r}")
    return value


def _unit(data: dict[str, Any], key: str, default: float | None = None) -> float:
    value = data.get(key, default)
    if (isinstance(value, bool) or not isinstance(value, int | float)
            or not math.isfinite(value) or not 0.0 <= value <= 1.0):
        raise MessageError(f"{key}: expected a number 0..1, got {value!r}")
    return float(value)


def decode(raw: str | bytes) -> HapticMessage:
    """Validate one incoming message; raises `MessageError` saying what is wrong."""
    size = len(raw) if isinstance(raw, bytes) else len(raw.encode("utf-8"))
    if size > MAX_MESSAGE_BYTES:
        raise MessageError(f"too large: {size} bytes > {MAX_MESSAGE_BYTES}")
    try:
        data = json.loads(raw)
    except (ValueError, UnicodeDecodeError) as exc:
        raise MessageError("malformed: not JSON") from exc
    if not isinstance(data, dict):
        raise MessageError("malformed: not a JSON object")
    if data.get("schema") != SCHEMA:
        raise MessageError(f"schema: expected {SCHEMA!r}, got {data.get('schema')!r}")
    kind = data.get("type")
    if kind == "touch":
        phase = data.get("phase")
        if phase not in ("down", "move", "up"):
            raise MessageError(f"phase: expected down/move/up, got {phase!r}")
        box = data.get("box")
        if box is not None:
            box = _int(data, "box", 0, MAX_BOX_ID)
        t_ms = data.get("t_ms", 0.0)
        if isinstance(t_ms, bool) or not isinstance(t_ms, int | float) or not math.isfinite(t_ms):
            raise MessageError(f"t_ms: expected a number, got {t_ms!r}")
        return Touch(seq=_int(data, "seq", 0, 2**53), phase=phase, box=box,
                     fx=_unit(data, "fx"), fy=_unit(data, "fy"),
                     bx=_unit(data, "bx", 0.5), by=_unit(data, "by", 0.5),
                     intensity=_int(data, "intensity", 0, 255) / 255.0,
                     lease_ms=_int(data, "lease_ms", 0, MAX_WIRE_LEASE_MS), t_ms=float(t_ms))
    if kind == "stop":
        reason = data.get("reason", "")
        if not isinstance(reason, str):
            raise MessageError("reason: expected a string")
        return Stop(seq=_int(data, "seq", 0, 2**53), reason=reason[:100])
    if kind == "hello":
        jacket = data.get("jacket")
        if not isinstance(jacket, bool):
            raise MessageError(f"jacket: expected true/false, got {jacket!r}")
        layout = data.get("layout", "")
        boxes = data.get("boxes", [])
        if not isinstance(layout, str):
            raise MessageError("layout: expected a string")
        if not isinstance(boxes, list) or not all(
                isinstance(b, int) and not isinstance(b, bool) and 0 <= b <= MAX_BOX_ID
                for b in boxes):
            raise MessageError("boxes: expected a list of box ids 0..255")
        consent = data.get("consent", "ask")
        if consent not in ("ask", "granted", "denied", "muted"):
            raise MessageError(f"consent: unknown state {consent!r}")
        return Hello(jacket=jacket, layout=layout[:100], boxes=tuple(boxes),
                     max_intensity=_int(data, "max_intensity", 0, 255) / 255.0,
                     max_lease_ms=_int(data, "max_lease_ms", 0, MAX_WIRE_LEASE_MS),
                     consent=consent)
    if kind == "layout":
        return _decode_layout(data)
    raise MessageError(f"type: expected hello/touch/stop/layout, got {kind!r}")


def _decode_layout(data: dict[str, Any]) -> LayoutShare:
    boxes = data.get("boxes")
    if not isinstance(boxes, list) or len(boxes) > MAX_LAYOUT_BOXES:
        raise MessageError(f"boxes: expected a list of at most {MAX_LAYOUT_BOXES} boxes")
    out = []
    for item in boxes:
        if not isinstance(item, list) or len(item) != 5:
            raise MessageError("boxes: each box is [id, x, y, w, h]")
        row = dict(zip(("id", "x", "y", "w", "h"), item, strict=True))
        out.append(LayoutBox(_int(row, "id", 0, MAX_BOX_ID), _unit(row, "x"), _unit(row, "y"),
                             _unit(row, "w"), _unit(row, "h")))
    t_ms = data.get("t_ms", 0.0)
    if isinstance(t_ms, bool) or not isinstance(t_ms, int | float) or not math.isfinite(t_ms):
        raise MessageError(f"t_ms: expected a number, got {t_ms!r}")
    return LayoutShare(tuple(out), float(t_ms))
