"""The call driving the real jacket driver and its in-process emulator (loopback)."""

from __future__ import annotations

import asyncio
import importlib.util

import pytest

from hapticchat import clock
from hapticchat.apps.wearer import Wearer, open_wearer
from hapticchat.call import Activation, CallPeer, MemorySignalingServer
from hapticchat.config import load_config
from hapticchat.settings import CallSettings
from tests.conftest import require_tools


async def wait_for(predicate: object, timeout_s: float = 2.0) -> float:
    started = clock.now_ms()
    while not predicate():  # type: ignore[operator]
        if clock.now_ms() - started > timeout_s * 1000:
            raise AssertionError("condition not reached in time")
        await asyncio.sleep(0.005)
    return clock.now_ms() - started


async def call_with_emulator(settings: CallSettings) -> tuple[
        CallPeer, CallPeer, Wearer, list[asyncio.Task[None]], MemorySignalingServer]:
    server = MemorySignalingServer()
    wearer = await open_wearer("emulator", load_config())
    b = CallPeer(lambda: server.client("r"), settings, sink=wearer.sink, caps=wearer.caps,
                 layout=wearer.layout_name, boxes=wearer.boxes, name="B")
    a = CallPeer(lambda: server.client("r"), settings, name="A")
    tasks = [asyncio.create_task(b.run()), asyncio.create_task(a.run())]
    await asyncio.wait_for(asyncio.gather(a.connected.wait(), b.connected.wait()), 10)
    await wait_for(lambda: a.remote_hello is not None)
    return a, b, wearer, tasks, server


async def test_touch_down_and_up_run_and_stop_the_boxes_motors(
        call_settings: CallSettings) -> None:
    a, b, wearer, tasks, _ = await call_with_emulator(call_settings)
    try:
        assert a.remote_hello is not None and a.remote_hello.jacket
        assert a.remote_hello.layout == "vest-10"
        shoulder = wearer.motors_for(5)
        assert shoulder == (4,)
        a.touch("down", 5, 0.65, 0.45, bx=0.5, by=0.5, intensity=0.6)
        await wait_for(lambda: wearer.motor_levels()[4] > 0)
        assert wearer.motor_levels()[4] == round(0.6 * 255)
        assert sum(1 for level in wearer.motor_levels() if level) == 1
        await asyncio.sleep(0.6)  # longer than the lease: the renewals keep it running
        assert wearer.motor_levels()[4] > 0
        a.touch("up", None, 0.65, 0.45)
        await wait_for(lambda: not any(wearer.motor_levels()))
        assert b.stats.activations >= 5 and b.stats.errors == 0
        assert max(b.stats.ack_ms) < 200
    finally:
        for peer in (a, b):
            await peer.close()
        await asyncio.wait_for(asyncio.gather(*tasks), 10)
        await wearer.close()


async def test_killing_the_toucher_stops_the_jacket_within_500_ms(
        call_settings: CallSettings) -> None:
    a, b, wearer, tasks, server = await call_with_emulator(call_settings)
    try:
        a.touch("down", 3, 0.5, 0.45)
        await wait_for(lambda: wearer.motor_levels()[2] > 0)
        killed_ms = clock.now_ms()
        tasks[1].cancel()
        elapsed_ms = await wait_for(lambda: not any(wearer.motor_levels()))
        assert clock.now_ms() - killed_ms <= 500.0, elapsed_ms
        await wait_for(lambda: b.waiting.is_set(), timeout_s=5.0)
        a2 = CallPeer(lambda: server.client("r"), call_settings, name="A2")
        tasks.append(asyncio.create_task(a2.run()))
        await asyncio.wait_for(a2.connected.wait(), 10)
        await wait_for(lambda: a2.remote_hello is not None)
        a2.touch("down", 1, 0.3, 0.45)
        await wait_for(lambda: wearer.motor_levels()[0] > 0)
        await a2.close()
    finally:
        await b.close()
        await asyncio.wait_for(asyncio.gather(*tasks, return_exceptions=True), 10)
        await wearer.close()


@pytest.mark.firmware
async def test_simavr_jacket_acknowledges_a_shoulder_touch() -> None:

    if importlib.util.find_spec("firmware_protocol.sim") is None:
        pytest.skip("the firmware simulation (firmware_protocol.sim) is not in this build")
    require_tools("avr-gcc", "make", "pkg-config", install="apt-get install gcc-avr avr-libc "
                  "simavr libsimavr-dev libelf-dev pkg-config make")
    wearer = await open_wearer("simavr", load_config())
    try:
        assert await wearer.sink.activate(Activation(box=5, intensity=0.5, lease_ms=300))
        await wearer.sink.release(5)
        assert not await wearer.sink.activate(Activation(box=0, intensity=0.5, lease_ms=300))
    finally:
        await wearer.close()
