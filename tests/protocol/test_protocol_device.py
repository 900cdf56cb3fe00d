"""The reference device's semantics, each with its numbers (PROTOCOL.md, "Semantics")."""

from __future__ import annotations

import pytest

from firmware_protocol import (
    Ack,
    AckStatus,
    ChangeCause,
    DecodedFrame,
    Device,
    DeviceConfig,
    Direction,
    FrameDecoder,
    Hello,
    HelloRequest,
    Message,
    MotorChange,
    MotorIntensity,
    Nak,
    NakCode,
    Ping,
    Play,
    Pong,
    ProtocolError,
    ResetCause,
    Status,
    StatusRequest,
    Stop,
    encode_frame,
    encode_raw,
)

CFG = DeviceConfig(motor_count=10, max_lease_ms=2000, link_watchdog_ms=500, max_active=4,
                   max_on_ms=10000)


def play(lease_ms: int, *pairs: tuple[int, int]) -> Play:
    return Play(lease_ms, tuple(MotorIntensity(m, i) for m, i in pairs))


def replies(tx: bytes) -> list[tuple[int, Message]]:
    out = []
    for item in FrameDecoder(Direction.TO_HOST).feed(tx):
        assert isinstance(item, DecodedFrame), item
        out.append((item.seq, item.message))
    return out


def booted(t_ms: int = 0) -> Device:
    device = Device(CFG)
    device.boot(t_ms)
    return device


def send(device: Device, message: Message, seq: int, t_ms: int) -> list[tuple[int, Message]]:
    return replies(device.feed(encode_frame(message, seq), t_ms))


def test_boot_sends_hello_with_reset_cause_and_limits() -> None:
    device = Device(CFG)
    with pytest.raises(ProtocolError, match="boot"):
        device.feed(b"\x00", 0)
    [(seq, hello)] = replies(device.boot(0, ResetCause.EXTERNAL | ResetCause.BROWN_OUT))
    assert seq == 0
    assert hello == Hello(1, 0, 1, 10, 2000, 500, 4, 0x06, 10000)
    assert send(device, HelloRequest(), 33, 5) == [(33, hello)]


def test_lease_ends_at_exactly_its_ms() -> None:
    device = booted()
    assert send(device, play(250, (2, 180)), 1, 100) == [(1, Ack(1, AckStatus.EXECUTED))]
    device.tick(349)
    assert device.motors[2].intensity == 180 and device.motors[2].lease_end_ms == 350
    device.tick(350)
    assert device.motors[2].intensity == 0 and device.motors[2].lease_end_ms is None


def test_late_tick_records_the_exact_stop_time() -> None:
    device = booted()
    send(device, play(120, (1, 9)), 1, 0)
    send(device, play(300, (2, 9)), 2, 10)
    device.tick(5000)
    assert device.take_changes() == [
        MotorChange(0, 1, 9, ChangeCause.PLAY), MotorChange(10, 2, 9, ChangeCause.PLAY),
        MotorChange(120, 1, 0, ChangeCause.LEASE), MotorChange(310, 2, 0, ChangeCause.LEASE),
    ]
    assert device.take_changes() == []


def test_watchdog_fires_at_link_watchdog_ms() -> None:
    device = booted()
    send(device, play(2000, (0, 100), (9, 50)), 1, 1000)
    assert device.next_deadline_ms() == 1500
    device.tick(1499)
    assert device.active_mask() == 0b10_0000_0001
    device.tick(1500)
    assert device.active_mask() == 0
    assert [c.cause for c in device.take_changes()][-2:] == [ChangeCause.WATCHDOG] * 2


def test_every_intact_frame_feeds_the_watchdog_drops_do_not() -> None:
    device = booted()
    send(device, play(2000, (0, 100)), 1, 0)
    for t in (400, 800, 1200):  # PING, an unknown type (NAK), a bad length (NAK)
        frame = {400: encode_frame(Ping(), 2), 800: encode_raw(0x1C, 3, b""),
                 1200: encode_raw(0x15, 4, b"")}[t]
        device.feed(frame, t)
    bad = bytearray(encode_frame(Ping(), 5))
    bad[2] ^= 0x10
    assert device.feed(bytes(bad), 1650) == b""  # dropped: no answer, not fed
    device.tick(1699)
    assert device.motors[0].running
    device.tick(1700)
    assert not device.motors[0].running


def test_frame_arriving_at_the_deadline_is_too_late() -> None:
    device = booted()
    send(device, play(2000, (0, 100)), 1, 0)
    assert send(device, Ping(b"x"), 2, 500) == [(2, Pong(b"x"))]
    assert not device.motors[0].running


def test_duplicate_is_acked_with_status_1_and_not_executed() -> None:
    device = booted()
    frame = encode_frame(play(300, (4, 100)), 7)
    assert replies(device.feed(frame, 0)) == [(7, Ack(7, AckStatus.EXECUTED))]
    assert replies(device.feed(frame, 200)) == [(7, Ack(7, AckStatus.DUPLICATE))]
    assert device.motors[4].lease_end_ms == 300  # not renewed to 500
    assert len(device.take_changes()) == 1
    # A STOP retransmitted after the motor was restarted by nobody: still only acknowledged.
    send(device, Stop(4), 8, 210)
    assert send(device, Stop(4), 8, 220) == [(8, Ack(8, AckStatus.DUPLICATE))]
    assert device.last_command_seq == 8
    # Requests do not touch the memory; a HELLO request clears it.
    send(device, Ping(), 8, 230)
    assert device.last_command_seq == 8
    send(device, HelloRequest(), 0, 240)
    assert device.last_command_seq is None
    assert send(device, Stop(4), 8, 250) == [(8, Ack(8, AckStatus.EXECUTED))]


def test_newest_wins_and_unlisted_motors_are_unchanged() -> None:
    device = booted()
    send(device, play(400, (0, 100), (1, 50)), 1, 0)
    send(device, play(100, (0, 200)), 2, 100)
    assert (device.motors[0].intensity, device.motors[0].lease_end_ms) == (200, 200)
    assert (device.motors[1].intensity, device.motors[1].lease_end_ms) == (50, 400)


def test_lease_is_clamped_to_max_lease_ms() -> None:
    device = booted()
    assert send(device, play(5000, (3, 1)), 1, 10) == [(1, Ack(1, AckStatus.CLAMPED))]
    assert device.motors[3].lease_end_ms == 2010
    assert send(device, play(2000, (3, 1)), 2, 20) == [(2, Ack(2, AckStatus.EXECUTED))]


@pytest.mark.parametrize(
    ("pairs", "code"),
    [
        (((0, 100), (10, 100)), NakCode.BAD_MOTOR),
        (((0, 100), (0, 100)), NakCode.BAD_MOTOR),
        (((255, 1),), NakCode.BAD_MOTOR),
        (((0, 9), (1, 9), (2, 9), (3, 9), (4, 9)), NakCode.TOO_MANY_ACTIVE),
    ],
)
def test_refusal_is_atomic(pairs: tuple[tuple[int, int], ...], code: NakCode) -> None:
    device = booted()
    send(device, play(1000, (5, 77)), 1, 0)
    device.take_changes()
    before = device.motors
    assert send(device, play(300, *pairs), 2, 10) == [(2, Nak(2, code))]
    assert device.motors == before and device.take_changes() == []
    assert device.last_command_seq == 1  # a refused command is not remembered


def test_max_active_counts_motors_after_the_command() -> None:
    device = booted()
    send(device, play(1000, (0, 1), (1, 1), (2, 1), (3, 1)), 1, 0)
    assert send(device, play(1000, (4, 1)), 2, 1) == [(2, Nak(2, NakCode.TOO_MANY_ACTIVE))]
    assert send(device, play(1000, (0, 0), (4, 1)), 3, 2) == [(3, Ack(3, 0))]
    assert device.active_mask() == 0b11110
    device.feed(encode_frame(Ping(), 9), 400)
    device.feed(encode_frame(Ping(), 9), 800)
    device.tick(1000)  # motors 1..3 ran out, motor 4 runs to 1002
    assert device.active_mask() == 0b10000
    assert send(device, play(50, (5, 1), (6, 1), (7, 1)), 4, 1000) == [(4, Ack(4, 0))]


def test_continuous_on_time_cap() -> None:
    device = booted()
    for seq, t in enumerate(range(0, 8001, 400), start=1):
        # Renewals to t + 2000; the last, 8000 + 2000, is exactly the cap.
        assert send(device, play(2000, (5, 200)), seq, t) == [(seq, Ack(seq, 0))]
    assert device.motors[5].on_since_ms == 0 and device.motors[5].lease_end_ms == 10000
    # 8400 + 2000 - 0 = 10400 > 10000: refused, and the pair next to it is not run either.
    assert send(device, play(2000, (5, 200), (6, 9)), 99, 8400) == [
        (99, Nak(99, NakCode.ON_TIME_LIMIT))]
    assert not device.motors[6].running
    # A shorter renewal that stays within the cap is fine.
    assert send(device, play(1600, (5, 200)), 100, 8400) == [(100, Ack(100, 0))]
    for t in (8800, 9200, 9600):
        device.feed(encode_frame(Ping(), 0), t)
    device.tick(9999)
    assert device.motors[5].running
    device.tick(10000)
    assert not device.motors[5].running
    send(device, play(2000, (5, 200)), 101, 10000)
    assert device.motors[5].on_since_ms == 10000


def test_stop_one_and_every_motor() -> None:
    device = booted()
    send(device, play(1000, (0, 1), (1, 2), (2, 3)), 1, 0)
    assert send(device, Stop(1), 2, 5) == [(2, Ack(2, 0))]
    assert device.active_mask() == 0b101
    assert send(device, Stop(10), 3, 6) == [(3, Nak(3, NakCode.BAD_MOTOR))]
    assert send(device, Stop(0xFF), 4, 7) == [(4, Ack(4, 0))]
    assert device.active_mask() == 0


def test_zero_intensity_or_zero_lease_turns_off() -> None:
    device = booted()
    send(device, play(300, (0, 90), (1, 90)), 1, 0)
    send(device, play(300, (0, 0)), 2, 50)
    send(device, play(0, (1, 255)), 3, 60)
    assert device.active_mask() == 0


def test_status_reports_uptime_mask_and_counters() -> None:
    device = booted(1000)
    device.feed(b"\x00\x00" + encode_frame(Ping(), 1), 1000)  # flush zeros are not frames
    device.feed(b"\x05\x11\x00", 1005)  # bad COBS
    device.feed(bytes([9] * 40) + b"\x00", 1010)  # too long
    send(device, play(300, (1, 10), (3, 30)), 3, 1030)
    assert send(device, StatusRequest(), 77, 1040) == [(77, Status(40, 0b1010, 3, 2, 3))]


def test_every_intact_frame_gets_exactly_one_answer_in_order() -> None:
    device = booted()
    data = (encode_frame(Ping(b"a"), 1) + encode_raw(0x3F, 2, b"") + b"\x13\x00"
            + encode_frame(play(10, (0, 1)), 3) + encode_frame(StatusRequest(), 4))
    answers = replies(device.feed(data, 0))
    assert [seq for seq, _ in answers] == [1, 2, 3, 4]
    assert answers[1] == (2, Nak(2, NakCode.BAD_VERSION))


def test_reboot_stops_motors_and_forgets() -> None:
    device = booted()
    send(device, play(1000, (0, 1)), 1, 0)
    device.boot(100, ResetCause.WATCHDOG)
    assert device.active_mask() == 0 and device.last_command_seq is None
    assert device.take_changes()[-1] == MotorChange(100, 0, 0, ChangeCause.BOOT)
    assert device.hello().reset_cause == 0x08


def test_time_must_not_go_backwards() -> None:
    device = booted(50)
    with pytest.raises(ProtocolError, match="backwards"):
        device.tick(49)


@pytest.mark.parametrize(
    "kwargs",
    [{"motor_count": 17}, {"motor_count": 0}, {"max_active": 11}, {"max_on_ms": 1999},
     {"max_lease_ms": 0}, {"link_watchdog_ms": 70000}],
)
def test_device_config_is_checked(kwargs: dict[str, int]) -> None:
    with pytest.raises(ProtocolError, match="DeviceConfig"):
        DeviceConfig(**kwargs)
