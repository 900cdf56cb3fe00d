"""Two real aiortc peers in one process over loopback: video, touches, hostile input, failures."""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import AsyncIterator, Callable

import pytest
from aiohttp import web

from hapticchat import clock
from hapticchat.call import (
    CallPeer,
    HapticsCaps,
    LocalVideo,
    MemorySignalingServer,
    MemorySink,
    ServerOptions,
    WebSocketSignaling,
    make_app,
)
from hapticchat.settings import CallSettings
from hapticchat.sources import ImageClipSource


async def start_peer(peer: CallPeer) -> asyncio.Task[None]:
    return asyncio.create_task(peer.run())


async def connected(*peers: CallPeer, timeout_s: float = 10.0) -> None:
    await asyncio.wait_for(asyncio.gather(*(p.connected.wait() for p in peers)), timeout_s)
    # The data channel opens just after DTLS; give its hello a moment.
    for _ in range(100):
        if all(p.remote_hello is not None for p in peers):
            return
        await asyncio.sleep(0.01)
    raise AssertionError("data channel did not open")


async def stop(*pairs: tuple[CallPeer, asyncio.Task[None]]) -> None:
    for peer, _ in pairs:
        await peer.close()
    await asyncio.wait_for(asyncio.gather(*(task for _, task in pairs)), 10.0)


async def wait_for(predicate: object, timeout_s: float = 2.0) -> float:
    """Poll `predicate()` every 5 ms; returns the time it took in ms."""
    started = clock.now_ms()
    while not predicate():  # type: ignore[operator]
        if clock.now_ms() - started > timeout_s * 1000:
            raise AssertionError("condition not reached in time")
        await asyncio.sleep(0.005)
    return clock.now_ms() - started


@pytest.fixture
async def signal_url() -> AsyncIterator[str]:
    runner = web.AppRunner(make_app(ServerOptions(secret=None)))
    await runner.setup()
    site = web.TCPSite(runner, "127.0.0.1", 0)
    await site.start()
    yield f"ws://127.0.0.1:{runner.addresses[0][1]}/ws"
    await runner.cleanup()


async def test_video_both_ways_and_a_touch_runs_and_stops_the_wearers_box(
        signal_url: str, call_settings: CallSettings,
        clip: Callable[[int], ImageClipSource]) -> None:
    sink = MemorySink()
    a = CallPeer(lambda: WebSocketSignaling(signal_url, "room"), call_settings,
                 video=LocalVideo(clip(1)), name="A")
    b = CallPeer(lambda: WebSocketSignaling(signal_url, "room"), call_settings,
                 video=LocalVideo(clip(2)), sink=sink, name="B")
    pairs = [(a, await start_peer(a)), (b, await start_peer(b))]
    await connected(a, b)
    assert a.remote_hello is not None and a.remote_hello.jacket
    await asyncio.sleep(2.0)
    for peer in (a, b):
        assert peer.remote.size == (640, 480)
        assert peer.remote.fps() >= 15.0, f"{peer.name} receives {peer.remote.fps():.1f} fps"
    image = a.remote.image()
    assert image is not None and image.shape == (480, 640, 3)

    assert a.touch("down", 8, 0.3, 0.6, bx=0.2, by=0.7, intensity=0.8)
    await wait_for(lambda: 8 in sink.active)
    activation = sink.active[8]
    assert (activation.bx, activation.by) == (pytest.approx(0.2), pytest.approx(0.7))
    assert activation.intensity == pytest.approx(0.8, abs=1 / 255)
    await asyncio.sleep(0.35)  # held longer than the watchdog: renewals keep it on
    assert 8 in sink.active
    a.touch("up", None, 0.3, 0.6)
    await wait_for(lambda: not sink.active)
    assert b.stats.dropped_total == 0
    await stop(*pairs)


async def hostile_flood(channel_send: object, count: int, duration_s: float) -> None:
    greedy = ('{"schema":"haptics/1","type":"touch","seq":%d,"phase":"down","box":3,'
              '"fx":0.5,"fy":0.5,"intensity":255,"lease_ms":60000,"t_ms":0}')
    batches = 50
    for batch in range(batches):
        for i in range(count // batches):
            channel_send(greedy % (batch * 1000 + i))  # type: ignore[operator]
        await asyncio.sleep(duration_s / batches)


async def test_hostile_peer_is_clamped_rate_limited_and_logged(
        call_settings: CallSettings, caplog: pytest.LogCaptureFixture) -> None:
    server = MemorySignalingServer()
    sink = MemorySink()
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    b = CallPeer(lambda: server.client("r"), call_settings, sink=sink, name="B",
                 caps=HapticsCaps(max_intensity=0.5, max_lease_ms=400))
    pairs = [(a, await start_peer(a)), (b, await start_peer(b))]
    await connected(a, b)
    assert a._call is not None
    send = a._call.channel.send
    caplog.set_level(logging.WARNING, logger="hapticchat.call.peer")
    # Counted from here: A's hello is a message in too.
    before = b.stats.messages_in

    for junk in ("{not json", "null", '{"schema":"haptics/1","type":"touch","box":"x"}',
                 "x" * 5000, b"\xff\xfe"):
        send(junk)
    await wait_for(lambda: b.stats.messages_in >= before + 5)
    assert b.stats.dropped_total == 5
    assert not sink.active

    started = time.monotonic()
    await hostile_flood(send, 1000, 1.0)
    await wait_for(lambda: b.stats.messages_in >= before + 1005, timeout_s=5.0)
    elapsed_s = time.monotonic() - started
    accepted = sink.activations
    # The bucket passes its burst (20) plus 60/s of the flood and drops the rest.
    assert 20 <= accepted <= 20 + 60 * elapsed_s + 5
    assert b.stats.dropped["rate"] >= 1000 - accepted - 5
    assert sink.active[3].intensity == pytest.approx(0.5)
    assert sink.active[3].lease_ms == 400
    assert any("dropped incoming haptics" in r.message for r in caplog.records)

    # B keeps working: after the flood an ordinary touch is obeyed.
    await asyncio.sleep(0.5)
    a.touch("down", 5, 0.5, 0.5, intensity=0.2)
    await wait_for(lambda: 5 in sink.active and 3 not in sink.active)
    assert sink.active[5].intensity == pytest.approx(0.2, abs=1 / 255)
    assert b.connected.is_set()
    await stop(*pairs)


async def test_killing_the_toucher_stops_the_jacket_and_the_wearer_waits_for_a_new_call(
        call_settings: CallSettings) -> None:
    server = MemorySignalingServer()
    sink = MemorySink()
    b = CallPeer(lambda: server.client("r"), call_settings, sink=sink, name="B")
    b_task = await start_peer(b)
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    a_task = await start_peer(a)
    await connected(a, b)
    a.touch("down", 2, 0.5, 0.5)
    await wait_for(lambda: 2 in sink.active)

    killed_ms = clock.now_ms()
    a_task.cancel()  # A's process dies: its connection and signaling go away without a bye
    await wait_for(lambda: not sink.active)
    assert sink.last_stop_ms is not None
    assert sink.last_stop_ms - killed_ms <= 500.0

    await wait_for(lambda: b.waiting.is_set(), timeout_s=5.0)
    assert len(server.hub.members("r")) == 1
    a2 = CallPeer(lambda: server.client("r"), call_settings, name="A2")
    a2_task = await start_peer(a2)
    await connected(a2, b)
    assert b.stats.calls == 2
    a2.touch("down", 4, 0.5, 0.5)
    await wait_for(lambda: 4 in sink.active)
    await stop((a2, a2_task), (b, b_task))


async def test_cancelling_every_task_mid_call_stops_the_jacket_and_ends_the_peers(
        call_settings: CallSettings) -> None:
    """What the event loop does when it shuts down (a test that failed, Ctrl-C): every task is
    cancelled at once, the sink worker with the rest. The peers still stop the jacket on their
    way out and end, rather than wait for a worker that is gone, or for a close of the
    connection begun by a task that was cancelled (aiortc's close waits for that one)."""
    server = MemorySignalingServer()
    sink = MemorySink()
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    b = CallPeer(lambda: server.client("r"), call_settings, sink=sink, name="B")
    tasks = [await start_peer(a), await start_peer(b)]
    await connected(a, b)
    a.touch("down", 2, 0.5, 0.5)
    await wait_for(lambda: 2 in sink.active)
    for task in asyncio.all_tasks():
        if task is not asyncio.current_task():
            task.cancel()
    await asyncio.wait_for(asyncio.gather(*tasks, return_exceptions=True), 10.0)
    assert not sink.active


async def test_silent_toucher_is_stopped_by_the_watchdog(call_settings: CallSettings) -> None:
    server = MemorySignalingServer()
    sink = MemorySink()
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    b = CallPeer(lambda: server.client("r"), call_settings, sink=sink, name="B")
    pairs = [(a, await start_peer(a)), (b, await start_peer(b))]
    await connected(a, b)
    a.touch("down", 1, 0.5, 0.5)
    await wait_for(lambda: 1 in sink.active)
    assert a._call is not None
    # A freezes (network gone, nothing closes): its renewals stop reaching B.
    a._call.channel.send = lambda data: None  # type: ignore[method-assign]
    frozen_ms = clock.now_ms()
    await wait_for(lambda: not sink.active)
    assert clock.now_ms() - frozen_ms <= 500.0
    await stop(*pairs)


async def test_mute_stops_at_once_and_drops_touches(call_settings: CallSettings) -> None:
    server = MemorySignalingServer()
    sink = MemorySink()
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    b = CallPeer(lambda: server.client("r"), call_settings, sink=sink, name="B")
    pairs = [(a, await start_peer(a)), (b, await start_peer(b))]
    await connected(a, b)
    a.touch("down", 6, 0.5, 0.5)
    await wait_for(lambda: 6 in sink.active)
    await b.set_muted(True)
    assert not sink.active  # set_muted returns after the sink stopped
    a.touch("move", 7, 0.5, 0.5)
    await wait_for(lambda: b.stats.dropped["consent muted"] >= 1)
    assert not sink.active
    await stop(*pairs)


async def test_ask_mode_asks_the_wearer_once_and_obeys_the_answer(
        call_settings: CallSettings) -> None:
    server = MemorySignalingServer()
    sink = MemorySink()
    asked: list[float] = []

    async def wearer_says_yes() -> bool:
        asked.append(clock.now_ms())
        return True

    settings = CallSettings(haptics_accept="ask", rejoin_delay_ms=50)
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    b = CallPeer(lambda: server.client("r"), settings, sink=sink, name="B",
                 ask_consent=wearer_says_yes)
    pairs = [(a, await start_peer(a)), (b, await start_peer(b))]
    await connected(a, b)
    a.touch("down", 2, 0.5, 0.5)  # dropped while asking
    await wait_for(lambda: b.policy.consent == "granted")
    a.touch("move", 2, 0.5, 0.5)
    await wait_for(lambda: 2 in sink.active)
    assert len(asked) == 1
    assert a.remote_hello is not None
    await wait_for(lambda: a.remote_hello is not None and a.remote_hello.consent == "granted")
    await stop(*pairs)


async def test_a_call_that_never_connects_is_given_up_and_the_peer_rejoins(
        call_settings: CallSettings, monkeypatch: pytest.MonkeyPatch) -> None:
    from hapticchat.call import peer as peer_module

    monkeypatch.setattr(peer_module, "SETUP_TIMEOUT_MS", 300)
    server = MemorySignalingServer()
    silent = server.client("r")  # joins first, is told to offer, and never does
    await silent.connect()
    sink = MemorySink()
    b = CallPeer(lambda: server.client("r"), call_settings, sink=sink, name="B")
    b_task = await start_peer(b)
    assert (await silent.receive()).role == "offer"
    started = clock.now_ms()
    left = await asyncio.wait_for(silent.receive(), 5.0)
    assert left.type in ("bye", "peer-left")
    assert 250 <= clock.now_ms() - started <= 2000
    assert b.stats.calls == 1
    await silent.close()
    await stop((b, b_task))


async def test_garbage_sdp_ends_that_call_and_the_peer_keeps_serving(
        call_settings: CallSettings) -> None:
    from hapticchat.call import SignalMessage

    server = MemorySignalingServer()
    hostile = server.client("r")
    await hostile.connect()
    b = CallPeer(lambda: server.client("r"), call_settings, sink=MemorySink(), name="B")
    b_task = await start_peer(b)
    assert (await hostile.receive()).role == "offer"
    await hostile.send(SignalMessage("offer", sdp="v=0\r\nthis is not sdp\r\n"))
    assert (await asyncio.wait_for(hostile.receive(), 5.0)).type in ("bye", "peer-left")
    await hostile.close()
    await wait_for(lambda: b.waiting.is_set(), timeout_s=5.0)
    assert not b_task.done()
    a = CallPeer(lambda: server.client("r"), call_settings, name="A")
    a_task = await start_peer(a)
    await connected(a, b)
    await stop((a, a_task), (b, b_task))
