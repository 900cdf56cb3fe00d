"""`hapticchat call --ui` end to end in real Chromium: A's call view shows B's video with the
regions found on it; a click on B's shoulder box runs that box's motor on B's jacket emulator,
and lifting the mouse stops it (two aiortc peers over loopback, in-memory signaling)."""

from __future__ import annotations

import asyncio
from collections.abc import Iterator
from typing import Any

import pytest

from hapticchat import clock
from hapticchat.apps.call_ui import serve_call_view
from hapticchat.apps.media import chat_source
from hapticchat.apps.wearer import open_wearer
from hapticchat.call import (
    CallPeer,
    LocalVideo,
    MemorySignalingServer,
    restore_ice_addresses,
    restrict_ice_to_loopback,
)
from hapticchat.config import load_config
from hapticchat.settings import CallSettings, Config, UISettings
from hapticchat.ui.letterbox import fit

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.asyncio(loop_scope="session")]


@pytest.fixture
def loopback_ice() -> Iterator[None]:
    restrict_ice_to_loopback()
    yield
    restore_ice_addresses()


async def wait_for(predicate: Any, timeout_s: float) -> None:
    started = clock.now_ms()
    while not predicate():
        if clock.now_ms() - started > timeout_s * 1000:
            raise AssertionError("condition not reached in time")
        await asyncio.sleep(0.01)


async def test_a_click_on_the_shoulder_box_runs_the_peers_motor(
        page: Any, ui_settings: UISettings, loopback_ice: None) -> None:
    settings = CallSettings(haptics_accept="always", ice_servers=(), rejoin_delay_ms=50)
    config = Config(ui=ui_settings)
    server = MemorySignalingServer()
    wearer = await open_wearer("emulator", load_config())
    video = LocalVideo(chat_source("demo", width_px=640, height_px=480, fps=30),
                       width_px=640, height_px=480, fps=30)
    b = CallPeer(lambda: server.client("r"), settings, video=video, sink=wearer.sink,
                 caps=wearer.caps, layout=wearer.layout_name, boxes=wearer.boxes, name="B")
    a = CallPeer(lambda: server.client("r"), settings, name="A")
    tasks = [asyncio.create_task(b.run()), asyncio.create_task(a.run())]
    view, view_tasks = await serve_call_view(config, a)
    try:
        await asyncio.wait_for(asyncio.gather(a.connected.wait(), b.connected.wait()), 15)
        await page.goto(view.server.url)
        await page.wait_for_function(
            "window.hcView && window.hcView.header && window.hcView.header.boxes "
            "&& !window.hcView.header.held", timeout=15000)
        header = await page.evaluate("window.hcView.header")
        shoulder = next(box for box in header["boxes"] if box["id"] == 5)
        x, y = fit(960, 600, header["width_px"], header["height_px"]).to_view(
            shoulder["x"] + shoulder["w"] / 2, shoulder["y"] + shoulder["h"] / 2)
        motor = wearer.motors_for(5)[0]
        await page.mouse.move(x, y)
        await page.mouse.down()
        await wait_for(lambda: wearer.motor_levels()[motor] > 0, 3.0)
        levels = wearer.motor_levels()
        # Smooth rendering may share the touch with a neighbouring motor; the box's own leads.
        assert levels[motor] == max(levels), levels
        await page.mouse.up()
        await wait_for(lambda: not any(wearer.motor_levels()), 3.0)
    finally:
        for task in view_tasks:
            task.cancel()
        await view.stop()
        for peer in (a, b):
            await peer.close()
        await asyncio.wait_for(asyncio.gather(*tasks, return_exceptions=True), 10)
        await video.close()
        await wearer.close()
