"""The project's JacketDriver against the jacket emulator and the real firmware in simavr alike.

The behavioural tests are parametrised over both backends and read each one's own record of
what the motors did (the emulator's timeline; the firmware's pin log, PWM pulses merged into
on-intervals), so passing on both shows the emulator behaves like the firmware. Tests that need
the real chip (PWM duty and latency in simulated time, a watchdog reset) run on simavr only.
"""

from __future__ import annotations

import asyncio
import itertools
import os
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from firmware_protocol import AckStatus, DeviceConfig, Play, ResetCause, encode_raw
from firmware_protocol.sim import SimulatedJacket, high_fraction
from tests.firmware.fwlink import start_simulation

jacket = pytest.importorskip("hapticchat.jacket", reason="the jacket driver is not on this branch")
jacket_link = pytest.importorskip("hapticchat.jacket.link")
jacket_session = pytest.importorskip("hapticchat.jacket.session")

pytestmark = pytest.mark.firmware

PWM_PERIOD_US = 2040
MOTORS = 10


@dataclass
class Backend:
    """One jacket to drive: how to reach it and what its motors did (on-intervals in ms)."""

    name: str
    url: str
    emulator: Any
    intervals: Callable[[int], list[tuple[float, float | None]]]


def pin_intervals(sim: SimulatedJacket, motor: int) -> list[tuple[float, float | None]]:
    """Motor on-intervals from its pin log: PWM pulses less than a period apart are one run."""
    out: list[tuple[float, float | None]] = []
    start: int | None = None
    last_fall: int | None = None
    for event in sim.events_for(motor):
        if event.level == 1:
            if start is None or last_fall is None or event.t_us - last_fall > PWM_PERIOD_US:
                if start is not None and last_fall is not None:
                    out.append((start / 1000, last_fall / 1000))
                start = event.t_us
            last_fall = None
        else:
            last_fall = event.t_us
    if start is not None:
        out.append((start / 1000, None if last_fall is None else last_fall / 1000))
    return out


@pytest.fixture(params=["emulator", "simavr"])
async def backend(request: pytest.FixtureRequest) -> AsyncIterator[Backend]:
    if request.param == "emulator":
        emulator = jacket.JacketEmulator(DeviceConfig())

        def timeline(motor: int) -> list[tuple[float, float | None]]:
            return [(i.start_ms, i.end_ms) for i in emulator.timeline.intervals(motor)]

        yield Backend("emulator", "emulator", emulator, timeline)
        return
    sim = request.getfixturevalue("simavr_jacket")
    yield Backend("simavr", sim.port, None, lambda motor: pin_intervals(sim, motor))


async def open_driver(backend: Backend, **kwargs: Any) -> Any:
    """The driver with a looser ACK timeout than the default 20 ms x 3: these tests are about
    what the motors do, and a real-time simulation on a loaded machine can stall for 60 ms."""
    from hapticchat.settings import JacketSettings

    settings = JacketSettings(ack_timeout_ms=100)
    return await jacket.JacketDriver.open(backend.url, settings, emulator=backend.emulator,
                                          **kwargs)


async def test_driver_gets_the_hello(backend: Backend) -> None:
    driver = await open_driver(backend)
    try:
        hello = driver.hello
        # the emulator plays an Uno reset by opening the port; the simulated chip just powered
        # on (a pty has no DTR line to reset it with)
        assert hello is not None
        assert hello.reset_cause in (ResetCause.POWER_ON, ResetCause.EXTERNAL)
        assert (hello.motor_count, hello.max_lease_ms, hello.link_watchdog_ms, hello.max_active,
                hello.max_on_ms) == (MOTORS, 2000, 500, 4, 10000)
    finally:
        await driver.close()


async def test_play_runs_a_motor_for_its_lease(backend: Backend) -> None:
    driver = await open_driver(backend)
    try:
        result = await driver.play({2: 255}, 300)
        assert result.ok and result.ack_status == AckStatus.EXECUTED
        # The driver sends a PLAY's lease less the time it waited to go out, so the motor
        # stops when the caller meant: on a loaded machine the sent lease is a few ms short.
        sent = result.command
        assert isinstance(sent, Play) and 250 <= sent.lease_ms <= 300
        await asyncio.sleep(0.45)
        [(start, end)] = backend.intervals(2)
        assert end is not None and end - start == pytest.approx(sent.lease_ms, abs=2)
        assert all(backend.intervals(m) == [] for m in range(MOTORS) if m != 2)
    finally:
        await driver.close()


async def test_hold_keeps_a_motor_running_across_leases(backend: Backend) -> None:
    driver = await open_driver(backend)
    try:
        driver.hold("touch", {6: 255}, 250)  # renewed before each 250 ms lease ends
        await asyncio.sleep(1.2)
        driver.release("touch")
        await asyncio.sleep(0.5)
        [(start, end)] = backend.intervals(6)  # one run: the renewals left no gap
        assert end is not None and 1100 <= end - start <= 1200 + 250 + 100
    finally:
        await driver.close()


async def test_touch_on_a_box_runs_that_boxs_motors(backend: Backend) -> None:
    from hapticchat.settings import JacketSettings

    settings = JacketSettings(port=backend.url, smooth_rendering=False, ack_timeout_ms=100)
    session = await jacket_session.JacketSession.open(settings, emulator=backend.emulator)
    try:
        sent = session.touch(3, "down", 0.5, 0.5, 0.6)
        assert sent.levels and set(sent.levels) == set(session.layout.motors_for(3))
        await asyncio.sleep(0.5)
        session.touch(3, "up")
        await asyncio.sleep(0.3)
        for motor in range(MOTORS):
            runs = backend.intervals(motor)
            if motor not in sent.levels:
                assert runs == [], f"motor {motor} is not under box 3 but ran"
            else:
                [(start, end)] = runs
                assert end is not None and end - start >= 450
    finally:
        await session.close()


# -- the real chip only ------------------------------------------------------------------------


async def test_driver_play_switches_pins_with_the_duty(simavr_jacket: SimulatedJacket) -> None:
    sim = simavr_jacket
    driver = await jacket.JacketDriver.open(sim.port)
    try:
        mark = sim.rx_mark()
        result = await driver.play({2: 128}, 300)
        assert result.ok and result.ack_status == AckStatus.EXECUTED
        sim.sync()  # the ACK has arrived, so its events are logged: the PLAY's delimiter is
        # the last one read before the ACK went out
        t_frame = max(t for t in sim.rx_end_us[mark:] if t <= sim.tx_end_us[-1])
        sim.wait_sim_us(t_frame + 320_000)
        events = [e for e in sim.events_for(2) if e.t_us >= t_frame]
        assert 0 < events[0].t_us - t_frame <= 5000
        rise = events[0].t_us + 2 * PWM_PERIOD_US
        duty = high_fraction(events, rise, rise + 100 * PWM_PERIOD_US)
        assert duty == pytest.approx(128 / 255, abs=0.02)
        assert events[-1].level == 0 and events[-1].t_us <= t_frame + 302_000
    finally:
        await driver.close()


async def test_driver_carries_on_after_a_watchdog_reset(hang_elf: Path, harness: Path) -> None:
    with start_simulation(hang_elf, harness) as sim:
        events: list[object] = []
        driver = await jacket.JacketDriver.open(sim.port, on_event=events.append)
        try:
            assert (await driver.play({0: 200}, 1000)).ok
            # a second writer on the pty sends the test build's "hang the main loop" frame
            fd = os.open(sim.port, os.O_WRONLY | os.O_NOCTTY)
            try:
                os.write(fd, encode_raw(0x1F, 5, b""))
            finally:
                os.close(fd)
            for _ in range(40):  # the watchdog resets the chip ~256 ms later: HELLO seq 0
                await asyncio.sleep(0.05)
                if any(isinstance(e, jacket_link.DeviceRebooted) for e in events):
                    break
            rebooted = [e for e in events if isinstance(e, jacket_link.DeviceRebooted)]
            assert rebooted, f"the driver saw no reboot: {events}"
            assert rebooted[0].hello.reset_cause & ResetCause.WATCHDOG
            mark = len(sim.pin_events)
            result = await driver.play({3: 255}, 200)
            assert result.ok, result
            await asyncio.sleep(0.1)
            assert any(e.motor == 3 and e.level == 1
                       for e in itertools.islice(sim.pin_events, mark, None))
        finally:
            await driver.close()
