"""The page <-> server wire format (JSON text messages and binary frame packets).

A frame travels as one binary WebSocket message: the magic `HCF1`, a big-endian uint32 header
length, a UTF-8 JSON header (sequence number, frame size, capture time, the layout's boxes) and
the JPEG bytes, so the overlay can never be drawn over another frame than its own. Everything
the page sends is a small JSON object; `parse_page_message` validates it into a `PageMessage`
and raises `ValueError` for anything else (the server counts and drops those).
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import cv2

from hapticchat.ui.view import Overlay, ViewFrame

__all__ = [
    "MAGIC",
    "MAX_PAGE_MESSAGE_BYTES",
    "PageMessage",
    "encode_frame",
    "parse_page_message",
]

MAGIC = b"HCF1"
MAX_PAGE_MESSAGE_BYTES = 4096
_KINDS = frozenset({"hello", "ack", "touch", "control"})
_PHASES = frozenset({"down", "move", "up"})
_SOURCES = frozenset({"mouse", "touch", "script"})


def encode_frame(seq: int, frame: ViewFrame, overlay: Overlay | None, *,
                 jpeg_quality: int = 80) -> bytes:
    """One frame packet: header with the frame's own layout, then the JPEG."""
    height_px, width_px = frame.image.shape[:2]
    ok, jpeg = cv2.imencode(".jpg", frame.image, [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality])
    if not ok:
        raise ValueError("JPEG encoding failed")
    header = json.dumps({
        "seq": seq, "index": frame.index, "t_ms": frame.t_ms,
        "width_px": width_px, "height_px": height_px,
        "boxes": None if overlay is None else overlay.to_json(),
        "held": overlay is not None and overlay.held,
    }, separators=(",", ":")).encode()
    return MAGIC + struct.pack(">I", len(header)) + header + jpeg.tobytes()


@dataclass(frozen=True)
class PageMessage:
    """A validated message from the page.

    `kind` is hello (the view size), ack (frame `seq` drawn), touch (`phase`, `x_px`, `y_px`,
    the view size, the `seq` of the frame on screen, `source`) or control (`name` and `value`:
    a button, the mute toggle, the consent answer).
    """

    kind: str
    view_w_px: float = 0.0
    view_h_px: float = 0.0
    seq: int = 0
    phase: str = ""
    x_px: float = 0.0
    y_px: float = 0.0
    source: str = "mouse"
    name: str = ""
    value: str | float | bool | None = None


def _number(data: Mapping[str, Any], key: str, *, positive: bool = False) -> float:
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{key}: expected a finite number")
    if positive and value <= 0:
        raise ValueError(f"{key}: expected a positive number")
    return float(value)


def _seq(data: Mapping[str, Any]) -> int:
    value = data.get("seq", 0)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError("seq: expected a non-negative integer")
    return value


def parse_page_message(text: str) -> PageMessage:
    if len(text) > MAX_PAGE_MESSAGE_BYTES:
        raise ValueError("message too long")
    data = json.loads(text)
    if not isinstance(data, dict) or data.get("type") not in _KINDS:
        raise ValueError("expected an object with a known type")
    kind = str(data["type"])
    if kind == "ack":
        return PageMessage(kind, seq=_seq(data))
    if kind == "control":
        name, value = data.get("name"), data.get("value")
        if not isinstance(name, str) or not name or len(name) > 40:
            raise ValueError("name: expected a short string")
        if value is not None and not isinstance(value, str | int | float | bool):
            raise ValueError("value: expected a scalar")
        return PageMessage(kind, name=name, value=value)
    view_w, view_h = _number(data, "vw", positive=True), _number(data, "vh", positive=True)
    if kind == "hello":
        return PageMessage(kind, view_w, view_h)
    phase, source = data.get("phase"), data.get("source", "mouse")
    if phase not in _PHASES or source not in _SOURCES:
        raise ValueError("touch: bad phase or source")
    return PageMessage(kind, view_w, view_h, _seq(data), str(phase),
                       _number(data, "x"), _number(data, "y"), str(source))
