"""What the jacket link reports: command results, link events, timing and counters.

Frozen values `HostLink` (and through it `JacketDriver`) hands to its caller: a
`CommandResult` for every command (never dropped: an ACK, a NAK, no answer, or not sent), the
events of the link's life (`Connected`, `LinkLost`, `DeviceRebooted`, ...), the `LinkTiming`
it runs with and the `LinkStats` it counts.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from firmware_protocol import AckStatus, Hello, NakCode, Play, Status, Stop

__all__ = [
    "Command",
    "CommandDone",
    "CommandResult",
    "Connected",
    "DeviceRebooted",
    "HandshakeFailed",
    "HoldFailed",
    "LinkEvent",
    "LinkLost",
    "LinkState",
    "LinkStats",
    "LinkTiming",
    "Outcome",
    "StatusReceived",
]

Command = Play | Stop


class LinkState(enum.Enum):
    IDLE = "idle"  # not started, or lost: commands fail at once
    HANDSHAKE = "handshake"  # waiting for HELLO
    READY = "ready"


class Outcome(enum.Enum):
    ACKED = "acked"  # executed (or acknowledged as a duplicate of the executed one)
    REFUSED = "refused"  # NAK: the device changed nothing
    NO_ACK = "no_ack"  # every transmission went unanswered: executed at most once
    DISCONNECTED = "disconnected"  # never sent, or the link was lost while in flight
    SUPERSEDED = "superseded"  # given up on for a STOP of every motor
    EXPIRED = "expired"  # its lease was over before it could be sent


@dataclass(frozen=True)
class CommandResult:
    """What became of one command; `ok` is True only for an ACK."""

    command: Play | Stop
    outcome: Outcome
    seq: int | None = None
    tries: int = 0
    round_trip_ms: float | None = None  # first transmission -> answer
    ack_status: AckStatus | None = None
    nak_code: NakCode | None = None
    detail: str = ""

    @property
    def ok(self) -> bool:
        return self.outcome is Outcome.ACKED

    def describe(self) -> str:
        """One line for logs and the CLI."""
        what = type(self.command).__name__.upper()
        if self.ok:
            status = self.ack_status.name.lower() if self.ack_status is not None else "ok"
            rtt = f" in {self.round_trip_ms:.2f} ms" if self.round_trip_ms is not None else ""
            return f"{what} seq {self.seq}: {status}{rtt}"
        if self.outcome is Outcome.REFUSED and self.nak_code is not None:
            return f"{what} seq {self.seq}: refused ({self.nak_code.label})"
        return f"{what}: {self.outcome.value}" + (f" ({self.detail})" if self.detail else "")


@dataclass(frozen=True)
class LinkTiming:
    """The driver's timing (JacketSettings gives the first three)."""

    ack_timeout_ms: float = 20.0
    tries: int = 3
    hello_timeout_ms: float = 3000.0
    ping_interval_ms: float = 150.0
    hello_retry_ms: float = 100.0  # first HELLO request repeat; doubles up to hello_retry_max_ms
    hello_retry_max_ms: float = 800.0
    silence_ms: float = 1000.0  # no intact frame from the device for this long: link lost
    #: A command is never retransmitted later than this after its first transmission
    #: (default: the last retry's time + 5 ms, at least 45). With the lease shortened by the
    #: time it waited before that, no motor runs past issue time + lease + 50 ms, however
    #: late the driver's thread gets to run.
    max_delay_ms: float | None = None

    @property
    def send_deadline_ms(self) -> float:
        if self.max_delay_ms is not None:
            return self.max_delay_ms
        return max(45.0, (self.tries - 1) * self.ack_timeout_ms + 5.0)


@dataclass
class LinkStats:
    """Counters since the link object was made (across reconnects)."""

    frames_sent: int = 0
    retransmissions: int = 0
    frames_received: int = 0
    frames_bad: int = 0
    stale_answers: int = 0
    commands_ok: int = 0
    commands_failed: int = 0
    handshakes: int = 0
    reboots_seen: int = 0
    on_time_refusals: int = 0


@dataclass(frozen=True)
class Connected:
    hello: Hello


@dataclass(frozen=True)
class HandshakeFailed:
    reason: str


@dataclass(frozen=True)
class LinkLost:
    reason: str


@dataclass(frozen=True)
class DeviceRebooted:
    """An unsolicited HELLO (seq 0): the board reset; every motor is off."""

    hello: Hello


@dataclass(frozen=True)
class CommandDone:
    ticket: int
    result: CommandResult


@dataclass(frozen=True)
class HoldFailed:
    """A hold's PLAY (set or renew) failed; the link keeps trying while the hold exists."""

    result: CommandResult


@dataclass(frozen=True)
class StatusReceived:
    ticket: int
    status: Status


LinkEvent = (
    Connected | HandshakeFailed | LinkLost | DeviceRebooted | CommandDone | HoldFailed
    | StatusReceived
)
