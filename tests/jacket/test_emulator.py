"""The emulator's transports, timeline and cable: pty unplug/replug mid-stream, TCP, watchdog."""

from __future__ import annotations

import asyncio
import os
import time
from pathlib import Path

import pytest
import serial

from firmware_protocol import (
    ChangeCause,
    DecodedFrame,
    Direction,
    FrameDecoder,
    Hello,
    HelloRequest,
    MotorIntensity,
    Play,
    encode_frame,
)
from hapticchat.jacket import JacketDriver, JacketEmulator, Outcome
from hapticchat.jacket.emulator_io import PtyEmulator, TcpEmulator
from hapticchat.settings import JacketSettings


def test_timeline_records_each_motor_on_off_at_its_millisecond() -> None:
    now = [1000.0]
    emulator = JacketEmulator(clock_ms=lambda: now[0])
    emulator.boot()
    emulator.receive(encode_frame(Play(250, (MotorIntensity(2, 90), MotorIntensity(5, 30))), 1))
    now[0] = 1100.0
    emulator.receive(encode_frame(Play(50, (MotorIntensity(2, 200),)), 2))
    now[0] = 2000.0
    emulator.tick()
    intervals = emulator.timeline.intervals()
    assert [(i.motor, i.start_ms, i.end_ms, i.max_intensity) for i in intervals] == [
        (2, 1000, 1150, 200), (5, 1000, 1250, 30)]
    assert emulator.timeline.levels_at(1120) == (0, 0, 200, 0, 0, 30, 0, 0, 0, 0)
    assert [e.seq for e in emulator.executed] == [1, 2]


def test_pty_speaks_raw_bytes_paced_at_the_baud_rate() -> None:
    emulator = JacketEmulator()
    pty = PtyEmulator(emulator, baud=115200)
    try:
        with serial.Serial(pty.path, 115200, timeout=1) as port:
            port.reset_input_buffer()
            request = encode_frame(HelloRequest(), 7)
            start = time.monotonic()
            port.write(request)
            data = b""
            while not data.endswith(b"\x00"):
                data += port.read(1)
            elapsed_ms = (time.monotonic() - start) * 1000
        frames = [f for f in FrameDecoder(Direction.TO_HOST).feed(data)
                  if isinstance(f, DecodedFrame)]
        assert frames[-1].seq == 7 and isinstance(frames[-1].message, Hello)
        # 6 bytes in + 18 bytes out at 86.8 us each: at least 2.0 ms on the wire.
        assert elapsed_ms >= (len(request) + len(data)) * 10_000 / 115200 / 1000 * 0.95
    finally:
        pty.close()
    assert not os.path.exists(pty.path)


async def test_pty_unplug_and_replug_mid_stream_recovers_without_restart() -> None:
    emulator = JacketEmulator()
    pty = PtyEmulator(emulator)
    driver = await JacketDriver.open(pty.path, JacketSettings())
    try:
        results = []
        for i in range(300):
            if i == 100:
                pty.unplug()
            if i == 150:
                pty.replug()
            results.append(await driver.play({i % 4: 100}, 100))
            await asyncio.sleep(0.004)
        before = [r for r in results[:100]]
        assert all(r.ok for r in before)
        gap = results[100:150]
        assert all(r.outcome is Outcome.DISCONNECTED for r in gap), "failures are reported"
        after = results[150:]
        first_ok = next(i for i, r in enumerate(after) if r.ok)
        assert all(r.ok for r in after[first_ok:])
        assert first_ok * 0.004 < 1.5  # back within the reconnect backoff, same driver
        info = driver.info()
        assert info.reconnects >= 1 and info.stats.handshakes == 2 and info.state == "ready"
        assert emulator.boots == 2
        boots = [c for c in emulator.timeline.changes if c.cause is ChangeCause.BOOT]
        assert all(c.intensity == 0 for c in boots)  # unplugging stopped what ran
    finally:
        await driver.close()
        pty.close()


async def test_tcp_socket_url_reaches_the_emulator() -> None:
    emulator = JacketEmulator()
    tcp = TcpEmulator(emulator)
    try:
        driver = await JacketDriver.open(tcp.url, JacketSettings())
        result = await driver.play({3: 77}, 120)
        assert result.ok and (await driver.status()).active_mask == 1 << 3
        await driver.close()
    finally:
        tcp.close()
    ran = emulator.executed[0].command
    assert isinstance(ran, Play) and ran.pairs == (MotorIntensity(3, 77),)
    assert 115 <= ran.lease_ms <= 120  # less any ms the command waited in the driver


async def test_watchdog_stops_motors_when_the_host_goes_silent() -> None:
    emulator = JacketEmulator()
    pty = PtyEmulator(emulator)
    try:
        with serial.Serial(pty.path, 115200, timeout=0.2) as port:
            port.write(b"\x00" + encode_frame(Play(2000, (MotorIntensity(1, 255),)), 1))
            time.sleep(0.05)
            sent_ms = emulator.now_ms()
            time.sleep(0.7)  # no PING: the 500 ms link watchdog must end the 2 s lease
        (interval,) = emulator.timeline.intervals(1)
        assert interval.end_ms is not None
        assert interval.end_ms - interval.start_ms == 500
        assert interval.end_ms <= sent_ms + 500
        assert emulator.timeline.changes[-1].cause is ChangeCause.WATCHDOG
    finally:
        pty.close()


# pyserial 3.5's spy:// handler never closes its log file (a ResourceWarning at collection).
@pytest.mark.filterwarnings("ignore::ResourceWarning")
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
async def test_spy_url_logs_every_byte_of_the_session(tmp_path: Path) -> None:
    emulator = JacketEmulator()
    pty = PtyEmulator(emulator)
    log = tmp_path / "spy.txt"
    try:
        driver = await JacketDriver.open(f"spy://{pty.path}?file={log}", JacketSettings())
        assert (await driver.play({2: 33}, 100)).ok
        await driver.close()
    finally:
        pty.close()
    text = log.read_text()
    # the flush byte and the HELLO request, as the driver sends them after opening
    assert "TX   0000  00 05 11 " in text and " RX " in text
