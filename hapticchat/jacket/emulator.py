"""The jacket emulator: the reference `Device` behind a lock, a clock and a motor timeline.

`JacketEmulator` is what every transport (the in-process `EmulatorPort` here, the pty and TCP
servers in `emulator_io`) talks to. It feeds received bytes to `firmware_protocol.Device` (the
same model the firmware is tested against, so the emulator behaves exactly as the firmware
will), one frame at a time so that each executed command can be journalled (`executed`: every
PLAY/STOP the device ran, from its own ACKs), and drains `take_changes()` into a `MotorTimeline`
with each motor's on/off intervals at their exact millisecond (for tests, the demo and the UI).
A ticker thread follows `next_deadline_ms()` so leases and the link watchdog end on time even
when no byte arrives. `unplug()`/`replug()` simulate pulling the USB cable.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

from firmware_protocol import (
    Ack,
    AckStatus,
    DecodedFrame,
    Device,
    DeviceConfig,
    Direction,
    FrameDecoder,
    MotorChange,
    MotorState,
    Play,
    ResetCause,
    Stop,
)
from hapticchat import clock

__all__ = ["ExecutedCommand", "JacketEmulator", "MotorTimeline", "OnInterval"]


@dataclass(frozen=True)
class ExecutedCommand:
    """A command the device executed (ACK 0 or 2; a duplicate ACK 1 is not an execution)."""

    t_ms: int
    seq: int
    command: Play | Stop
    status: AckStatus


@dataclass(frozen=True)
class OnInterval:
    """A motor ran from `start_ms` (inclusive) to `end_ms` (exclusive; None: still on)."""

    motor: int
    start_ms: int
    end_ms: int | None
    max_intensity: int

    def duration_ms(self, now_ms: int) -> int:
        return (self.end_ms if self.end_ms is not None else now_ms) - self.start_ms


class MotorTimeline:
    """Every intensity change of every motor, in time order."""

    def __init__(self, motor_count: int) -> None:
        self.motor_count = motor_count
        self.changes: list[MotorChange] = []

    def extend(self, changes: list[MotorChange]) -> None:
        self.changes.extend(changes)

    def intervals(self, motor: int | None = None) -> list[OnInterval]:
        """On/off intervals (an intensity change while on stays in one interval)."""
        out: list[OnInterval] = []
        start: dict[int, tuple[int, int]] = {}
        for change in self.changes:
            if motor is not None and change.motor != motor:
                continue
            began = start.get(change.motor)
            if change.intensity > 0:
                if began is None:
                    start[change.motor] = (change.t_ms, change.intensity)
                else:
                    start[change.motor] = (began[0], max(began[1], change.intensity))
            elif began is not None:
                out.append(OnInterval(change.motor, began[0], change.t_ms, began[1]))
                del start[change.motor]
        out += [OnInterval(m, t, None, peak) for m, (t, peak) in start.items()]
        return sorted(out, key=lambda i: (i.start_ms, i.motor))

    def levels_at(self, t_ms: int) -> tuple[int, ...]:
        """Every motor's intensity at `t_ms` (changes at `t_ms` included)."""
        levels = [0] * self.motor_count
        for change in self.changes:
            if change.t_ms > t_ms:
                break
            levels[change.motor] = change.intensity
        return tuple(levels)


class JacketEmulator:
    """A thread-safe jacket: bytes in at the clock's time, reply bytes out."""

    def __init__(self, config: DeviceConfig | None = None, *,
                 clock_ms: Callable[[], float] | None = None) -> None:
        self.config = config or DeviceConfig()
        self.device = Device(self.config)
        self.timeline = MotorTimeline(self.config.motor_count)
        self.executed: list[ExecutedCommand] = []
        self.plugged = True
        self.boots = 0
        self._clock = clock_ms or clock.now_ms
        self._lock = threading.RLock()
        self._wake = threading.Condition(self._lock)
        self._now = 0
        self._shadow = FrameDecoder(Direction.TO_DEVICE)
        self._answers = FrameDecoder(Direction.TO_HOST)
        self._listeners: list[Callable[[MotorChange], None]] = []
        self._ticker: threading.Thread | None = None
        self._stopping = False

    # -- state ------------------------------------------------------------------------------

    @property
    def motors(self) -> tuple[MotorState, ...]:
        with self._lock:
            return self.device.motors

    @property
    def condition(self) -> threading.Condition:
        """Notified whenever the device receives bytes, is unplugged or replugged."""
        return self._wake

    def now_ms(self) -> int:
        """The device's millisecond clock (never goes back)."""
        with self._lock:
            self._now = max(self._now, int(self._clock()))
            return self._now

    def subscribe(self, listener: Callable[[MotorChange], None]) -> None:
        """Call `listener` with each motor change as it is recorded (from the caller's thread)."""
        self._listeners.append(listener)

    # -- bytes and time ---------------------------------------------------------------------

    def boot(self, reset_cause: int = ResetCause.POWER_ON) -> bytes:
        """Reset the device (all motors off); return its HELLO."""
        with self._lock:
            hello = self.device.boot(self.now_ms(), reset_cause)
            self._shadow.reset()
            self._answers.reset()
            self.boots += 1
            self._drain()
            return hello

    def receive(self, data: bytes, t_ms: int | None = None) -> bytes:
        """Bytes that arrived at `t_ms` (default: now); returns what the device sends back."""
        with self._lock:
            t = self.now_ms() if t_ms is None else max(self._now, t_ms)
            self._now = t
            out = bytearray()
            start = 0
            while start < len(data):
                end = data.find(b"\x00", start)
                end = len(data) if end < 0 else end + 1
                out += self._receive_piece(data[start:end], t)
                start = end
            self._drain()
            self._wake.notify_all()
            return bytes(out)

    def _receive_piece(self, piece: bytes, t_ms: int) -> bytes:
        # At most one frame ends in `piece`, so the reply (if any) answers that frame.
        reply = self.device.feed(piece, t_ms)
        frames = [f for f in self._shadow.feed(piece) if isinstance(f, DecodedFrame)]
        for answer in self._answers.feed(reply):
            if (isinstance(answer, DecodedFrame) and isinstance(answer.message, Ack)
                    and answer.message.status != AckStatus.DUPLICATE and frames
                    and isinstance(frames[0].message, Play | Stop)):
                self.executed.append(ExecutedCommand(
                    t_ms, frames[0].seq, frames[0].message, AckStatus(answer.message.status)))
        return reply

    def tick(self, t_ms: int | None = None) -> None:
        """Bring the device up to `t_ms` (default: now): leases and the watchdog end on time."""
        with self._lock:
            t = self.now_ms() if t_ms is None else max(self._now, t_ms)
            self._now = t
            self.device.tick(t)
            self._drain()

    def _drain(self) -> None:
        changes = self.device.take_changes()
        self.timeline.extend(changes)
        for change in changes:
            for listener in self._listeners:
                listener(change)

    # -- the cable --------------------------------------------------------------------------

    def unplug(self) -> None:
        """The board loses power: every motor stops, transports report the port gone."""
        with self._lock:
            self.plugged = False
            self.tick()
            self.device.boot(self.now_ms())  # records BOOT stops for running motors
            self._drain()
            self._wake.notify_all()

    def replug(self) -> bytes:
        """Power comes back: the device boots and sends HELLO."""
        with self._lock:
            self.plugged = True
            hello = self.boot(ResetCause.POWER_ON)
            self._wake.notify_all()
            return hello

    # -- the ticker -------------------------------------------------------------------------

    def start_ticker(self) -> None:
        """Run a thread that ticks the device at each `next_deadline_ms()`."""
        if self._ticker is None:
            self._stopping = False
            self._ticker = threading.Thread(target=self._tick_loop, name="jacket-emulator-tick",
                                            daemon=True)
            self._ticker.start()

    def stop_ticker(self) -> None:
        with self._lock:
            self._stopping = True
            self._wake.notify_all()
        if self._ticker is not None:
            self._ticker.join(timeout=2)
            self._ticker = None

    def _tick_loop(self) -> None:
        with self._lock:
            while not self._stopping:
                deadline = self.device.next_deadline_ms() if self.boots else None
                now = self.now_ms()
                if deadline is not None and deadline <= now:
                    self.tick(now)
                    continue
                wait_s = 0.5 if deadline is None else (deadline - now) / 1000.0
                self._wake.wait(timeout=min(wait_s, 0.5))
