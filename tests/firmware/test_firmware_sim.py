"""The real jacket ELF on a simulated ATmega328P (simavr), spoken to over its pty with pyserial.

Pin times are simulated microseconds from the harness's log; "the frame's last byte" is the
moment the firmware read the frame's 0x00 delimiter from UDR0 (`rx_end_us`). The release build
is the reference build of PROTOCOL.md (10 motors, leases <= 2000 ms, watchdog 500 ms, 4 at once).
"""

from __future__ import annotations

import itertools
import random
import subprocess
from pathlib import Path

import pytest

from firmware_protocol import (
    Ack,
    AckStatus,
    DecodedFrame,
    Hello,
    HelloRequest,
    MotorIntensity,
    Nak,
    NakCode,
    Ping,
    Play,
    Pong,
    ResetCause,
    Status,
    StatusRequest,
    encode_frame,
    encode_raw,
)
from firmware_protocol.sim import PinEvent, SimulatedJacket, high_fraction
from tests.firmware.fwlink import SerialLink, start_simulation

pytestmark = pytest.mark.firmware

MOTORS = 10
PWM_PERIOD_US = 2040  # 255 steps of 8 us (config.h: JK_PWM_STEP_TICKS 16 at 0.5 us)
REFERENCE_HELLO = dict(fw_major=1, fw_minor=0, protocol=1, motor_count=MOTORS,
                       max_lease_ms=2000, link_watchdog_ms=500, max_active=4, max_on_ms=10000)


def handshake(link: SerialLink, seq: int = 100) -> Hello:
    """What the driver does after opening: flush byte, HELLO request (also a new session)."""
    link.write(b"\x00")
    reply = link.request(HelloRequest(), seq)
    assert reply.seq == seq and isinstance(reply.message, Hello)
    return reply.message


def play(link: SerialLink, seq: int, lease_ms: int, pairs: dict[int, int],
         sim: SimulatedJacket | None = None) -> tuple[DecodedFrame, int]:
    """Send a PLAY; return the answer and (with `sim`) when its last byte reached the firmware."""
    mark = sim.rx_mark() if sim else 0
    message = Play(lease_ms, tuple(MotorIntensity(m, v) for m, v in pairs.items()))
    reply = link.request(message, seq)
    return reply, sim.rx_end_since(mark) if sim else -1


def steady_duty(events: list[PinEvent], start_us: int, end_us: int) -> float:
    """Fraction high over whole PWM periods from the first rising edge after start_us (or over
    the window when the pin does not toggle: duty 255 is on throughout)."""
    rises = [e.t_us for e in events if e.level == 1 and e.t_us >= start_us]
    if not rises:
        return high_fraction(events, start_us, end_us)
    periods = (end_us - rises[0]) // PWM_PERIOD_US
    assert periods >= 10, f"window too short: {periods} periods"
    return high_fraction(events, rises[0], rises[0] + periods * PWM_PERIOD_US)


def section_sizes(elf: Path) -> dict[str, int]:
    out = subprocess.run(["avr-size", "-A", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    return {line.split()[0]: int(line.split()[1]) for line in out.splitlines()
            if line.startswith(".")}


def static_ram(elf: Path) -> int:
    size = section_sizes(elf)
    return size[".data"] + size[".bss"] + size.get(".noinit", 0)


def test_release_build_fits_the_budget(firmware_elf: Path) -> None:
    assert firmware_elf.with_suffix(".hex").is_file()
    size = section_sizes(firmware_elf)
    flash = size[".text"] + size[".data"]
    assert 0 < flash <= 8192, f"flash {flash} B over the 8 KB budget"
    ram = static_ram(firmware_elf)
    assert 0 < ram <= 1024 - 256, f"static RAM {ram} B leaves under 256 B of the 1 KB for stack"


def test_hello_reports_the_build_and_power_on(link: SerialLink) -> None:
    hello = handshake(link, seq=7)
    assert hello == Hello(reset_cause=ResetCause.POWER_ON, **REFERENCE_HELLO)


@pytest.mark.parametrize("pairs", [{0: 26, 1: 128, 2: 204, 3: 255}, {4: 1, 5: 64, 6: 191, 9: 254}],
                         ids=["26-128-204-255", "1-64-191-254"])
def test_play_switches_pins_with_the_duty_and_lease(
        simavr_jacket: SimulatedJacket, link: SerialLink, pairs: dict[int, int]) -> None:
    sim = simavr_jacket
    handshake(link)
    lease_ms = 300
    reply, t_frame = play(link, 1, lease_ms, pairs, sim)
    assert reply.message == Ack(1, AckStatus.EXECUTED)
    lease_end = t_frame + lease_ms * 1000
    sim.wait_sim_us(lease_end + 20_000)
    for motor in range(MOTORS):
        events = [e for e in sim.events_for(motor) if e.t_us >= t_frame]
        if motor not in pairs:
            assert events == [], f"motor {motor} was not in the PLAY but its pin moved"
            continue
        assert events[0].level == 1
        on_after_us = events[0].t_us - t_frame
        assert 0 < on_after_us <= 5000, f"motor {motor} on {on_after_us} us after the frame"
        # low from at most 2 ms after the lease end on, and still pulsing in the period before
        # it (a PWM pin's last fall can be a PWM edge up to one period before the lease end)
        assert events[-1].level == 0
        assert events[-1].t_us <= lease_end + 2000, f"motor {motor} still on after lease end"
        if pairs[motor] == 255:  # always on: its one fall is the lease end itself
            assert abs(events[-1].t_us - lease_end) <= 2000, f"motor {motor}"
        else:
            last_rise = max(e.t_us for e in events if e.level == 1)
            assert last_rise >= lease_end - PWM_PERIOD_US - 2000, f"motor {motor} stopped early"
        duty = steady_duty(events, t_frame + 5000, lease_end - 5000)
        assert duty == pytest.approx(pairs[motor] / 255, abs=0.02), f"motor {motor}"


def test_silent_host_stops_everything_at_the_link_watchdog(
        simavr_jacket: SimulatedJacket, link: SerialLink) -> None:
    sim = simavr_jacket
    watchdog_ms = handshake(link).link_watchdog_ms
    reply, t_last = play(link, 1, 2000, {0: 100, 7: 255}, sim)
    assert reply.message == Ack(1, AckStatus.EXECUTED)
    sim.wait_sim_us(t_last + (watchdog_ms + 200) * 1000)
    for motor in (0, 7):
        events = sim.events_for(motor)
        assert events[-1].level == 0
        stopped_after_us = events[-1].t_us - t_last
        assert abs(stopped_after_us - watchdog_ms * 1000) <= 2000, (
            f"motor {motor} stopped {stopped_after_us} us after the last frame")


def test_corrupt_frames_and_garbage_change_no_motor(
        simavr_jacket: SimulatedJacket, link: SerialLink) -> None:
    sim = simavr_jacket
    handshake(link)
    reply, t_start = play(link, 1, 1500, {2: 100}, sim)
    assert reply.message == Ack(1, AckStatus.EXECUTED)
    other = encode_frame(Play(1000, (MotorIntensity(5, 200),)), 2)  # would start motor 5
    bad_crc = other[:-3] + bytes([other[-3] ^ 0x01]) + other[-2:]
    truncated = other[:4] + b"\x00"                      # COBS block runs past the end
    too_long = bytes(range(1, 41)) + b"\x00"             # 40 encoded bytes
    bad_version = encode_raw(0x24, 33, bytes(Play(1000, (MotorIntensity(5, 200),))))
    garbage = bytes(random.Random(8).randrange(256) for _ in range(300)) + b"\x00"
    resync = encode_frame(Ping(b"ok"), 9)
    stream = bad_crc + truncated + too_long + bad_version + garbage + resync
    mark = sim.rx_mark()
    link.write(stream)
    replies = link.until(9)
    answers = [r for r in replies if isinstance(r, DecodedFrame)]
    assert all(isinstance(r.message, Nak | Pong) for r in answers), answers
    assert Nak(33, NakCode.BAD_VERSION) in [r.message for r in answers]
    assert answers[-1].seq == 9 and answers[-1].message == Pong(b"ok")
    t_end = sim.rx_end_since(mark, stream.count(0))
    status = link.request(StatusRequest(), 10).message
    assert isinstance(status, Status)
    assert status.active_mask == 1 << 2
    assert status.rx_bad >= 3  # bad CRC, broken COBS, too long (+ whatever the garbage gave)
    sim.wait_sim_us(t_end + 10_000)
    for motor in range(MOTORS):
        if motor != 2:
            assert [e for e in sim.events_for(motor) if e.t_us > t_start] == [], motor
    duty = steady_duty(sim.events_for(2), t_start + 5000, t_end + 5000)
    assert duty == pytest.approx(100 / 255, abs=0.02)
    # resynchronised for commands too: the frame refused as corrupt now runs when sent intact
    intact, t_play = play(link, 2, 200, {5: 200}, sim)
    assert intact.message == Ack(2, AckStatus.EXECUTED)
    sim.wait_sim_us(t_play + 10_000)
    assert any(e.level == 1 and e.t_us > t_play for e in sim.events_for(5))


def test_flood_of_frames_neither_locks_up_nor_resets(
        simavr_jacket: SimulatedJacket, link: SerialLink, firmware_elf: Path) -> None:
    sim = simavr_jacket
    handshake(link)
    assert play(link, 1, 2000, {1: 128})[0].message == Ack(1, AckStatus.EXECUTED)
    mark = sim.rx_mark()
    before = link.request(StatusRequest(), 2).message
    assert isinstance(before, Status)
    t_flood = sim.rx_end_since(mark)
    flood = bytearray()
    for i in range(400):  # about 0.35 s of back-to-back bytes at 115200 baud
        kind = i % 4
        if kind == 0:
            flood += encode_frame(Play(2000, (MotorIntensity(1, 128),)), (10 + i // 4) & 0xFF)
        elif kind == 1:
            flood += encode_frame(Ping(bytes([i & 0xFF, 0, 1, 2])), i & 0xFF)
        elif kind == 2:
            flood += encode_frame(StatusRequest(), i & 0xFF)
        else:
            flood += b"\x00\x00"
    link.write(bytes(flood))
    replies = []
    for k in range(5):  # keep the link watchdog fed after the flood, as the driver's pings do
        replies += link.quiet(0.15)
        link.send(Ping(b"k"), 200 + k)
    link.send(Ping(b"end"), 77)
    replies += link.until(77)
    messages = [r.message for r in replies if isinstance(r, DecodedFrame)]
    assert len(messages) >= 100, "the device stopped answering during the flood"
    assert not any(isinstance(m, Hello) for m in messages), "the device reset during the flood"
    assert messages[-1] == Pong(b"end")
    mark = sim.rx_mark()
    after = link.request(StatusRequest(), 78).message
    assert isinstance(after, Status)
    t_after = sim.rx_end_since(mark)
    elapsed_ms = (t_after - t_flood) / 1000
    assert after.uptime_ms - before.uptime_ms == pytest.approx(elapsed_ms, abs=5)
    assert after.active_mask == 1 << 1
    # the PWM never paused: motor 1's pin kept toggling through the whole flood
    edges = [e.t_us for e in sim.events_for(1) if t_flood <= e.t_us <= t_after]
    assert max(b - a for a, b in itertools.pairwise(edges)) < PWM_PERIOD_US
    # RAM budget with the stack's measured high-water mark (the firmware paints free RAM)
    info = sim.close()
    assert info is not None and info["stack_peak_bytes"] > 0
    assert static_ram(firmware_elf) + info["stack_peak_bytes"] <= 1024, info


def test_hung_main_loop_is_reset_by_the_watchdog(hang_elf: Path, harness: Path) -> None:
    with start_simulation(hang_elf, harness) as sim:
        link = SerialLink(sim.port)
        try:
            assert handshake(link).reset_cause == ResetCause.POWER_ON
            assert play(link, 1, 1500, {0: 128})[0].message == Ack(1, AckStatus.EXECUTED)
            mark = sim.rx_mark()
            link.write(encode_raw(0x1F, 5, b""))  # test build only: type 0xF hangs the main loop
            [boot] = link.frames(1, timeout_s=3.0)
            assert isinstance(boot, DecodedFrame) and boot.seq == 0
            assert boot.message == Hello(reset_cause=ResetCause.WATCHDOG, **REFERENCE_HELLO)
            t_hang = sim.rx_end_since(mark)
            sim.wait_for(lambda: sim.tx_end_us[-1] > t_hang, 2.0, "the boot HELLO's delimiter")
            t_hello = sim.tx_end_us[-1]
            assert 200_000 <= t_hello - t_hang <= 300_000, t_hello - t_hang
            events = [e for e in sim.events_for(0) if e.t_us > t_hang]
            # interrupts (PWM) kept running while the loop hung: the watchdog is not fed there
            assert any(e.level == 1 and e.t_us > t_hang + 100_000 for e in events)
            assert events[-1].level == 0 and events[-1].t_us < t_hello
            # the link carries on: new session, the same seq numbers are new commands again
            assert handshake(link, seq=1).reset_cause == ResetCause.WATCHDOG
            reply, t_play = play(link, 1, 200, {3: 255}, sim)
            assert reply.message == Ack(1, AckStatus.EXECUTED)
            sim.wait_sim_us(t_play + 10_000)
            assert any(e.level == 1 and e.t_us > t_play for e in sim.events_for(3))
        finally:
            link.close()


def test_duplicate_is_acked_not_executed_and_refusals_change_nothing(
        simavr_jacket: SimulatedJacket, link: SerialLink) -> None:
    sim = simavr_jacket
    handshake(link)
    frame = encode_frame(Play(200, (MotorIntensity(4, 255),)), 21)
    mark = sim.rx_mark()
    link.write(frame)
    assert link.frames(1)[0] == DecodedFrame(21, Ack(21, AckStatus.EXECUTED))
    t_first = sim.rx_end_since(mark)
    sim.wait_sim_us(t_first + 100_000)
    link.write(frame)  # a retransmission 100 ms later: acknowledged, lease not restarted
    assert link.frames(1)[0] == DecodedFrame(21, Ack(21, AckStatus.DUPLICATE))
    # five motors at once is over max_active 4, and motor 10 does not exist: refused whole
    too_many = {0: 9, 1: 9, 2: 9, 3: 9, 5: 9}
    assert play(link, 22, 500, too_many)[0].message == Nak(22, NakCode.TOO_MANY_ACTIVE)
    assert play(link, 23, 500, {0: 9, 10: 9})[0].message == Nak(23, NakCode.BAD_MOTOR)
    sim.wait_sim_us(t_first + 230_000)
    events = [e for e in sim.pin_events if e.t_us > t_first]
    assert [(e.motor, e.level) for e in events] == [(4, 1), (4, 0)]
    assert abs(events[1].t_us - (t_first + 200_000)) <= 2000  # the first lease, not renewed


def test_port_can_be_closed_and_reopened(simavr_jacket: SimulatedJacket) -> None:
    for seq in (1, 2):  # as the driver does after an unplug: reopen, flush, HELLO request
        link = SerialLink(simavr_jacket.port)
        try:
            assert handshake(link, seq).motor_count == MOTORS
        finally:
            link.close()


def test_pulled_cable_stops_the_board_and_replug_powers_it_on(
        firmware_elf: Path, harness: Path) -> None:
    with start_simulation(firmware_elf, harness, pluggable=True) as sim:
        link = SerialLink(sim.port)
        try:
            handshake(link)
            assert play(link, 1, 1500, {0: 255})[0].message == Ack(1, AckStatus.EXECUTED)
            sim.wait_sim_us(sim.now_us + 50_000)
            sim.unplug()  # a bus-powered Uno loses power with its USB cable
        finally:
            link.close()
        t_unplug = sim.plug_events[-1][0]
        [on, off] = sim.events_for(0)
        assert on.level == 1 and off.level == 0 and 0 <= off.t_us - t_unplug <= 1000
        sim.replug()
        sim.wait_booted()
        link = SerialLink(sim.port)  # the same path, a new pty behind it
        try:
            assert handshake(link).reset_cause == ResetCause.POWER_ON
            reply, t_play = play(link, 1, 200, {0: 255}, sim)
            assert reply.message == Ack(1, AckStatus.EXECUTED)  # nothing remembered: seq 1 is new
            sim.wait_sim_us(t_play + 10_000)
            assert sim.events_for(0)[-1].level == 1
        finally:
            link.close()
