"""The protocol's error vocabulary: why a frame is dropped, why a command is refused.

Two kinds of failure exist on the wire (PROTOCOL.md, "Checks"): a frame whose bytes cannot be
trusted is *dropped* silently (`DropReason`: its `seq` may be garbage, so nothing can answer it),
and a frame that arrived intact but cannot be taken is *refused* with a NAK (`NakCode`). The
exceptions share the root `ProtocolError` (a `ValueError`, so callers that only know the standard
library still catch it); the `jacket` layer translates them into `JacketError` at its boundary.
"""

from __future__ import annotations

import enum

__all__ = ["DropReason", "FramingError", "MessageError", "NakCode", "ProtocolError"]


class DropReason(enum.Enum):
    """Why a received frame was dropped without an answer, in the order the checks run."""

    TOO_LONG = "too_long"
    BAD_COBS = "bad_cobs"
    TOO_SHORT = "too_short"
    BAD_CRC = "bad_crc"


class NakCode(enum.IntEnum):
    """The NAK `error` byte: an intact frame the device refuses (it changes nothing)."""

    UNKNOWN_TYPE = 1
    BAD_LENGTH = 2
    BAD_MOTOR = 3
    TOO_MANY_ACTIVE = 4
    ON_TIME_LIMIT = 5
    BAD_VERSION = 6

    @property
    def label(self) -> str:
        """The spec's name for the code, e.g. `bad_length`."""
        return self.name.lower()


class ProtocolError(ValueError):
    """Root of every error the protocol package raises (bad frame, bad field, misuse)."""


class FramingError(ProtocolError):
    """A frame that must be dropped: its bytes cannot be trusted."""

    def __init__(self, reason: DropReason, detail: str = "") -> None:
        self.reason = reason
        super().__init__(f"frame dropped: {reason.value}" + (f" ({detail})" if detail else ""))


class MessageError(ProtocolError):
    """An intact frame that cannot be taken; `seq` is the frame's (None while still unknown)."""

    def __init__(self, code: NakCode, seq: int | None = None, detail: str = "") -> None:
        self.code = code
        self.seq = seq
        where = "" if seq is None else f" (seq {seq})"
        super().__init__(f"frame refused: {code.label}{where}" + (f": {detail}" if detail else ""))
