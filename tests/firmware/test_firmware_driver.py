"""The project's JacketDriver against the real firmware in simavr, over the pty.

The driver opens the simulated jacket like a board, gets its HELLO, runs motors (the pins switch
in simulated time), holds a touch across several leases without a gap, and carries on after the
firmware's watchdog reset (the hang test build), as it must after a real board resets.
"""

from __future__ import annotations

import asyncio
import itertools
import os
from pathlib import Path

import pytest

from firmware_protocol import AckStatus, ResetCause, encode_raw
from firmware_protocol.sim import SimulatedJacket, high_fraction
from tests.firmware.fwlink import start_simulation

jacket = pytest.importorskip("hapticchat.jacket", reason="the jacket driver is not on this branch")
jacket_link = pytest.importorskip("hapticchat.jacket.link")
jacket_session = pytest.importorskip("hapticchat.jacket.session")

pytestmark = pytest.mark.firmware

PWM_PERIOD_US = 2040


async def test_driver_gets_hello_and_runs_pins(simavr_jacket: SimulatedJacket) -> None:
    sim = simavr_jacket
    driver = await jacket.JacketDriver.open(sim.port)
    try:
        hello = driver.hello
        assert hello is not None and hello.motor_count == 10
        assert hello.reset_cause == ResetCause.POWER_ON
        mark = sim.rx_mark()
        result = await driver.play({2: 128}, 300)
        assert result.ok and result.ack_status == AckStatus.EXECUTED
        # the PLAY's delimiter is the last one read before the ACK went out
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


async def test_driver_hold_keeps_a_motor_running_across_leases(
        simavr_jacket: SimulatedJacket) -> None:
    sim = simavr_jacket
    driver = await jacket.JacketDriver.open(sim.port)
    try:
        t0 = sim.now_us
        driver.hold("touch", {6: 255}, 150)  # renewed before each 150 ms lease ends
        await asyncio.sleep(1.0)
        driver.release("touch")
        await asyncio.sleep(0.4)
        events = [e for e in sim.events_for(6) if e.t_us >= t0]
        # on once, off once: the renewals left no gap across six leases
        assert [e.level for e in events] == [1, 0]
        assert events[1].t_us - events[0].t_us >= 900_000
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


async def test_touch_on_a_box_runs_that_boxs_motors(simavr_jacket: SimulatedJacket) -> None:
    from hapticchat.settings import JacketSettings

    sim = simavr_jacket
    settings = JacketSettings(port=sim.port, smooth_rendering=False)
    session = await jacket_session.JacketSession.open(settings)
    try:
        t0 = sim.now_us
        sent = session.touch(3, "down", 0.5, 0.5, 0.6)
        assert sent.levels and set(sent.levels) == set(session.layout.motors_for(3))
        await asyncio.sleep(0.5)
        t1 = sim.now_us
        session.touch(3, "up")
        await asyncio.sleep(0.3)
        for motor in range(10):
            events = [e for e in sim.events_for(motor) if e.t_us >= t0]
            if motor not in sent.levels:
                assert events == [], f"motor {motor} is not under box 3 but ran"
                continue
            rise = events[0].t_us + 2 * PWM_PERIOD_US
            periods = (t1 - rise) // PWM_PERIOD_US
            duty = high_fraction(events, rise, rise + periods * PWM_PERIOD_US)
            assert duty == pytest.approx(sent.levels[motor] / 255, abs=0.02)
            assert events[-1].level == 0  # released: off
    finally:
        await session.close()
