"""The host side of the jacket protocol as a pure state machine: bytes and time in, bytes out.

`HostLink` owns everything the driver decides (PROTOCOL.md, "Sequence numbers" and
"Semantics"): the handshake (a flush 0x00 and HELLO requests with backoff until a HELLO
arrives), the command counter, at most one command in flight, retransmission of the very same
frame after `ack_timeout_ms` up to `tries` transmissions, matching ACK/NAK by `seq`, PINGs when
idle, held activations renewed before their lease ends (`hold`/`release`), and noticing a
silent device. It never touches a port or a clock: the caller passes `t_ms` to `start`,
`receive`, `submit` and `poll`, writes `take_output()` to the port and handles `take_events()`.
So the threaded `JacketDriver` and the virtual-time tests run exactly the same logic.
"""

from __future__ import annotations

import enum
from collections import deque
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from typing import TypeVar

from firmware_protocol import (
    ALL_MOTORS,
    MAX_PAIRS,
    Ack,
    AckStatus,
    DecodedFrame,
    Direction,
    FrameDecoder,
    Hello,
    HelloRequest,
    MotorIntensity,
    Nak,
    NakCode,
    Ping,
    Play,
    Status,
    StatusRequest,
    Stop,
    encode_frame,
)

from .results import (
    Command,
    CommandDone,
    CommandResult,
    Connected,
    DeviceRebooted,
    HandshakeFailed,
    HoldFailed,
    LinkEvent,
    LinkLost,
    LinkState,
    LinkStats,
    LinkTiming,
    Outcome,
    StatusReceived,
)

__all__ = [
    "Command",
    "CommandDone",
    "CommandResult",
    "Connected",
    "DeviceRebooted",
    "HandshakeFailed",
    "HoldFailed",
    "HostLink",
    "LinkEvent",
    "LinkLost",
    "LinkState",
    "LinkStats",
    "LinkTiming",
    "Outcome",
    "StatusReceived",
]

_E = TypeVar("_E", bound=enum.IntEnum)
_HOLD_TICKET = -1  # the ticket of hold-sync commands (their results go out as HoldFailed)


@dataclass
class _InFlight:
    ticket: int
    command: Command
    seq: int
    frame: bytes
    first_sent_ms: float
    last_sent_ms: float
    tries: int = 1
    hold_motors: frozenset[int] | None = None  # set for hold syncs: the motors it leaves on


@dataclass
class _Hold:
    levels: dict[int, int]
    lease_ms: int


@dataclass
class _Holds:
    """Held activations and what the device was last told about them."""

    holds: dict[Hashable, _Hold] = field(default_factory=dict)
    on_device: frozenset[int] = frozenset()
    dirty: bool = False
    renew_at_ms: float | None = None
    # Host-side estimates per running motor (device times are later by at most the
    # transmission delay): when it came on (for the on-time cap) and when its lease ends.
    on_since_ms: dict[int, float] = field(default_factory=dict)
    lease_end_ms: dict[int, float] = field(default_factory=dict)

    def forget_device(self) -> None:
        """The device runs nothing (lost link, reboot): set every hold again."""
        self.on_device = frozenset()
        self.on_since_ms.clear()
        self.lease_end_ms.clear()
        self.dirty = bool(self.holds)

    def desired(self) -> tuple[dict[int, int], int]:
        levels: dict[int, int] = {}
        for hold in self.holds.values():
            for motor, level in hold.levels.items():
                levels[motor] = max(levels.get(motor, 0), level)
        lease_ms = min((h.lease_ms for h in self.holds.values()), default=0)
        return {m: v for m, v in levels.items() if v > 0}, lease_ms


class HostLink:
    """The driver's protocol logic; every method takes the caller's `t_ms`."""

    def __init__(self, timing: LinkTiming | None = None) -> None:
        self.timing = timing or LinkTiming()
        self.stats = LinkStats()
        self.state = LinkState.IDLE
        self.hello: Hello | None = None
        self._decoder = FrameDecoder(Direction.TO_HOST)
        self._out = bytearray()
        self._events: list[LinkEvent] = []
        self._queue: deque[tuple[int, Command, float]] = deque()
        self._inflight: _InFlight | None = None
        self._holds = _Holds()
        self._status_wait: dict[int, int] = {}  # request seq -> ticket
        self._next_ticket = 1
        self._cmd_seq = 0
        self._req_seq = 0
        self._last_tx_ms = 0.0
        self._last_rx_ms = 0.0
        self._hello_next_ms = 0.0
        self._hello_gap_ms = 0.0
        self._hello_deadline_ms = 0.0
        self._ping_ms = self.timing.ping_interval_ms
        self._max_on_ms = float("inf")

    # -- the caller's side ------------------------------------------------------------------

    def take_output(self) -> bytes:
        out, self._out = bytes(self._out), bytearray()
        return out

    def take_events(self) -> list[LinkEvent]:
        events, self._events = self._events, []
        return events

    @property
    def busy(self) -> bool:
        """A command is in flight or queued."""
        return self._inflight is not None or bool(self._queue)

    def start(self, t_ms: float) -> None:
        """Begin the handshake on a freshly opened port: flush 0x00, then HELLO requests."""
        self._fail_all(Outcome.DISCONNECTED, "port reopened")
        self._decoder.reset()
        self.state = LinkState.HANDSHAKE
        self.hello = None
        self._hello_gap_ms = self.timing.hello_retry_ms
        self._hello_deadline_ms = t_ms + self.timing.hello_timeout_ms
        self._last_rx_ms = t_ms
        self._out += b"\x00"
        self._send_hello_request(t_ms)

    def lose(self, reason: str) -> None:
        """The port failed (unplug, I/O error): fail everything in flight and queued."""
        if self.state is LinkState.IDLE:
            return
        self.state = LinkState.IDLE
        self._fail_all(Outcome.DISCONNECTED, reason)
        self._holds.forget_device()
        self._events.append(LinkLost(reason))

    def submit(self, command: Command, t_ms: float, *, issued_ms: float | None = None) -> int:
        """Queue a command; its `CommandDone` event carries the returned ticket.

        `issued_ms` (default `t_ms`) is when the caller asked: a PLAY that waits in the queue
        is sent with its lease shortened by the wait, so it still ends when the caller meant.
        """
        ticket = self._ticket()
        if self.state is not LinkState.READY:
            self._done(ticket, CommandResult(command, Outcome.DISCONNECTED,
                                             detail="jacket not connected"))
        else:
            self._queue.append((ticket, command, t_ms if issued_ms is None else issued_ms))
            self.poll(t_ms)
        return ticket

    def request_status(self, t_ms: float) -> int:
        """Ask for STATUS; a `StatusReceived` with the ticket follows if it is answered."""
        ticket = self._ticket()
        if self.state is LinkState.READY:
            seq = self._request_seq()
            self._status_wait[seq] = ticket
            self._send(encode_frame(StatusRequest(), seq), t_ms)
        return ticket

    def hold(self, key: Hashable, levels: Mapping[int, int], lease_ms: int, t_ms: float) -> None:
        """Keep `levels` (motor -> 1..255) running, renewed before each lease ends, until
        `release(key)`. Overlapping holds run each motor at the strongest level."""
        self._holds.holds[key] = _Hold({m: v for m, v in levels.items() if v > 0}, lease_ms)
        self._holds.dirty = True
        self.poll(t_ms)

    def release(self, key: Hashable, t_ms: float) -> None:
        """End a hold: its motors stop (unless another hold keeps them)."""
        if self._holds.holds.pop(key, None) is not None:
            self._holds.dirty = True
            self.poll(t_ms)

    def stop_all(self, t_ms: float) -> int:
        """Drop every hold and queued command and stop every motor now (STOP 0xFF first)."""
        self._holds = _Holds()
        if self._inflight is not None and not isinstance(self._inflight.command, Stop):
            flight, self._inflight = self._inflight, None
            self._finish(flight, Outcome.SUPERSEDED, detail="stop of every motor")
        while self._queue:
            ticket, command, _ = self._queue.popleft()
            self._done(ticket, CommandResult(command, Outcome.SUPERSEDED,
                                             detail="stop of every motor"))
        return self.submit(Stop(ALL_MOTORS), t_ms)

    def next_deadline_ms(self) -> float | None:
        """When `poll` has something to do next (None: only received bytes matter)."""
        t = self.timing
        if self.state is LinkState.HANDSHAKE:
            return min(self._hello_next_ms, self._hello_deadline_ms)
        if self.state is not LinkState.READY:
            return None
        times = [self._last_tx_ms + self._ping_ms, self._last_rx_ms + t.silence_ms]
        if self._inflight is not None:
            times.append(self._inflight.last_sent_ms + t.ack_timeout_ms)
        elif self._queue or self._holds.dirty:
            times.append(self._last_tx_ms)
        elif self._holds.renew_at_ms is not None:
            times.append(self._holds.renew_at_ms)
        return min(times)

    # -- time -------------------------------------------------------------------------------

    def poll(self, t_ms: float) -> None:
        """Do what is due at `t_ms`: HELLO retries, retransmission, next command, PING."""
        t = self.timing
        if self.state is LinkState.HANDSHAKE:
            if t_ms >= self._hello_deadline_ms:
                self.state = LinkState.IDLE
                self._events.append(HandshakeFailed(
                    f"no HELLO in {t.hello_timeout_ms:.0f} ms"))
            elif t_ms >= self._hello_next_ms:
                self._send_hello_request(t_ms)
            return
        if self.state is not LinkState.READY:
            return
        if t_ms - self._last_rx_ms >= t.silence_ms:
            self.lose(f"no answer from the jacket for {t_ms - self._last_rx_ms:.0f} ms")
            return
        flight = self._inflight
        if flight is not None and t_ms - flight.last_sent_ms >= t.ack_timeout_ms:
            if flight.tries < t.tries and t_ms - flight.first_sent_ms > t.send_deadline_ms:
                self._inflight = None
                self._finish(flight, Outcome.NO_ACK, detail=(
                    f"no ACK after {flight.tries} tries; too late to send again"))
            elif flight.tries < t.tries:
                flight.tries += 1
                flight.last_sent_ms = t_ms
                self.stats.retransmissions += 1
                self._send(flight.frame, t_ms)
            else:
                self._inflight = None
                self._finish(flight, Outcome.NO_ACK,
                             detail=f"no ACK after {flight.tries} tries")
        if self._inflight is None:
            self._send_next(t_ms)
        if t_ms - self._last_tx_ms >= self._ping_ms:
            self._send(encode_frame(Ping(), self._request_seq()), t_ms)

    # -- bytes from the device --------------------------------------------------------------

    def receive(self, data: bytes, t_ms: float) -> None:
        for item in self._decoder.feed(data):
            if not isinstance(item, DecodedFrame):
                self.stats.frames_bad += 1
                continue
            self.stats.frames_received += 1
            self._last_rx_ms = t_ms
            self._handle(item, t_ms)
        self.poll(t_ms)

    def _handle(self, frame: DecodedFrame, t_ms: float) -> None:
        message = frame.message
        if isinstance(message, Hello):
            self._on_hello(frame.seq, message)
            return
        if self.state is not LinkState.READY:
            return
        flight = self._inflight
        if isinstance(message, Ack | Nak):
            if flight is None or frame.seq != flight.seq or message.seq != flight.seq:
                self.stats.stale_answers += 1  # an answer to an earlier try or a request
                return
            self._inflight = None
            if isinstance(message, Ack):
                self._finish(flight, Outcome.ACKED, t_ms=t_ms,
                             ack_status=_enum(AckStatus, message.status))
            else:
                self._finish(flight, Outcome.REFUSED, t_ms=t_ms,
                             nak_code=_enum(NakCode, message.error))
        elif isinstance(message, Status):
            ticket = self._status_wait.pop(frame.seq, None)
            if ticket is not None:
                self._events.append(StatusReceived(ticket, message))

    def _on_hello(self, seq: int, hello: Hello) -> None:
        if self.state is LinkState.HANDSHAKE:
            self.state = LinkState.READY
            self.hello = hello
            # PING at most every third of the firmware's own watchdog time (PROTOCOL.md).
            self._ping_ms = min(self.timing.ping_interval_ms, hello.link_watchdog_ms / 3)
            self._max_on_ms = float(hello.max_on_ms)
            self.stats.handshakes += 1
            self._holds.forget_device()
            self._events.append(Connected(hello))
        elif self.state is LinkState.READY and seq == 0:
            # The board reset by itself: it runs nothing and remembers no seq.
            self.hello = hello
            self.stats.reboots_seen += 1
            self._holds.forget_device()
            self._events.append(DeviceRebooted(hello))

    # -- sending ----------------------------------------------------------------------------

    def _send_next(self, t_ms: float) -> None:
        while self._queue:
            ticket, command, issued_ms = self._queue.popleft()
            waited_ms = int(t_ms - issued_ms)
            if isinstance(command, Play) and command.lease_ms > 0 and waited_ms > 0:
                if waited_ms >= command.lease_ms:
                    self._done(ticket, CommandResult(command, Outcome.EXPIRED, detail=(
                        f"waited {waited_ms} ms, longer than its lease")))
                    continue
                command = Play(command.lease_ms - waited_ms, command.pairs)
            self._transmit(ticket, command, t_ms, None)
            return
        holds = self._holds
        desired, lease_ms = holds.desired()
        renew = holds.renew_at_ms is not None and t_ms >= holds.renew_at_ms and bool(desired)
        if not (holds.dirty or renew):
            return
        margin = self.timing.send_deadline_ms + 5.0
        for motor in list(holds.on_device):  # ran out its lease (left to, at the on-time cap)
            if t_ms >= holds.lease_end_ms.get(motor, float("inf")) + margin:
                holds.on_device -= {motor}
                holds.on_since_ms.pop(motor, None)
                holds.lease_end_ms.pop(motor, None)
        capped = self._over_on_time_cap(desired, lease_ms, t_ms, margin)
        if capped:
            fit = min(holds.on_since_ms[m] + self._max_on_ms - t_ms - margin for m in capped)
            if fit >= margin:  # renew them all with the lease that still fits
                lease_ms, capped = min(lease_ms, int(fit)), set()
        off = sorted(holds.on_device - desired.keys())
        pairs = [MotorIntensity(m, v) for m, v in sorted(desired.items()) if m not in capped]
        pairs += [MotorIntensity(m, 0) for m in off]
        if not pairs:
            holds.dirty = False
            # Nothing to send now: come back when the capped motors have run out.
            holds.renew_at_ms = (min(holds.lease_end_ms.get(m, t_ms) for m in capped) + margin
                                 if capped else None)
            return
        holds.dirty = len(pairs) > MAX_PAIRS  # the rest goes in the next PLAY
        pairs = pairs[:MAX_PAIRS]
        left_on = frozenset(p.motor for p in pairs if p.intensity > 0)
        left_on |= holds.on_device - {p.motor for p in pairs}
        self._transmit(_HOLD_TICKET, Play(lease_ms or 1, tuple(pairs)), t_ms, left_on)

    def _over_on_time_cap(self, desired: dict[int, int], lease_ms: int, t_ms: float,
                          margin: float) -> set[int]:
        """Running motors a renewal with `lease_ms` would keep on past HELLO's `max_on_ms`
        (the firmware refuses those: they must run out and come on again)."""
        holds = self._holds
        return {m for m in desired if m in holds.on_device and m in holds.on_since_ms
                and t_ms + margin + lease_ms - holds.on_since_ms[m] > self._max_on_ms}

    def _transmit(self, ticket: int, command: Command, t_ms: float,
                  hold_motors: frozenset[int] | None) -> None:
        seq = self._cmd_seq = (self._cmd_seq + 1) & 0xFF
        frame = encode_frame(command, seq)
        self._inflight = _InFlight(ticket, command, seq, frame, t_ms, t_ms,
                                   hold_motors=hold_motors)
        self._send(frame, t_ms)

    def _send_hello_request(self, t_ms: float) -> None:
        seq = self._request_seq()
        self._send(encode_frame(HelloRequest(), seq), t_ms)
        self._hello_next_ms = t_ms + self._hello_gap_ms
        self._hello_gap_ms = min(self._hello_gap_ms * 2, self.timing.hello_retry_max_ms)

    def _send(self, frame: bytes, t_ms: float) -> None:
        self._out += frame
        self._last_tx_ms = t_ms
        self.stats.frames_sent += 1

    def _request_seq(self) -> int:
        # Requests may carry any seq; 1..255 keeps 0 for the boot HELLO and stays away from
        # the command in flight so no answer can be mistaken for the command's.
        self._req_seq = self._req_seq % 255 + 1
        if self._req_seq == self._cmd_seq:
            self._req_seq = self._req_seq % 255 + 1
        return self._req_seq

    def _ticket(self) -> int:
        ticket, self._next_ticket = self._next_ticket, self._next_ticket + 1
        return ticket

    # -- results ----------------------------------------------------------------------------

    def _finish(self, flight: _InFlight, outcome: Outcome, *, t_ms: float | None = None,
                ack_status: AckStatus | None = None, nak_code: NakCode | None = None,
                detail: str = "") -> None:
        rtt = None if t_ms is None else t_ms - flight.first_sent_ms
        result = CommandResult(flight.command, outcome, flight.seq, flight.tries, rtt,
                               ack_status, nak_code, detail)
        if flight.hold_motors is not None:
            self._hold_done(flight, result)
        else:
            self._done(flight.ticket, result)

    def _hold_done(self, flight: _InFlight, result: CommandResult) -> None:
        holds = self._holds
        assert isinstance(flight.command, Play) and flight.hold_motors is not None
        play, sent_ms = flight.command, flight.first_sent_ms
        if result.ok:
            self.stats.commands_ok += 1
            for pair in play.pairs:
                if pair.intensity == 0:
                    holds.on_since_ms.pop(pair.motor, None)
                    holds.lease_end_ms.pop(pair.motor, None)
                    continue
                if pair.motor not in holds.on_device:
                    holds.on_since_ms[pair.motor] = sent_ms
                holds.lease_end_ms[pair.motor] = sent_ms + play.lease_ms
            holds.on_device = flight.hold_motors
            renew_at = sent_ms + play.lease_ms / 2
            waiting = holds.on_device - {p.motor for p in play.pairs}
            if waiting:  # capped motors left to run out: re-on right after
                margin = self.timing.send_deadline_ms + 5.0
                renew_at = min(renew_at, *(holds.lease_end_ms.get(m, sent_ms) + margin
                                           for m in waiting))
            holds.renew_at_ms = renew_at if holds.holds else None
            return
        if result.outcome is Outcome.REFUSED and result.nak_code is NakCode.ON_TIME_LIMIT:
            # The estimate of when a motor came on was early: try again shortly.
            holds.renew_at_ms = sent_ms + (result.round_trip_ms or 0.0) + 10.0
            holds.dirty = False
            self.stats.on_time_refusals += 1
            return
        self.stats.commands_failed += 1
        self._events.append(HoldFailed(result))
        if result.outcome is Outcome.NO_ACK:
            holds.dirty = True  # unknown state: set it again with a new command
        elif result.outcome is Outcome.REFUSED:
            # Refused again if sent again now: wait for the next renewal time.
            holds.renew_at_ms = sent_ms + play.lease_ms / 2
            holds.dirty = False

    def _done(self, ticket: int, result: CommandResult) -> None:
        if result.ok:
            self.stats.commands_ok += 1
        else:
            self.stats.commands_failed += 1
        self._events.append(CommandDone(ticket, result))

    def _fail_all(self, outcome: Outcome, detail: str) -> None:
        if self._inflight is not None:
            flight, self._inflight = self._inflight, None
            self._finish(flight, outcome, detail=detail)
        while self._queue:
            ticket, command, _ = self._queue.popleft()
            self._done(ticket, CommandResult(command, outcome, detail=detail))
        self._status_wait.clear()


def _enum(cls: type[_E], value: int) -> _E | None:
    try:
        return cls(value)
    except ValueError:
        return None
