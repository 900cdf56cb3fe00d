"""Device sessions for `device.json`: bytes in at a time, bytes out, motor states after.

Each session boots a fresh reference `Device` with `DEVICE_CONFIG` (the firmware's simavr test
build must use the same limits), then runs steps: bytes received at `t_ms` (or none: time only)
and what the device must send back and leave its motors at. The firmware replays `rx` at `t_ms`
and compares `tx` byte for byte and every motor's intensity (and, where it can read them, lease
ends). The numbers in each session are chosen so that the edge is exact: a lease ending at its
millisecond, a frame arriving at the watchdog's deadline, a renewal one step over the cap.
"""

from __future__ import annotations

from typing import Any

from ..codec import FrameDecoder, encode_frame, encode_raw
from ..device import Device, DeviceConfig
from ..messages import (
    Ack,
    Direction,
    HelloRequest,
    Message,
    MotorIntensity,
    Ping,
    Play,
    ResetCause,
    StatusRequest,
    Stop,
)
from . import describe_result

__all__ = ["DEVICE_CONFIG", "build_device"]

DEVICE_CONFIG = DeviceConfig(motor_count=10, max_lease_ms=2000, link_watchdog_ms=500,
                             max_active=4, max_on_ms=10000, fw_major=1, fw_minor=0)


def _play(lease_ms: int, *pairs: tuple[int, int]) -> Play:
    return Play(lease_ms, tuple(MotorIntensity(m, i) for m, i in pairs))


def _f(message: Message, seq: int) -> bytes:
    return encode_frame(message, seq)


class _Session:
    def __init__(self, name: str, why: str, *, boot_ms: int = 0,
                 reset_cause: int = ResetCause.POWER_ON) -> None:
        self.device = Device(DEVICE_CONFIG)
        tx = self.device.boot(boot_ms, reset_cause)
        self.record: dict[str, Any] = {
            "name": name, "why": why,
            "boot": {"t_ms": boot_ms, "reset_cause": int(reset_cause), "tx": tx.hex(),
                     "responses": self._responses(tx), "changes": self._changes()},
            "steps": [],
        }

    @staticmethod
    def _responses(tx: bytes) -> list[dict[str, Any]]:
        return [describe_result(item) for item in FrameDecoder(Direction.TO_HOST).feed(tx)]

    def _changes(self) -> list[dict[str, Any]]:
        return [{"t_ms": c.t_ms, "motor": c.motor, "intensity": c.intensity,
                 "cause": c.cause.value} for c in self.device.take_changes()]

    def rx(self, t_ms: int, data: bytes, note: str = "") -> _Session:
        tx = self.device.feed(data, t_ms)
        self._step(t_ms, data, tx, note)
        return self

    def tick(self, t_ms: int, note: str = "") -> _Session:
        self.device.tick(t_ms)
        self._step(t_ms, b"", b"", note)
        return self

    def _step(self, t_ms: int, data: bytes, tx: bytes, note: str) -> None:
        motors = self.device.motors
        self.record["steps"].append({
            "t_ms": t_ms, "note": note, "rx": data.hex(), "tx": tx.hex(),
            "responses": self._responses(tx),
            "intensity": [m.intensity for m in motors],
            "lease_end_ms": [m.lease_end_ms for m in motors],
            "changes": self._changes(),
        })


def _sessions() -> list[_Session]:
    out = []
    s = _Session("boot_hello_and_request", "HELLO at boot carries seq 0 and the reset cause; a "
                 "HELLO request is answered with the same HELLO in a frame with its seq",
                 reset_cause=ResetCause.EXTERNAL)
    s.rx(5, _f(HelloRequest(), 9), "HELLO request seq 9")
    out.append(s)

    s = _Session("ping_pong", "PONG echoes the token and the PING's seq")
    s.rx(10, _f(Ping(b"\x00\x01\xfe\xff"), 200)).rx(11, _f(Ping(), 201))
    out.append(s)

    s = _Session("lease_ends_at_its_ms", "PLAY at 100 with lease 200: on at 299, off at 300")
    s.rx(100, _f(_play(200, (2, 180)), 1)).tick(299).tick(300)
    out.append(s)

    s = _Session("newest_wins_no_queue", "a second PLAY replaces motor 0's intensity and lease; "
                 "motor 1, not listed, keeps its own")
    s.rx(0, _f(_play(400, (0, 100), (1, 50)), 1))
    s.rx(100, _f(_play(100, (0, 200)), 2), "motor 0 -> 200 until 200")
    s.tick(199).tick(200).rx(300, _f(Ping(), 3), "keep the link alive").tick(399).tick(400)
    out.append(s)

    s = _Session("zero_turns_off", "intensity 0, or lease 0, turns a listed motor off now")
    s.rx(0, _f(_play(300, (0, 90), (1, 90)), 1))
    s.rx(50, _f(_play(300, (0, 0)), 2), "motor 0 intensity 0")
    s.rx(60, _f(_play(0, (1, 255)), 3), "motor 1 lease 0")
    out.append(s)

    s = _Session("lease_clamped", "lease 5000 is clamped to max_lease_ms 2000 (ACK status 2); "
                 "2000 exactly is not clamped, 2001 is")
    s.rx(0, _f(_play(5000, (3, 120)), 1))
    for t in (400, 800, 1200, 1600):
        s.rx(t, _f(Ping(), t // 400 + 1))
    s.tick(1999).tick(2000)
    s.rx(2100, _f(_play(2000, (3, 120)), 2)).rx(2200, _f(_play(2001, (3, 120)), 3))
    out.append(s)

    s = _Session("duplicate_acked_not_executed", "a command repeating the last executed seq is "
                 "ACKed with status 1 and does nothing (the lease is not extended)")
    play7 = _f(_play(300, (4, 100)), 7)
    s.rx(0, play7).rx(100, play7, "retransmission: lease still ends at 300")
    s.rx(150, _f(Stop(4), 8)).rx(160, _f(_play(300, (4, 100)), 8), "seq 8 again: ACK 1")
    s.rx(170, _f(_play(300, (4, 100)), 9), "seq 9: executed")
    out.append(s)

    s = _Session("hello_request_clears_seq_memory", "after a HELLO request (new session) the "
                 "host may start its numbering again: the same seq is executed")
    s.rx(0, play7).rx(10, _f(HelloRequest(), 0)).rx(20, play7, "executed again: lease to 320")
    out.append(s)

    s = _Session("refused_is_not_remembered", "a NAKed command is not remembered: resending it "
                 "is judged again (NAK again), and the next command may reuse nothing")
    bad = _f(_play(300, (0, 100), (10, 100)), 5)
    s.rx(0, bad, "motor 10 does not exist: NAK 3, motor 0 unchanged (atomic)")
    s.rx(20, bad, "resent: NAK 3 again, not ACK 1")
    s.rx(40, _f(_play(300, (0, 100), (0, 50)), 6), "motor 0 listed twice: NAK 3")
    s.rx(60, _f(_play(300, (255, 100)), 7), "motor 255 in PLAY: NAK 3")
    s.rx(80, _f(Stop(10), 8), "STOP of motor 10: NAK 3")
    s.rx(100, _f(Stop(0xFF), 9), "STOP of every motor: ACK 0")
    out.append(s)

    s = _Session("too_many_active_atomic", "max_active 4: a fifth motor is refused and nothing "
                 "changes; swapping one off and one on in the same PLAY is fine")
    s.rx(0, _f(_play(1000, (0, 10), (1, 20), (2, 30), (3, 40)), 1))
    s.rx(10, _f(_play(1000, (4, 50), (0, 99)), 2), "NAK 4; motor 0 keeps intensity 10")
    s.rx(20, _f(_play(1000, (0, 0), (4, 50)), 3), "motor 0 off, motor 4 on")
    s.rx(30, _f(_play(5, (5, 60)), 4), "still 4 running: NAK 4")
    out.append(s)

    s = _Session("on_time_cap", "max_on_ms 10000: renewals every 400 ms are taken while the new "
                 "lease ends at most 10000 ms after the motor came on; one step over is NAK 5, "
                 "the motor runs out its lease, and may start afresh once off")
    seq = 1
    for t in range(0, 8401, 400):
        s.rx(t, _f(_play(2000, (5, 200)), seq), f"renewal to {t + 2000}")
        seq += 1
    for t in (8800, 9200, 9600):
        s.rx(t, _f(Ping(), seq))
        seq += 1
    s.tick(9999).tick(10000)
    s.rx(10000, _f(_play(2000, (5, 200)), seq), "off at 10000, starts again")
    out.append(s)

    s = _Session("watchdog_stops_all", "no valid frame for 500 ms: every motor stops at "
                 "exactly last frame + 500, whatever its lease")
    s.rx(1000, _f(_play(2000, (0, 100), (1, 100)), 1)).tick(1499).tick(1500)
    out.append(s)

    s = _Session("frame_at_watchdog_deadline", "a frame arriving at exactly the deadline is "
                 "too late: the watchdog fires first, then the frame is handled")
    s.rx(0, _f(_play(2000, (0, 100)), 1)).rx(500, _f(Ping(), 2))
    out.append(s)

    s = _Session("nak_feeds_watchdog_drop_does_not", "a refused but intact frame feeds the "
                 "watchdog; a dropped one (bad CRC) does not")
    s.rx(0, _f(_play(2000, (0, 100)), 1))
    s.rx(400, encode_raw(0x1A, 2, b""), "unknown type: NAK 1, watchdog fed")
    s.tick(899).tick(900)
    s.rx(1000, _f(_play(2000, (0, 100)), 3))
    corrupt = bytearray(_f(Ping(), 4))
    corrupt[-2] ^= 0x40
    s.rx(1400, bytes(corrupt), "bad CRC: no answer, watchdog not fed").tick(1499).tick(1500)
    out.append(s)

    s = _Session("stop_one_and_all", "STOP ends one motor's lease, STOP 0xFF every motor's")
    s.rx(0, _f(_play(1000, (0, 10), (1, 20), (2, 30)), 1))
    s.rx(10, _f(Stop(1), 2)).rx(20, _f(Stop(0xFF), 3))
    out.append(s)

    s = _Session("status_counters", "STATUS: uptime since boot, running motors, intact and "
                 "dropped frames (the request itself included; flush zeros not counted)",
                 boot_ms=1000)
    s.rx(1000, b"\x00" + _f(Ping(), 1), "flush zero, then PING")
    bad_crc = bytearray(_f(Ping(), 2))
    bad_crc[1] ^= 0xFF
    s.rx(1010, bytes(bad_crc), "bad CRC")
    s.rx(1020, bytes(range(1, 40)) + b"\x00", "too long")
    s.rx(1030, _f(_play(300, (1, 10), (3, 30)), 3))
    s.rx(1040, _f(StatusRequest(), 77))
    out.append(s)

    s = _Session("split_and_joined_reads", "a frame split over two reads is handled when its "
                 "delimiter arrives (its time is that read's); two frames in one read give two "
                 "answers in order")
    play = _f(_play(100, (6, 66)), 1)
    s.rx(10, play[:3], "first 3 bytes: nothing yet").rx(12, play[3:], "lease 12..112")
    s.rx(20, _f(Ping(b"a"), 2) + _f(Stop(6), 2 + 1))
    s.rx(30, b"\x13\x37" + b"\x00" + _f(Ack(1, 0), 4), "garbage (dropped), then an ACK: NAK 1")
    out.append(s)
    return out


def build_device() -> dict[str, Any]:
    cfg = DEVICE_CONFIG
    return {
        "about": "Boot a device built with 'config' at boot.t_ms (its reset cause given); it "
                 "must send boot.tx. Then for each step: at t_ms, after receiving rx (hex, may be "
                 "empty = time passes only), it must have sent exactly tx and its motors must be "
                 "at 'intensity' (0 = off) with leases ending at 'lease_end_ms' (null = off); "
                 "'changes' lists each motor intensity change since the previous step at the "
                 "exact ms it happened (a lease ending between two steps is listed at its end).",
        "config": {"motor_count": cfg.motor_count, "max_lease_ms": cfg.max_lease_ms,
                   "link_watchdog_ms": cfg.link_watchdog_ms, "max_active": cfg.max_active,
                   "max_on_ms": cfg.max_on_ms, "fw_major": cfg.fw_major,
                   "fw_minor": cfg.fw_minor},
        "sessions": [s.record for s in _sessions()],
    }
