"""The message set of protocol version 1 as frozen dataclasses with `parse` / `__bytes__`.

Each class owns one (direction, type) pair of PROTOCOL.md's message table: `parse(payload)`
checks the payload length for the type (`NakCode.BAD_LENGTH` otherwise) and `bytes(message)` is
the payload again, little-endian. Constructing a message checks every field's range, so nothing
unsendable is built; values that are legal on the wire but wrong for a particular device (a motor
index past `motor_count`) are the device's to refuse, not the codec's. Type 0x1 is HELLO in both
directions (empty = the host's request), which is why the registry is keyed by direction.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import ClassVar, Self

from .errors import MessageError, NakCode, ProtocolError

__all__ = [
    "ALL_MOTORS",
    "MAX_MOTORS",
    "MAX_PAIRS",
    "MAX_TOKEN_BYTES",
    "MESSAGE_CLASSES",
    "PROTOCOL_VERSION",
    "Ack",
    "AckStatus",
    "Direction",
    "Hello",
    "HelloRequest",
    "Message",
    "MessageType",
    "MotorIntensity",
    "Nak",
    "Ping",
    "Play",
    "Pong",
    "ResetCause",
    "Status",
    "StatusRequest",
    "Stop",
]

PROTOCOL_VERSION = 1
#: STOP's motor value meaning "every motor".
ALL_MOTORS = 0xFF
#: Pairs one PLAY carries at most.
MAX_PAIRS = 12
#: Longest PING/PONG token.
MAX_TOKEN_BYTES = 4
#: Most motors a device may have (STATUS's `active_mask` is 16 bits).
MAX_MOTORS = 16


class Direction(enum.Enum):
    """Who sends the frame: the host (driver) to the device (jacket), or back."""

    TO_DEVICE = "to_device"
    TO_HOST = "to_host"


class MessageType(enum.IntEnum):
    """The low nibble of `ver_type`."""

    HELLO = 0x1
    PING = 0x2
    PONG = 0x3
    PLAY = 0x4
    STOP = 0x5
    ACK = 0x6
    NAK = 0x7
    STATUS_REQUEST = 0x8
    STATUS = 0x9


class AckStatus(enum.IntEnum):
    """ACK `status`."""

    EXECUTED = 0
    DUPLICATE = 1
    CLAMPED = 2


class ResetCause(enum.IntFlag):
    """HELLO `reset_cause`: the ATmega328P's MCUSR bits (several may be set)."""

    POWER_ON = 0x01
    EXTERNAL = 0x02
    BROWN_OUT = 0x04
    WATCHDOG = 0x08


def _check_uint(name: str, value: int, bits: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < (1 << bits):
        raise ProtocolError(f"{name} must be an integer 0..{(1 << bits) - 1}, got {value!r}")


def _check_length(payload: bytes, expected: int, what: str) -> None:
    if len(payload) != expected:
        raise MessageError(
            NakCode.BAD_LENGTH, None, f"{what} takes {expected} bytes, got {len(payload)}"
        )


class Message:
    """Base of every message: `TYPE` and `DIRECTION` say where it sits in the table."""

    TYPE: ClassVar[MessageType]
    DIRECTION: ClassVar[Direction]

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        raise NotImplementedError

    def __bytes__(self) -> bytes:
        raise NotImplementedError


class _Empty(Message):
    @classmethod
    def parse(cls, payload: bytes) -> Self:
        _check_length(payload, 0, cls.__name__)
        return cls()

    def __bytes__(self) -> bytes:
        return b""


@dataclass(frozen=True)
class HelloRequest(_Empty):
    """Host -> device: "send your HELLO" (also starts a new session: see PROTOCOL.md)."""

    TYPE: ClassVar[MessageType] = MessageType.HELLO
    DIRECTION: ClassVar[Direction] = Direction.TO_DEVICE


@dataclass(frozen=True)
class Hello(Message):
    """Device -> host at boot and on request: what the firmware is and what it allows."""

    fw_major: int
    fw_minor: int
    protocol: int
    motor_count: int
    max_lease_ms: int
    link_watchdog_ms: int
    max_active: int
    reset_cause: int
    max_on_ms: int

    TYPE: ClassVar[MessageType] = MessageType.HELLO
    DIRECTION: ClassVar[Direction] = Direction.TO_HOST
    _FORMAT: ClassVar[struct.Struct] = struct.Struct("<BBBBHHBBH")
    _BITS: ClassVar[tuple[int, ...]] = (8, 8, 8, 8, 16, 16, 8, 8, 16)

    def __post_init__(self) -> None:
        for (name, value), bits in zip(vars(self).items(), self._BITS, strict=True):
            _check_uint(name, value, bits)

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        _check_length(payload, cls._FORMAT.size, "HELLO")
        return cls(*cls._FORMAT.unpack(payload))

    def __bytes__(self) -> bytes:
        return self._FORMAT.pack(*vars(self).values())


class _Token(Message):
    token: bytes

    def __post_init__(self) -> None:
        if not isinstance(self.token, bytes) or len(self.token) > MAX_TOKEN_BYTES:
            raise ProtocolError(f"token must be 0..{MAX_TOKEN_BYTES} bytes, got {self.token!r}")

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        if len(payload) > MAX_TOKEN_BYTES:
            raise MessageError(
                NakCode.BAD_LENGTH, None, f"token takes 0..4 bytes, got {len(payload)}"
            )
        return cls(bytes(payload))  # type: ignore[call-arg]

    def __bytes__(self) -> bytes:
        return self.token


@dataclass(frozen=True)
class Ping(_Token):
    """Host -> device: keeps the link watchdog fed; answered by PONG with the same token."""

    token: bytes = b""

    TYPE: ClassVar[MessageType] = MessageType.PING
    DIRECTION: ClassVar[Direction] = Direction.TO_DEVICE


@dataclass(frozen=True)
class Pong(_Token):
    """Device -> host: the PING's token, in a frame carrying the PING's `seq`."""

    token: bytes = b""

    TYPE: ClassVar[MessageType] = MessageType.PONG
    DIRECTION: ClassVar[Direction] = Direction.TO_HOST


@dataclass(frozen=True)
class MotorIntensity:
    """One PLAY pair: motor index and intensity 0..255 (0 = off)."""

    motor: int
    intensity: int

    def __post_init__(self) -> None:
        _check_uint("motor", self.motor, 8)
        _check_uint("intensity", self.intensity, 8)


@dataclass(frozen=True)
class Play(Message):
    """Host -> device: run each listed motor at its intensity for `lease_ms` from now."""

    lease_ms: int
    pairs: tuple[MotorIntensity, ...]

    TYPE: ClassVar[MessageType] = MessageType.PLAY
    DIRECTION: ClassVar[Direction] = Direction.TO_DEVICE

    def __post_init__(self) -> None:
        _check_uint("lease_ms", self.lease_ms, 16)
        if not isinstance(self.pairs, tuple) or not 1 <= len(self.pairs) <= MAX_PAIRS:
            raise ProtocolError(f"PLAY takes a tuple of 1..{MAX_PAIRS} pairs, got {self.pairs!r}")
        if not all(isinstance(pair, MotorIntensity) for pair in self.pairs):
            raise ProtocolError("PLAY pairs must be MotorIntensity values")

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        count, odd = divmod(len(payload) - 2, 2)
        if len(payload) < 2 or odd or not 1 <= count <= MAX_PAIRS:
            raise MessageError(
                NakCode.BAD_LENGTH, None, f"PLAY takes 2 + 2*(1..12) bytes, got {len(payload)}"
            )
        (lease_ms,) = struct.unpack_from("<H", payload)
        pairs = tuple(MotorIntensity(payload[i], payload[i + 1]) for i in range(2, len(payload), 2))
        return cls(lease_ms, pairs)

    def __bytes__(self) -> bytes:
        body = bytearray(struct.pack("<H", self.lease_ms))
        for pair in self.pairs:
            body += bytes((pair.motor, pair.intensity))
        return bytes(body)


class _OneByte(Message):
    _NAME: ClassVar[str]

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        _check_length(payload, 1, cls._NAME)
        return cls(payload[0])  # type: ignore[call-arg]


@dataclass(frozen=True)
class Stop(_OneByte):
    """Host -> device: end one motor's lease now, or every motor's (`ALL_MOTORS`)."""

    motor: int

    TYPE: ClassVar[MessageType] = MessageType.STOP
    DIRECTION: ClassVar[Direction] = Direction.TO_DEVICE
    _NAME: ClassVar[str] = "STOP"

    def __post_init__(self) -> None:
        _check_uint("motor", self.motor, 8)

    def __bytes__(self) -> bytes:
        return bytes((self.motor,))


class _SeqAndCode(Message):
    seq: int
    _NAME: ClassVar[str]

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        _check_length(payload, 2, cls._NAME)
        return cls(payload[0], payload[1])  # type: ignore[call-arg]

    def __bytes__(self) -> bytes:
        return bytes(vars(self).values())

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            _check_uint(name, value, 8)


@dataclass(frozen=True)
class Ack(_SeqAndCode):
    """Device -> host: the command with `seq` was taken; `status` is an `AckStatus` value."""

    seq: int
    status: int

    TYPE: ClassVar[MessageType] = MessageType.ACK
    DIRECTION: ClassVar[Direction] = Direction.TO_HOST
    _NAME: ClassVar[str] = "ACK"


@dataclass(frozen=True)
class Nak(_SeqAndCode):
    """Device -> host: the frame with `seq` was refused; `error` is a `NakCode` value."""

    seq: int
    error: int

    TYPE: ClassVar[MessageType] = MessageType.NAK
    DIRECTION: ClassVar[Direction] = Direction.TO_HOST
    _NAME: ClassVar[str] = "NAK"


@dataclass(frozen=True)
class StatusRequest(_Empty):
    """Host -> device: "send your STATUS"."""

    TYPE: ClassVar[MessageType] = MessageType.STATUS_REQUEST
    DIRECTION: ClassVar[Direction] = Direction.TO_DEVICE


@dataclass(frozen=True)
class Status(Message):
    """Device -> host: uptime, running motors and link counters (diagnostics)."""

    uptime_ms: int
    active_mask: int
    rx_ok: int
    rx_bad: int
    last_seq: int

    TYPE: ClassVar[MessageType] = MessageType.STATUS
    DIRECTION: ClassVar[Direction] = Direction.TO_HOST
    _FORMAT: ClassVar[struct.Struct] = struct.Struct("<IHHHB")
    _BITS: ClassVar[tuple[int, ...]] = (32, 16, 16, 16, 8)

    def __post_init__(self) -> None:
        for (name, value), bits in zip(vars(self).items(), self._BITS, strict=True):
            _check_uint(name, value, bits)

    @classmethod
    def parse(cls, payload: bytes) -> Self:
        _check_length(payload, cls._FORMAT.size, "STATUS")
        return cls(*cls._FORMAT.unpack(payload))

    def __bytes__(self) -> bytes:
        return self._FORMAT.pack(*vars(self).values())


#: (direction, type nibble) -> message class: what a receiver on that side accepts.
MESSAGE_CLASSES: dict[tuple[Direction, int], type[Message]] = {
    (cls.DIRECTION, int(cls.TYPE)): cls
    for cls in (HelloRequest, Hello, Ping, Pong, Play, Stop, Ack, Nak, StatusRequest, Status)
}
