"""The wearer's side as the call drives it: touches on boxes -> held motors -> stop."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator

import pytest

from hapticchat.jacket import JacketEmulator
from hapticchat.jacket.session import JacketSession, TouchPhase
from hapticchat.settings import JacketSettings


@pytest.fixture
async def session() -> AsyncIterator[tuple[JacketSession, JacketEmulator]]:
    emulator = JacketEmulator()
    settings = JacketSettings(max_lease_ms=300, max_intensity=0.8)
    s = await JacketSession.open(settings, url="emulator", emulator=emulator)
    yield s, emulator
    await s.close()


async def settle() -> None:
    await asyncio.sleep(0.1)


async def test_touch_down_move_up_runs_then_moves_then_stops(
        session: tuple[JacketSession, JacketEmulator]) -> None:
    s, emulator = session
    sent = s.touch(3, "down", 0.5, 0.5, 1.0)
    assert sent.levels == {2: 204} and sent.lease_ms == 300  # capped at 0.8 * 255
    await settle()
    assert [m.intensity for m in emulator.motors][2] == 204
    await asyncio.sleep(0.7)  # held past two leases: still running
    assert emulator.motors[2].intensity == 204
    s.touch(3, TouchPhase.MOVE, 1.0, 0.5, 1.0)  # onto the edge with box 4
    await settle()
    assert [m.intensity for m in emulator.motors][2:4] == [180, 180]  # √½ of full, under the cap
    s.touch(9, "move", 0.5, 0.5, 1.0)  # dragged to box 9: boxes 3/4 motors off at once
    await settle()
    assert [m.intensity for m in emulator.motors] == [0] * 8 + [204, 0]
    s.touch(9, "up")
    await settle()
    assert all(m.intensity == 0 for m in emulator.motors)
    (first, *_rest) = emulator.timeline.intervals(2)
    assert first.end_ms is not None and first.end_ms - first.start_ms >= 700
    assert s.failures == 0


async def test_stop_all_on_disconnect_and_unknown_boxes_run_nothing(
        session: tuple[JacketSession, JacketEmulator]) -> None:
    s, emulator = session
    s.touch(1, "down", 0.5, 0.5, 1.0, touch_id=1)
    s.touch(10, "down", 0.5, 0.5, 1.0, touch_id=2)
    await settle()
    assert sum(m.running for m in emulator.motors) == 2
    assert s.touch(42, "down").levels == {}
    assert s.touch(0, "down").levels == {}  # vest-10 has no face motor
    s.stop_all()
    await settle()
    assert not any(m.running for m in emulator.motors)
    await asyncio.sleep(0.4)
    assert not any(m.running for m in emulator.motors)


async def test_session_without_a_jacket_maps_but_sends_nothing() -> None:
    s = await JacketSession.open(JacketSettings(port="none"))
    assert s.driver is None and s.touch(2, "down").levels == {1: 255}
    s.stop_all()
    await s.close()
