"""The driver against a jacket: the emulator in process and on a pty, or `--jacket-port URL`.

Everything here is observed through the protocol (ACK status, STATUS `active_mask`) so it holds
for a real board too; where the target is an emulator its motor timeline is checked as well.
"""

from __future__ import annotations

import asyncio
import itertools
import time
from collections.abc import AsyncIterator

import pytest
from jacket_targets import JacketTarget

from firmware_protocol import AckStatus, MotorIntensity, NakCode, Play
from hapticchat.jacket import JacketDriver, Outcome
from hapticchat.settings import JacketSettings


async def open_driver(target: JacketTarget,
                      settings: JacketSettings | None = None) -> JacketDriver:
    emulator = target.emulator if target.url == "emulator" else None
    return await JacketDriver.open(target.url, settings or JacketSettings(), emulator=emulator)


@pytest.fixture
async def driver(jacket_target: JacketTarget) -> AsyncIterator[JacketDriver]:
    drv = await open_driver(jacket_target)
    yield drv
    await drv.close()


async def mask(driver: JacketDriver) -> int:
    return (await driver.status()).active_mask


async def test_open_waits_for_hello_and_reports_the_device(driver: JacketDriver) -> None:
    hello = driver.hello
    assert hello is not None and hello.protocol == 1
    assert 1 <= hello.motor_count <= 16 and 1 <= hello.max_active <= hello.motor_count
    info = driver.info()
    assert info.state == "ready" and info.hello == hello and info.stats.handshakes == 1


async def test_play_runs_the_motor_for_its_lease_then_it_stops_by_itself(
        driver: JacketDriver, jacket_target: JacketTarget) -> None:
    started = time.monotonic()
    result = await driver.play({1: 200}, 300)
    assert result.ok and result.ack_status is AckStatus.EXECUTED and result.tries == 1
    assert await mask(driver) == 0b10
    await asyncio.sleep(0.3 - (time.monotonic() - started) + 0.08)
    assert await mask(driver) == 0
    if jacket_target.emulator is not None:
        # the driver takes any time the command waited off its lease (here at most a few ms)
        sent = result.command
        assert isinstance(sent, Play) and 290 <= sent.lease_ms <= 300
        (interval,) = jacket_target.emulator.timeline.intervals(1)
        assert interval.end_ms is not None
        assert interval.end_ms - interval.start_ms == sent.lease_ms
        assert interval.max_intensity == 200


async def test_newest_command_wins_and_stop_ends_motors(driver: JacketDriver) -> None:
    assert (await driver.play({0: 100, 2: 100}, 2000)).ok
    assert (await driver.play({0: 0}, 2000)).ok  # intensity 0 turns motor 0 off now
    assert await mask(driver) == 0b100
    assert (await driver.play({3: 50}, 2000)).ok
    assert (await driver.stop(2)).ok
    assert await mask(driver) == 0b1000
    assert (await driver.stop()).ok
    assert await mask(driver) == 0


async def test_long_lease_is_clamped_and_acknowledged_so(driver: JacketDriver) -> None:
    assert driver.hello is not None
    result = await driver.play({0: 10}, driver.hello.max_lease_ms + 500)
    assert result.ok and result.ack_status is AckStatus.CLAMPED
    await driver.stop()


async def test_refusals_come_back_as_nak_and_change_nothing(driver: JacketDriver) -> None:
    hello = driver.hello
    assert hello is not None
    bad = await driver.play({hello.motor_count: 100}, 100)
    assert bad.outcome is Outcome.REFUSED and bad.nak_code is NakCode.BAD_MOTOR
    too_many = {m: 100 for m in range(min(hello.max_active + 1, hello.motor_count))}
    if len(too_many) > hello.max_active:
        refused = await driver.play(too_many, 500)
        assert refused.outcome is Outcome.REFUSED
        assert refused.nak_code is NakCode.TOO_MANY_ACTIVE
    assert await mask(driver) == 0


async def test_concurrent_callers_are_serialised_one_command_in_flight(
        jacket_target: JacketTarget) -> None:
    # What is tested is the order, not the link's timing. A CI run once had one of the 40 not
    # acknowledged (on the pty; 45 runs here, idle and with both cores busy, did not repeat
    # it): with leases of 2 s and no STOP, the only outcome timing can give is NO_ACK, every
    # try unanswered within the 20 ms default. So this driver waits longer for each ACK.
    driver = await open_driver(jacket_target, JacketSettings(ack_timeout_ms=250))
    try:
        # long leases: a queued PLAY is sent with its wait taken off its lease
        results = await asyncio.gather(*(driver.play([MotorIntensity(i % 4, 10 + i)], 2000)
                                         for i in range(40)))
        await driver.stop()
    finally:
        await driver.close()
    assert all(r.ok for r in results), [r for r in results if not r.ok]
    seqs = [r.seq for r in results]
    assert all(s is not None for s in seqs)
    # Each command got the next seq: none was sent before its predecessor was answered.
    assert [(b - a) % 256 for a, b in itertools.pairwise(seqs)] == [1] * 39


async def test_hold_renews_the_lease_until_release(driver: JacketDriver,
                                                   jacket_target: JacketTarget) -> None:
    driver.hold("touch", {4: 180}, 300)
    for _ in range(8):  # 0.8 s, past two leases: the motor must run the whole time
        await asyncio.sleep(0.1)
        assert await mask(driver) == 1 << 4
    driver.release("touch")
    await asyncio.sleep(0.05)
    assert await mask(driver) == 0
    if jacket_target.emulator is not None:
        (interval,) = jacket_target.emulator.timeline.intervals(4)
        assert interval.end_ms is not None and interval.end_ms - interval.start_ms >= 800


async def test_stop_all_ends_holds_and_motors_at_once(driver: JacketDriver) -> None:
    driver.hold("a", {1: 100, 2: 100}, 1000)
    await asyncio.sleep(0.1)
    assert await mask(driver) == 0b110
    driver.stop_all()
    await asyncio.sleep(0.1)
    assert await mask(driver) == 0
    await asyncio.sleep(0.6)  # and no renewal brings them back
    assert await mask(driver) == 0


async def test_idle_link_is_kept_alive_by_pings(driver: JacketDriver) -> None:
    before = driver.info().stats
    await asyncio.sleep(1.2)  # well past the 500 ms link watchdog
    after = driver.info()
    assert after.state == "ready" and after.reconnects == 0
    assert after.stats.frames_sent - before.frames_sent >= 6  # one PING per ~150 ms
    assert after.stats.frames_received - before.frames_received >= 6
    assert (await driver.play({0: 50}, 50)).ok


async def test_unplug_fails_commands_visibly_and_replug_reconnects(
        driver: JacketDriver, jacket_target: JacketTarget) -> None:
    if jacket_target.unplug is None or jacket_target.replug is None:
        pytest.skip("this target's cable cannot be pulled from a test")
    assert (await driver.play({0: 100}, 100)).ok
    jacket_target.unplug()
    failed = await driver.play({0: 100}, 100)
    assert failed.outcome is Outcome.DISCONNECTED
    jacket_target.replug()
    deadline = time.monotonic() + 3
    while not driver.connected and time.monotonic() < deadline:
        await asyncio.sleep(0.02)
    assert driver.connected and driver.info().reconnects == 1
    assert (await driver.play({0: 100}, 100)).ok
