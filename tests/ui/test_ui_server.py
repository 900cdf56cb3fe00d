"""The UI server without a browser: the frame pacing (newest frame, one in flight), the wire
format and the validation of what a page may send."""

from __future__ import annotations

import asyncio
import json
import struct

import aiohttp
import numpy as np
import pytest

from hapticchat import clock
from hapticchat.errors import UIError
from hapticchat.settings import UISettings
from hapticchat.ui.server import UIServer
from hapticchat.ui.view import LatestFrame, ViewFrame
from hapticchat.ui.wire import MAGIC, parse_page_message


def header_of(packet: bytes) -> dict[str, object]:
    assert packet[:4] == MAGIC
    (length,) = struct.unpack(">I", packet[4:8])
    header: dict[str, object] = json.loads(packet[8:8 + length])
    assert packet[8 + length:8 + length + 2] == b"\xff\xd8"  # a JPEG follows
    return header


async def receive_frame(ws: aiohttp.ClientWebSocketResponse) -> dict[str, object]:
    while True:
        message = await asyncio.wait_for(ws.receive(), 3.0)
        if message.type == aiohttp.WSMsgType.BINARY:
            return header_of(message.data)


async def test_a_slow_page_gets_the_newest_frame_never_a_queue(ui_settings: UISettings) -> None:
    frames = LatestFrame()
    server = UIServer(ui_settings, frames=frames)
    url = await server.start()
    image = np.zeros((120, 160, 3), np.uint8)
    try:
        async with aiohttp.ClientSession() as session, session.ws_connect(url + "ws") as ws:
            frames.put(ViewFrame(image, clock.now_ms(), 0))
            first = await receive_frame(ws)
            assert first["index"] == 0 and first["width_px"] == 160
            for index in range(1, 10):  # the page has not acknowledged frame 0 yet
                frames.put(ViewFrame(image, clock.now_ms(), index))
                await asyncio.sleep(0.005)
            with pytest.raises(TimeoutError):
                await asyncio.wait_for(receive_frame(ws), 0.3)
            await ws.send_json({"type": "ack", "seq": first["seq"]})
            second = await receive_frame(ws)
            assert second["index"] == 9  # frames 1..8 were dropped, not queued
    finally:
        await server.stop()


async def test_a_page_touch_without_a_frame_has_no_box(ui_settings: UISettings) -> None:
    touches = []
    server = UIServer(ui_settings, on_touch=touches.append)
    url = await server.start()
    try:
        async with aiohttp.ClientSession() as session, session.ws_connect(url + "ws") as ws:
            await ws.send_json({"type": "touch", "phase": "down", "x": 10, "y": 20,
                                "vw": 100, "vh": 100, "seq": 0})
            await ws.send_str("{not json")
            await ws.send_json({"type": "touch", "phase": "sideways", "x": 1, "y": 1,
                                "vw": 1, "vh": 1})
            await ws.send_bytes(b"\x00")
            for _ in range(100):
                if server.invalid_messages >= 3:
                    break
                await asyncio.sleep(0.01)
        assert len(touches) == 1 and touches[0].box is None and touches[0].frame is None
        assert (touches[0].x_px, touches[0].y_px) == (10.0, 20.0)
        assert server.invalid_messages == 3
    finally:
        await server.stop()


@pytest.mark.parametrize("text", [
    "[]", '{"type": "nope"}', '{"type": "ack", "seq": -1}', '{"type": "ack", "seq": true}',
    '{"type": "touch", "phase": "down", "x": 1, "y": 1, "vw": 0, "vh": 10}',
    '{"type": "touch", "phase": "down", "x": "1", "y": 1, "vw": 10, "vh": 10}',
    '{"type": "control", "name": "", "value": 1}',
    '{"type": "control", "name": "mute", "value": [1]}',
    '{"type": "hello", "vw": 1e400, "vh": 5}',
    '{"type": "ack", "seq": 1, "pad": "' + "x" * 5000 + '"}',
])
def test_bad_page_messages_are_rejected(text: str) -> None:
    with pytest.raises(ValueError):
        parse_page_message(text)


def test_good_page_messages_parse() -> None:
    touch = parse_page_message('{"type": "touch", "phase": "move", "x": 3.5, "y": 4, '
                               '"vw": 800, "vh": 600, "seq": 7, "source": "touch"}')
    assert (touch.phase, touch.x_px, touch.y_px, touch.seq, touch.source) == (
        "move", 3.5, 4.0, 7, "touch")
    assert parse_page_message('{"type": "control", "name": "mute", "value": true}').value is True


async def test_a_taken_port_is_one_clear_error(ui_settings: UISettings) -> None:
    first = UIServer(ui_settings)
    url = await first.start()
    port = int(url.rsplit(":", 1)[1].strip("/"))
    try:
        second = UIServer(UISettings(host="127.0.0.1", port=port, open_browser=False))
        with pytest.raises(UIError, match=f"cannot listen on 127.0.0.1:{port}"):
            await second.start()
    finally:
        await first.stop()
