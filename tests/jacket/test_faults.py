"""Through a link that drops, corrupts and duplicates bytes, commands run exactly once or fail
visibly, and no motor outlives its lease (the link's safety requirements)."""

from __future__ import annotations

import asyncio
from collections import Counter

import pytest

from firmware_protocol import DeviceConfig, MotorIntensity, Play
from hapticchat import clock
from hapticchat.jacket import (
    EmulatorPort,
    FaultRates,
    FaultyPort,
    HostLink,
    JacketDriver,
    JacketEmulator,
    LinkTiming,
    Outcome,
)
from hapticchat.jacket.emulator import ExecutedCommand, MotorTimeline
from hapticchat.jacket.virtual import VirtualWire

ONE_PERCENT = FaultRates(drop=0.01, corrupt=0.01, duplicate=0.01)


def unique_play(i: int) -> Play:
    # (motor, intensity) differ for every i < 1020 and (motor, intensity, lease) for i < 10200,
    # so an execution names its command (the driver may shorten a lease that waited).
    return Play(50 + (i // 1020) % 200, (MotorIntensity(i % 4, 1 + (i // 4) % 255),))


def key(play: Play) -> tuple[MotorIntensity, ...]:
    return play.pairs


Key = tuple[MotorIntensity, ...]


def check_exactly_once(submitted: dict[Key, bool],
                       executed: list[ExecutedCommand]) -> Counter[Key]:
    runs = Counter(key(e.command) for e in executed if isinstance(e.command, Play))
    assert set(runs) <= set(submitted), "the device ran a command nobody sent"
    assert max(runs.values()) == 1, "a command ran twice"
    missing = [k for k, ok in submitted.items() if ok and runs[k] != 1]
    assert not missing, f"{len(missing)} commands reported done but never ran"
    return runs


def check_leases(timeline: MotorTimeline, executed: list[ExecutedCommand],
                 asked: dict[Key, tuple[float, int]], end_ms: int) -> int:
    """Every on-interval ends within lease + 50 ms of when the caller asked for its last PLAY
    (`asked`: command -> (time asked, lease asked))."""
    worst = -10**9
    for interval in timeline.intervals():
        stop = interval.end_ms if interval.end_ms is not None else end_ms
        plays = [e for e in executed if isinstance(e.command, Play)
                 and e.command.pairs[0].motor == interval.motor
                 and interval.start_ms <= e.t_ms < stop]
        assert plays, f"{interval} began without a PLAY"
        last = plays[-1].command
        assert isinstance(last, Play)
        asked_ms, lease_ms = asked[key(last)]
        over = stop - (asked_ms + lease_ms)
        worst = max(worst, int(over))
        assert over <= 50, f"{interval} ran {over:.1f} ms past lease {lease_ms} of {last}"
    return worst


def test_10000_plays_through_1_percent_faults_run_exactly_once_or_fail() -> None:
    wire: VirtualWire | None = None
    emulator = JacketEmulator(DeviceConfig(), clock_ms=lambda: wire.clock_ms() if wire else 0.0)
    link = HostLink(LinkTiming(ack_timeout_ms=20, tries=3))
    wire = VirtualWire(link, emulator, faults=ONE_PERCENT, seed=7)
    wire.boot_and_connect()
    submitted: dict[Key, bool] = {}
    asked: dict[Key, tuple[float, int]] = {}
    for i in range(10_000):
        play = unique_play(i)
        if i % 1020 == 0:  # pairs repeat every 1020 commands: check each block on its own
            check_block(submitted, asked, emulator, wire.t_ms)
        ticket = wire.submit(play)
        asked[key(play)] = (wire.t_ms, play.lease_ms)
        wire.run_until(lambda t=ticket: t in wire.results, 10_000)  # type: ignore[misc]
        submitted[key(play)] = wire.results[ticket].ok
        if i % 1000 == 999:
            wire.run_for(700)  # idle past the watchdog: PINGs must keep the link
    wire.run_for(1000)
    check_block(submitted, asked, emulator, wire.t_ms)
    outcomes = Counter(r.outcome for r in wire.results.values())
    assert sum(outcomes.values()) == 10_000
    assert set(outcomes) <= {Outcome.ACKED, Outcome.NO_ACK, Outcome.DISCONNECTED}
    assert outcomes[Outcome.ACKED] >= 8_500  # 3 % of bytes damaged, 3 tries
    faults = wire.to_device.counts
    assert faults.dropped > 1000 and faults.corrupted > 1000 and faults.duplicated > 1000
    assert link.stats.retransmissions > 1000


def check_block(submitted: dict[Key, bool], asked: dict[Key, tuple[float, int]],
                emulator: JacketEmulator, t_ms: int) -> None:
    """Check the commands since the last block, then start a new one."""
    if submitted:
        check_exactly_once(submitted, emulator.executed)
        emulator.tick(t_ms)
        check_leases(emulator.timeline, emulator.executed, asked, t_ms)
    submitted.clear()
    asked.clear()
    emulator.executed.clear()
    emulator.timeline.changes = [c for c in emulator.timeline.changes if c.t_ms > t_ms]


# Wall-clock real-time test: a 2-core machine under load can stall a thread for tens of ms,
# so a failure is retried; the virtual-time tests check the same bounds deterministically.
@pytest.mark.flaky(reruns=2, reruns_delay=1)
@pytest.mark.slow
async def test_real_driver_through_faulty_port_runs_each_play_once_or_reports_it() -> None:
    emulator = JacketEmulator(DeviceConfig())
    emulator.start_ticker()
    ports: list[FaultyPort] = []

    def factory() -> FaultyPort:
        port = FaultyPort(EmulatorPort(emulator, timeout=0.05), ONE_PERCENT, seed=len(ports))
        ports.append(port)
        return port

    driver = JacketDriver(factory, url="faulty-emulator", timing=LinkTiming())
    await driver.start()
    submitted: dict[Key, bool] = {}
    asked: dict[Key, tuple[float, int]] = {}
    try:
        for i in range(1000):
            play = unique_play(i)
            # the emulator's clock counts whole ms: 1 ms earlier covers the truncation
            asked[key(play)] = (clock.now_ms() - 1, play.lease_ms)
            result = await driver.play(play.pairs, play.lease_ms)
            submitted[key(play)] = result.ok
            assert result.ok or result.outcome in (Outcome.NO_ACK, Outcome.DISCONNECTED)
    finally:
        await driver.close()
        await asyncio.sleep(0.3)
        emulator.tick()
        emulator.stop_ticker()
    assert sum(submitted.values()) >= 850
    check_exactly_once(submitted, emulator.executed)
    # the driver's last STOP ends everything; the lease check covers the PLAYs before it
    plays_only = [e for e in emulator.executed if isinstance(e.command, Play)]
    timeline = MotorTimeline(emulator.config.motor_count)
    timeline.extend([c for c in emulator.timeline.changes if c.cause.value != "boot"])
    check_leases(timeline, plays_only, asked, emulator.now_ms())
