"""Frames on the wire: build them, check them, and cut a byte stream into them.

A frame is `ver_type, seq, payload, crc16` (PROTOCOL.md, "Framing"), COBS-encoded and followed
by 0x00. `encode_frame` builds one; `decode_frame` checks one encoded segment in the spec's order
(size, COBS, length, CRC, then version, type and payload length) and raises `FramingError` (drop)
or `MessageError` (NAK, with the frame's trusted `seq`). `FrameDecoder` is the incremental part,
kept apart from any port like pyserial's Packetizer: `feed(bytes)` returns the frames and errors
completed by those bytes, refuses to buffer more than `MAX_ENCODED` bytes of one segment, ignores
empty segments (a leading flush 0x00) and resynchronises at the next 0x00.
"""

from __future__ import annotations

from dataclasses import dataclass

from .cobs import cobs_decode, cobs_encode
from .crc import frame_crc
from .errors import DropReason, FramingError, MessageError, NakCode, ProtocolError
from .messages import MESSAGE_CLASSES, PROTOCOL_VERSION, Direction, Message

__all__ = [
    "MAX_ENCODED",
    "MAX_FRAME",
    "MAX_WIRE",
    "MIN_FRAME",
    "DecodedFrame",
    "FrameDecoder",
    "FrameError",
    "decode_frame",
    "encode_frame",
    "encode_raw",
]

#: Shortest decoded frame: ver_type, seq, crc (2).
MIN_FRAME = 4
#: Longest decoded frame; the payload is at most MAX_FRAME - 4 = 28 bytes.
MAX_FRAME = 32
#: Longest COBS segment (one overhead byte for frames under 254 bytes), delimiter excluded.
MAX_ENCODED = MAX_FRAME + 1
#: Longest frame on the wire, delimiter included.
MAX_WIRE = MAX_ENCODED + 1


@dataclass(frozen=True)
class DecodedFrame:
    """A frame that passed every check: the sender's `seq` and the parsed message."""

    seq: int
    message: Message


@dataclass(frozen=True)
class FrameError:
    """A segment that did not give a message (a value, not an exception: `feed` returns it).

    `reason` is a `DropReason` (answer nothing: `seq` is None) or a `NakCode` (the frame was
    intact, `seq` is trusted, a device answers NAK(seq, reason)). `frame` is the decoded frame
    (ver_type .. crc) when COBS decoding got that far, else empty.
    """

    reason: DropReason | NakCode
    seq: int | None = None
    frame: bytes = b""

    @property
    def dropped(self) -> bool:
        """True when the frame must be dropped silently (not NAKed)."""
        return isinstance(self.reason, DropReason)


def encode_raw(ver_type: int, seq: int, payload: bytes) -> bytes:
    """COBS + delimiter for any header and payload, unchecked (tests and vectors use it)."""
    body = bytes((ver_type & 0xFF, seq & 0xFF)) + bytes(payload)
    crc = frame_crc(body)
    return cobs_encode(body + bytes((crc & 0xFF, crc >> 8))) + b"\x00"


def encode_frame(message: Message, seq: int) -> bytes:
    """The wire bytes of `message` with sequence number `seq`: COBS, then one 0x00."""
    if not isinstance(seq, int) or not 0 <= seq <= 0xFF:
        raise ProtocolError(f"seq must be 0..255, got {seq!r}")
    payload = bytes(message)
    if len(payload) > MAX_FRAME - MIN_FRAME:
        raise ProtocolError(f"payload of {len(payload)} bytes exceeds {MAX_FRAME - MIN_FRAME}")
    return encode_raw((PROTOCOL_VERSION << 4) | int(message.TYPE), seq, payload)


def decode_frame(segment: bytes, direction: Direction) -> DecodedFrame:
    """Check one COBS segment (the bytes before a 0x00) sent in `direction`.

    Raises `FramingError` for a drop and `MessageError` (with `seq`) for a NAK; the checks run
    in PROTOCOL.md's order, so the first failing one names the error.
    """
    if len(segment) > MAX_ENCODED:
        raise FramingError(DropReason.TOO_LONG, f"{len(segment)} encoded bytes")
    frame = cobs_decode(segment)
    if len(frame) < MIN_FRAME:
        raise FramingError(DropReason.TOO_SHORT, f"{len(frame)} bytes")
    if len(frame) > MAX_FRAME:  # unreachable for canonical COBS; kept for any decoder change
        raise FramingError(DropReason.TOO_LONG, f"{len(frame)} bytes")
    body, crc = frame[:-2], frame[-2] | (frame[-1] << 8)
    if frame_crc(body) != crc:
        raise FramingError(DropReason.BAD_CRC, f"got 0x{crc:04X}, want 0x{frame_crc(body):04X}")
    ver_type, seq, payload = body[0], body[1], body[2:]
    if ver_type >> 4 != PROTOCOL_VERSION:
        raise MessageError(NakCode.BAD_VERSION, seq, f"version {ver_type >> 4}")
    cls = MESSAGE_CLASSES.get((direction, ver_type & 0x0F))
    if cls is None:
        raise MessageError(NakCode.UNKNOWN_TYPE, seq, f"type 0x{ver_type & 0x0F:X}")
    try:
        message = cls.parse(payload)
    except MessageError as exc:
        raise MessageError(exc.code, seq, str(exc)) from None
    return DecodedFrame(seq, message)


class FrameDecoder:
    """Incremental receiver for one direction; holds at most `MAX_ENCODED` bytes."""

    def __init__(self, direction: Direction) -> None:
        self.direction = direction
        self._buffer = bytearray()
        self._discarding = False

    @property
    def pending(self) -> int:
        """Bytes of an unfinished segment held (0 while discarding an overlong one)."""
        return len(self._buffer)

    def reset(self) -> None:
        """Forget a half-received segment (e.g. after reopening the port)."""
        self._buffer.clear()
        self._discarding = False

    def feed(self, data: bytes) -> list[DecodedFrame | FrameError]:
        """Take received bytes; return what the 0x00 delimiters among them completed."""
        out: list[DecodedFrame | FrameError] = []
        for byte in data:
            if byte == 0:
                if not self._discarding and self._buffer:
                    out.append(self._decode(bytes(self._buffer)))
                self._buffer.clear()
                self._discarding = False
            elif self._discarding:
                continue
            elif len(self._buffer) == MAX_ENCODED:
                # Reported once, when the first byte that cannot fit arrives; then skip to 0x00.
                out.append(FrameError(DropReason.TOO_LONG))
                self._buffer.clear()
                self._discarding = True
            else:
                self._buffer.append(byte)
        return out

    def _decode(self, segment: bytes) -> DecodedFrame | FrameError:
        try:
            return decode_frame(segment, self.direction)
        except FramingError as exc:
            frame = b""
            if exc.reason in (DropReason.TOO_SHORT, DropReason.BAD_CRC):
                frame = cobs_decode(segment)
            return FrameError(exc.reason, None, frame)
        except MessageError as exc:
            return FrameError(exc.code, exc.seq, cobs_decode(segment))
