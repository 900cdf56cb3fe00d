"""The signaling server over real WebSockets on 127.0.0.1: rooms, relaying and every refusal."""

from __future__ import annotations

import asyncio
import json
import time
from collections.abc import AsyncIterator, Awaitable, Callable

import aiohttp
import pytest
from aiohttp import web

from hapticchat.call import HUB_KEY, ServerOptions, SignalMessage, WebSocketSignaling, make_app
from hapticchat.call.server import REFUSED_CLOSE_CODE
from hapticchat.call.tokens import make_token
from hapticchat.errors import SignalingError

SECRET = b"test-secret-0123456789abcdef0123"

Serve = Callable[..., Awaitable[str]]


@pytest.fixture
async def serve() -> AsyncIterator[Serve]:
    runners: list[web.AppRunner] = []

    async def start(**overrides: object) -> str:
        options = ServerOptions(**{"secret": SECRET, **overrides})  # type: ignore[arg-type]
        runner = web.AppRunner(make_app(options))
        await runner.setup()
        site = web.TCPSite(runner, "127.0.0.1", 0)
        await site.start()
        runners.append(runner)
        port = runner.addresses[0][1]
        return f"http://127.0.0.1:{port}"

    yield start
    for runner in runners:
        await runner.cleanup()


def token(room: str, ttl_s: float = 60.0) -> str:
    return make_token(SECRET, room, ttl_s=ttl_s, now_s=time.time())


async def raw_refusal(base: str, messages: list[str]) -> tuple[str, int | None]:
    """Send raw text messages; return the server's refusal reason and close code."""
    async with aiohttp.ClientSession() as session, session.ws_connect(base + "/ws") as ws:
        for text in messages:
            await ws.send_str(text)
        reason = ""
        async for msg in ws:
            if msg.type is aiohttp.WSMsgType.TEXT:
                data = json.loads(msg.data)
                if data["type"] == "refused":
                    reason = data["reason"]
        return reason, ws.close_code


async def test_two_peers_get_roles_and_relayed_messages_are_stamped(serve: Serve) -> None:
    base = await serve()
    a = WebSocketSignaling(base + "/ws", "room1", token("room1"))
    b = WebSocketSignaling(base + "/ws", "room1", token("room1"))
    joined_a = await a.connect()
    assert joined_a.waiting
    joined_b = await b.connect()
    assert not joined_b.waiting
    start_a, start_b = await a.receive(), await b.receive()
    assert (start_a.type, start_a.role, start_a.peer) == ("start", "offer", joined_b.peer)
    assert (start_b.type, start_b.role, start_b.peer) == ("start", "answer", joined_a.peer)
    # A client cannot claim to be someone else: the server stamps the sender itself.
    await a.send(SignalMessage("offer", sdp="v=0 fake", sender="p999"))
    relayed = await b.receive()
    assert (relayed.type, relayed.sdp, relayed.sender) == ("offer", "v=0 fake", joined_a.peer)
    async with aiohttp.ClientSession() as session, session.get(base + "/health") as response:
        assert await response.json() == {"status": "ok", "rooms": 1, "peers": 2, "open": False}
    await a.close()
    left = await b.receive()
    assert (left.type, left.sender) == ("peer-left", joined_a.peer)
    await b.close()


async def test_third_peer_is_refused_with_the_reason(serve: Serve) -> None:
    base = await serve()
    peers = [WebSocketSignaling(base + "/ws", "r", token("r")) for _ in range(3)]
    await peers[0].connect()
    await peers[1].connect()
    with pytest.raises(SignalingError, match="room 'r' is full"):
        await peers[2].connect()
    for peer in peers[:2]:
        await peer.close()


@pytest.mark.parametrize(("make", "reason"), [
    (lambda: "not-a-token", "bad token: not a room token"),
    (lambda: make_token(b"wrong-secret-wrong-secret-wrong!", "r", ttl_s=60, now_s=time.time()),
     "signature does not match"),
    (lambda: make_token(SECRET, "other", ttl_s=60, now_s=time.time()), "for room 'other'"),
    (lambda: make_token(SECRET, "r", ttl_s=60, now_s=time.time() - 120), "token expired"),
])
async def test_bad_or_expired_token_is_refused(serve: Serve, make: Callable[[], str],
                                               reason: str) -> None:
    base = await serve()
    client = WebSocketSignaling(base + "/ws", "r", make())
    with pytest.raises(SignalingError, match=reason):
        await client.connect()


async def test_open_mode_needs_no_token(serve: Serve) -> None:
    base = await serve(secret=None)
    client = WebSocketSignaling(base + "/ws", "lan", "")
    assert (await client.connect()).type == "joined"
    await client.close()


async def test_message_over_64_kib_is_refused(serve: Serve) -> None:
    base = await serve()
    join = SignalMessage("join", room="r", token=token("r")).to_json()
    big = SignalMessage("offer", sdp="x" * (64 * 1024 + 1)).to_json()
    reason, code = await raw_refusal(base, [join, big])
    assert reason.startswith("message too large: 65")
    assert code == REFUSED_CLOSE_CODE


async def test_more_than_20_messages_per_second_is_refused(serve: Serve) -> None:
    base = await serve()
    join = SignalMessage("join", room="r", token=token("r")).to_json()
    ping = SignalMessage("ping").to_json()
    reason, code = await raw_refusal(base, [join] + [ping] * 25)
    assert reason == "too many messages: more than 20 in one second"
    assert code == REFUSED_CLOSE_CODE


async def test_twenty_messages_in_a_second_are_fine(serve: Serve) -> None:
    base = await serve()
    async with aiohttp.ClientSession() as session, session.ws_connect(base + "/ws") as ws:
        await ws.send_str(SignalMessage("join", room="r", token=token("r")).to_json())
        assert json.loads((await ws.receive()).data)["type"] == "joined"
        for _ in range(19):
            await ws.send_str(SignalMessage("ping").to_json())
        pongs = [json.loads((await ws.receive(timeout=2)).data)["type"] for _ in range(19)]
        assert pongs == ["pong"] * 19


async def test_malformed_and_first_message_not_join_are_refused(serve: Serve) -> None:
    base = await serve()
    assert (await raw_refusal(base, ["{oops"]))[0] == "malformed message: not JSON"
    offer = SignalMessage("offer", sdp="v=0").to_json()
    assert (await raw_refusal(base, [offer]))[0] == (
        "refused: the first message must be join, not offer")


async def test_idle_peer_is_dropped_and_pinging_client_is_kept(serve: Serve) -> None:
    base = await serve(idle_timeout_s=0.4)
    join = SignalMessage("join", room="r", token=token("r")).to_json()
    started = time.monotonic()
    reason, _ = await raw_refusal(base, [join])
    assert reason == "idle: no message for 0.4 s"
    assert 0.35 <= time.monotonic() - started < 2.0
    # The real client pings at a third of the idle timeout and stays.
    client = WebSocketSignaling(base + "/ws", "r", token("r"))
    await client.connect()
    with pytest.raises(TimeoutError):
        await asyncio.wait_for(client.receive(), 1.0)
    await client.close()


async def test_dead_peer_that_misses_heartbeats_leaves_the_room(serve: Serve) -> None:
    base = await serve(heartbeat_s=0.2)
    async with aiohttp.ClientSession() as session:
        # autoping off: this client never answers the server's pings, like a frozen machine.
        ws = await session.ws_connect(base + "/ws", autoping=False)
        await ws.send_str(SignalMessage("join", room="r", token=token("r")).to_json())
        assert json.loads((await ws.receive()).data)["type"] == "joined"
        async with session.get(base + "/health") as response:
            assert (await response.json())["peers"] == 1
        await asyncio.sleep(0.8)
        async with session.get(base + "/health") as response:
            assert (await response.json())["peers"] == 0
        await ws.close()


async def test_unreachable_server_is_one_clear_error() -> None:
    client = WebSocketSignaling("ws://127.0.0.1:1/ws", "r")
    with pytest.raises(SignalingError, match="unreachable"):
        await client.connect()


def test_hub_key_exported() -> None:
    assert make_app(ServerOptions(secret=None))[HUB_KEY].peer_count == 0
