"""A `HostLink` and a `JacketEmulator` on a simulated wire, in virtual milliseconds.

`VirtualWire` is a small discrete-event simulation: each direction is a serial line with a
latency and a byte time (10 bits per byte at the baud rate), optionally mangled by the same
fault model as `FaultyPort`. Time jumps straight to the next thing that happens (a byte
arriving, the link's next deadline, a lease or the watchdog ending), so ten thousand commands
with 20 ms retransmission timeouts run in seconds and give the same result on every run. Like
the driver, it restarts the handshake when the link reports itself lost. The driver's logic is
`HostLink`; the threaded `JacketDriver` around it is tested separately over real ports.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from dataclasses import dataclass, field

from .emulator import JacketEmulator
from .link import (
    Command,
    CommandDone,
    CommandResult,
    HandshakeFailed,
    HostLink,
    LinkEvent,
    LinkLost,
    LinkState,
)
from .pipe import FaultCounts, FaultRates

__all__ = ["VirtualWire"]


@dataclass
class _Line:
    latency_ms: float
    byte_ms: float
    faults: FaultRates
    rng: random.Random
    counts: FaultCounts = field(default_factory=FaultCounts)
    free_at_ms: float = 0.0
    queue: list[tuple[int, bytes]] = field(default_factory=list)

    def send(self, data: bytes, t_ms: float) -> None:
        data = self._mangle(data)
        if not data:
            return
        start = max(t_ms, self.free_at_ms)
        self.free_at_ms = start + len(data) * self.byte_ms
        self.queue.append((math.ceil(self.free_at_ms + self.latency_ms), data))

    def _mangle(self, data: bytes) -> bytes:
        f, out = self.faults, bytearray()
        for byte in data:
            self.counts.bytes_seen += 1
            r = self.rng.random()
            if r < f.drop:
                self.counts.dropped += 1
            elif r < f.drop + f.corrupt:
                self.counts.corrupted += 1
                out.append(byte ^ (1 << self.rng.randrange(8)))
            elif r < f.drop + f.corrupt + f.duplicate:
                self.counts.duplicated += 1
                out += bytes((byte, byte))
            else:
                out.append(byte)
        return bytes(out)

    def next_ms(self) -> int | None:
        return min((t for t, _ in self.queue), default=None)

    def due(self, t_ms: int) -> bytes:
        ready = b"".join(d for t, d in self.queue if t <= t_ms)
        self.queue = [(t, d) for t, d in self.queue if t > t_ms]
        return ready


class VirtualWire:
    """Run `link` against `emulator` (whose clock must be this wire's `t_ms`)."""

    def __init__(self, link: HostLink, emulator: JacketEmulator, *, baud: int = 115200,
                 latency_ms: float = 1.0, faults: FaultRates | None = None,
                 seed: int = 0) -> None:
        self.link = link
        self.emulator = emulator
        self.t_ms = 0
        byte_ms = 10_000.0 / baud
        rng = random.Random(seed)
        self.to_device = _Line(latency_ms, byte_ms, faults or FaultRates(), rng)
        self.to_host = _Line(latency_ms, byte_ms, faults or FaultRates(), rng)
        self.results: dict[int, CommandResult] = {}
        self.events: list[LinkEvent] = []
        self.restarts = 0

    def clock_ms(self) -> float:
        return float(self.t_ms)

    def boot_and_connect(self, limit_ms: int = 10_000) -> None:
        """Boot the device, start the handshake and run until the link is ready."""
        self.to_host.send(self.emulator.boot(), self.t_ms)
        self.link.start(self.t_ms)
        self._flush()
        self.run_until(lambda: self.link.state is LinkState.READY, limit_ms)

    def submit(self, command: Command) -> int:
        ticket = self.link.submit(command, self.t_ms)
        self._flush()
        return ticket

    def run_until(self, done: Callable[[], bool], limit_ms: int) -> None:
        """Advance time until `done()` is true; AssertionError after `limit_ms`."""
        end = self.t_ms + limit_ms
        while not done():
            if self.t_ms >= end:
                raise AssertionError(f"not done after {limit_ms} virtual ms")
            self.step(end)

    def run_for(self, span_ms: int) -> None:
        """Advance time by `span_ms`, doing everything that falls due."""
        end = self.t_ms + span_ms
        while self.t_ms < end:
            self.step(end)

    def step(self, limit_ms: int) -> None:
        candidates = [self.link.next_deadline_ms(), self.emulator.device.next_deadline_ms(),
                      self.to_device.next_ms(), self.to_host.next_ms()]
        times = [math.ceil(t) for t in candidates if t is not None]
        # A deadline in the past or at this very ms was handled by the last step: move on.
        self.t_ms = min(max(min(times, default=limit_ms), self.t_ms + 1), limit_ms)
        t = self.t_ms
        incoming = self.to_device.due(t)
        if incoming:
            self.to_host.send(self.emulator.receive(incoming, t), t)
        else:
            self.emulator.tick(t)
        replies = self.to_host.due(t)
        if replies:
            self.link.receive(replies, t)
        self.link.poll(t)
        self._flush()

    def _flush(self) -> None:
        data = self.link.take_output()
        if data:
            self.to_device.send(data, self.t_ms)
        for event in self.link.take_events():
            self.events.append(event)
            if isinstance(event, CommandDone):
                self.results[event.ticket] = event.result
            elif isinstance(event, LinkLost | HandshakeFailed):
                self.restarts += 1  # as the driver does: reopen and shake hands again
                self.link.start(self.t_ms)
                self._flush()
