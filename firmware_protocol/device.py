"""The reference jacket: exactly what the firmware does with bytes and time (PROTOCOL.md).

`Device` is pure: bytes and a millisecond clock go in (`feed(data, t_ms)`, `tick(t_ms)`), the
response bytes come out, and motor states are readable. Before anything received at `t_ms` is
handled, time advances to `t_ms`: every lease with `lease_end_ms <= t_ms` ends (at its own
millisecond), then the link watchdog fires if no valid frame arrived in the last
`link_watchdog_ms`. Then each frame is handled in order. The Python emulator wraps this class and
the C firmware is tested against its recorded behaviour (`vectors/device.json`), so any change
here is a protocol change. Times are plain ints; the firmware keeps them as wrapping u32 and
compares with signed differences, which agrees for spans under 24 days.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from .codec import DecodedFrame, FrameDecoder, FrameError, encode_frame
from .errors import NakCode, ProtocolError
from .messages import (
    ALL_MOTORS,
    MAX_MOTORS,
    PROTOCOL_VERSION,
    Ack,
    AckStatus,
    Direction,
    Hello,
    HelloRequest,
    Message,
    Nak,
    Ping,
    Play,
    Pong,
    ResetCause,
    Status,
    StatusRequest,
    Stop,
)

__all__ = ["ChangeCause", "Device", "DeviceConfig", "MotorChange", "MotorState"]


@dataclass(frozen=True)
class DeviceConfig:
    """The firmware's build-time limits (all reported in HELLO)."""

    motor_count: int = 10
    max_lease_ms: int = 2000
    link_watchdog_ms: int = 500
    max_active: int = 4
    max_on_ms: int = 10000
    fw_major: int = 1
    fw_minor: int = 0

    def __post_init__(self) -> None:
        checks = (
            (1 <= self.motor_count <= MAX_MOTORS, f"motor_count must be 1..{MAX_MOTORS}"),
            (1 <= self.max_lease_ms <= 0xFFFF, "max_lease_ms must be 1..65535"),
            (1 <= self.link_watchdog_ms <= 0xFFFF, "link_watchdog_ms must be 1..65535"),
            (1 <= self.max_active <= self.motor_count, "max_active must be 1..motor_count"),
            (self.max_lease_ms <= self.max_on_ms <= 0xFFFF, "max_on_ms must be >= max_lease_ms"),
            (0 <= self.fw_major <= 0xFF and 0 <= self.fw_minor <= 0xFF, "fw version must be u8"),
        )
        for ok, message in checks:
            if not ok:
                raise ProtocolError(f"DeviceConfig: {message}, got {self!r}")


@dataclass(frozen=True)
class MotorState:
    """One motor: `intensity` 0..255 (0 = off); while on, when its lease ends and since when
    it has run without a break (for the on-time cap)."""

    intensity: int = 0
    lease_end_ms: int | None = None
    on_since_ms: int | None = None

    @property
    def running(self) -> bool:
        return self.intensity > 0


class ChangeCause(enum.Enum):
    """Why a motor's intensity changed."""

    PLAY = "play"
    STOP = "stop"
    LEASE = "lease"
    WATCHDOG = "watchdog"
    BOOT = "boot"


@dataclass(frozen=True)
class MotorChange:
    """A motor's intensity became `intensity` at exactly `t_ms` (the emulator's timeline)."""

    t_ms: int
    motor: int
    intensity: int
    cause: ChangeCause


_OFF = MotorState()


class Device:
    """The jacket's protocol behaviour; call `boot` first, then `feed`/`tick` with rising t_ms."""

    def __init__(self, config: DeviceConfig | None = None) -> None:
        self.config = config or DeviceConfig()
        self._decoder = FrameDecoder(Direction.TO_DEVICE)
        self._motors = [_OFF] * self.config.motor_count
        self._changes: list[MotorChange] = []
        self._booted = False
        self._now_ms = 0
        self._boot_ms = 0
        self._last_rx_ms = 0
        self._last_command_seq: int | None = None
        self.reset_cause = 0
        self.rx_ok = 0
        self.rx_bad = 0

    # -- state ------------------------------------------------------------------------------

    @property
    def motors(self) -> tuple[MotorState, ...]:
        """Every motor's state as of the last `feed`/`tick` time."""
        return tuple(self._motors)

    @property
    def last_command_seq(self) -> int | None:
        """The `seq` of the last executed PLAY/STOP, None after boot or a HELLO request."""
        return self._last_command_seq

    def active_mask(self) -> int:
        return sum(1 << i for i, motor in enumerate(self._motors) if motor.running)

    def hello(self) -> Hello:
        cfg = self.config
        return Hello(cfg.fw_major, cfg.fw_minor, PROTOCOL_VERSION, cfg.motor_count,
                     cfg.max_lease_ms, cfg.link_watchdog_ms, cfg.max_active, self.reset_cause,
                     cfg.max_on_ms)

    def take_changes(self) -> list[MotorChange]:
        """Intensity changes since the last call, in time order, each at its exact ms."""
        changes, self._changes = self._changes, []
        return changes

    def next_deadline_ms(self) -> int | None:
        """The earliest time a running motor stops by itself (lease or watchdog), else None."""
        ends = [m.lease_end_ms for m in self._motors if m.running and m.lease_end_ms is not None]
        if not ends:
            return None
        return min(*ends, self._last_rx_ms + self.config.link_watchdog_ms)

    # -- time and bytes ---------------------------------------------------------------------

    def boot(self, t_ms: int, reset_cause: int = ResetCause.POWER_ON) -> bytes:
        """Reset (all motors off, no remembered seq, counters 0); return the HELLO frame."""
        for index, motor in enumerate(self._motors):
            if motor.running:
                self._changes.append(MotorChange(t_ms, index, 0, ChangeCause.BOOT))
        self._motors = [_OFF] * self.config.motor_count
        self._decoder.reset()
        self._booted = True
        self._now_ms = self._boot_ms = self._last_rx_ms = t_ms
        self._last_command_seq = None
        self.reset_cause = int(reset_cause) & 0xFF
        self.rx_ok = self.rx_bad = 0
        return encode_frame(self.hello(), 0)

    def tick(self, t_ms: int) -> None:
        """Advance time: end leases at their ms, then fire the link watchdog if it is due."""
        if not self._booted:
            raise ProtocolError("Device.boot() must be called before tick()/feed()")
        if t_ms < self._now_ms:
            raise ProtocolError(f"time went backwards: {t_ms} ms after {self._now_ms} ms")
        self._now_ms = t_ms
        deadline = self._last_rx_ms + self.config.link_watchdog_ms
        stops: list[MotorChange] = []
        for index, motor in enumerate(self._motors):
            if not motor.running or motor.lease_end_ms is None:
                continue
            if motor.lease_end_ms <= t_ms and motor.lease_end_ms <= deadline:
                stops.append(MotorChange(motor.lease_end_ms, index, 0, ChangeCause.LEASE))
            elif deadline <= t_ms:
                stops.append(MotorChange(deadline, index, 0, ChangeCause.WATCHDOG))
        for change in sorted(stops, key=lambda c: (c.t_ms, c.motor)):
            self._motors[change.motor] = _OFF
            self._changes.append(change)

    def feed(self, data: bytes, t_ms: int) -> bytes:
        """Take bytes received at `t_ms`; return the bytes the device sends back."""
        self.tick(t_ms)
        out = bytearray()
        for item in self._decoder.feed(data):
            if isinstance(item, FrameError) and item.dropped:
                self.rx_bad = (self.rx_bad + 1) & 0xFFFF
                continue
            # Intact (CRC good): it feeds the watchdog even when it is refused.
            self.rx_ok = (self.rx_ok + 1) & 0xFFFF
            self._last_rx_ms = t_ms
            if isinstance(item, FrameError):
                assert item.seq is not None and isinstance(item.reason, NakCode)
                out += encode_frame(Nak(item.seq, item.reason), item.seq)
            else:
                out += encode_frame(self._handle(item, t_ms), item.seq)
        return bytes(out)

    # -- messages ---------------------------------------------------------------------------

    def _handle(self, frame: DecodedFrame, t_ms: int) -> Message:
        seq, message = frame.seq, frame.message
        if isinstance(message, HelloRequest):
            self._last_command_seq = None  # a new session: the host restarts its numbering
            return self.hello()
        if isinstance(message, Ping):
            return Pong(message.token)
        if isinstance(message, StatusRequest):
            last_seq = 0 if self._last_command_seq is None else self._last_command_seq
            uptime_ms = (t_ms - self._boot_ms) & 0xFFFFFFFF
            return Status(uptime_ms, self.active_mask(), self.rx_ok, self.rx_bad, last_seq)
        if seq == self._last_command_seq:
            return Ack(seq, AckStatus.DUPLICATE)
        if isinstance(message, Play):
            result = self._play(message, t_ms)
        elif isinstance(message, Stop):
            result = self._stop(message, t_ms)
        else:  # pragma: no cover - the decoder only yields host -> device messages
            raise AssertionError(f"unexpected message {message!r}")
        if isinstance(result, NakCode):
            return Nak(seq, result)
        self._last_command_seq = seq
        return Ack(seq, result)

    def _play(self, play: Play, t_ms: int) -> AckStatus | NakCode:
        cfg = self.config
        motors = [pair.motor for pair in play.pairs]
        if any(m >= cfg.motor_count for m in motors) or len(set(motors)) != len(motors):
            return NakCode.BAD_MOTOR
        lease_ms = min(play.lease_ms, cfg.max_lease_ms)
        after = list(self._motors)
        over_cap = False
        for pair in play.pairs:
            old = self._motors[pair.motor]
            if pair.intensity == 0 or lease_ms == 0:
                after[pair.motor] = _OFF
                continue
            # Continuous on-time counts from the last off -> on; renewing keeps the start.
            on_since = old.on_since_ms if old.on_since_ms is not None else t_ms
            over_cap = over_cap or t_ms + lease_ms - on_since > cfg.max_on_ms
            after[pair.motor] = MotorState(pair.intensity, t_ms + lease_ms, on_since)
        if sum(m.running for m in after) > cfg.max_active:
            return NakCode.TOO_MANY_ACTIVE
        if over_cap:
            return NakCode.ON_TIME_LIMIT
        self._commit(after, t_ms, ChangeCause.PLAY)
        return AckStatus.CLAMPED if play.lease_ms > cfg.max_lease_ms else AckStatus.EXECUTED

    def _stop(self, stop: Stop, t_ms: int) -> AckStatus | NakCode:
        if stop.motor != ALL_MOTORS and stop.motor >= self.config.motor_count:
            return NakCode.BAD_MOTOR
        after = [
            _OFF if stop.motor in (ALL_MOTORS, index) else motor
            for index, motor in enumerate(self._motors)
        ]
        self._commit(after, t_ms, ChangeCause.STOP)
        return AckStatus.EXECUTED

    def _commit(self, after: list[MotorState], t_ms: int, cause: ChangeCause) -> None:
        for index, (old, new) in enumerate(zip(self._motors, after, strict=True)):
            if old.intensity != new.intensity:
                self._changes.append(MotorChange(t_ms, index, new.intensity, cause))
        self._motors = after
