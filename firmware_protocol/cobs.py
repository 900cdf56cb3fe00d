"""Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): frames without 0x00 inside.

COBS replaces every 0x00 of a frame with the distance to the next one, so 0x00 can delimit
frames on the wire and a receiver that lost sync recovers at the next 0x00. Overhead is one byte
per started 254 bytes, i.e. exactly one byte for this protocol's frames (at most 32 bytes). The
decoder is strict: a code byte of 0x00, a block that runs past the end, or a 0x00 inside a block
is `DropReason.BAD_COBS`.
"""

from __future__ import annotations

from .errors import DropReason, FramingError

__all__ = ["cobs_decode", "cobs_encode"]


def cobs_encode(data: bytes) -> bytes:
    """Encode `data`; the result has no 0x00 and no delimiter (the caller appends it)."""
    out = bytearray()
    block = bytearray()
    for index, byte in enumerate(data):
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
            continue
        block.append(byte)
        # A full block (code 0xFF) carries no implied zero; start a new one only if data follows.
        if len(block) == 254:
            out.append(0xFF)
            out += block
            block.clear()
            if index == len(data) - 1:
                return bytes(out)
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    """Decode one COBS block sequence (the bytes between two delimiters)."""
    out = bytearray()
    index = 0
    while index < len(data):
        code = data[index]
        if code == 0:
            raise FramingError(DropReason.BAD_COBS, f"code byte 0x00 at offset {index}")
        end = index + code
        if end > len(data):
            raise FramingError(DropReason.BAD_COBS, f"block at offset {index} runs past the end")
        block = data[index + 1 : end]
        if 0 in block:
            raise FramingError(DropReason.BAD_COBS, "0x00 inside a block")
        out += block
        index = end
        if code != 0xFF and index < len(data):
            out.append(0)
    return bytes(out)
