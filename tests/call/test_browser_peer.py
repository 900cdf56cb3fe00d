"""The browser peer page in real headless Chromium against a Python wearer peer (loopback)."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator

import pytest
from aiohttp import web

from hapticchat.apps.callparts import LayoutSharer
from hapticchat.apps.media import demo_clip
from hapticchat.apps.wearer import open_wearer
from hapticchat.call import (
    CallPeer,
    LocalVideo,
    ServerOptions,
    WebSocketSignaling,
    make_app,
)
from hapticchat.settings import BodySettings, CallSettings, Config
from tests.conftest import require_tools

pytestmark = pytest.mark.browser

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--use-fake-device-for-media-stream",
    "--use-fake-ui-for-media-stream",
    "--allow-loopback-in-peer-connection",
    "--disable-features=WebRtcHideLocalIpsWithMdns",
    "--no-sandbox",
]


@pytest.fixture
async def base_url() -> AsyncIterator[str]:
    runner = web.AppRunner(make_app(ServerOptions(secret=None)))
    await runner.setup()
    site = web.TCPSite(runner, "127.0.0.1", 0)
    await site.start()
    yield f"127.0.0.1:{runner.addresses[0][1]}"
    await runner.cleanup()


async def until(page: object, expression: str, timeout_s: float = 20.0) -> None:
    await page.wait_for_function(expression, timeout=timeout_s * 1000)  # type: ignore[attr-defined]


async def test_browser_peer_exchanges_video_and_a_click_runs_the_wearers_box(
        base_url: str) -> None:
    require_tools("chromium", install="apt-get install chromium")
    from playwright.async_api import async_playwright

    # The Python side wears the jacket emulator: a click must run that box's real motors.
    jacket = await open_wearer("emulator", Config())
    motors = jacket.motors_for(5)
    assert motors, "the default layout has motors under box 05"

    def running() -> set[int]:
        return {m for m, level in enumerate(jacket.motor_levels()) if level > 0}

    settings = CallSettings(haptics_accept="always", rejoin_delay_ms=50)
    video = LocalVideo(demo_clip())
    wearer = CallPeer(lambda: WebSocketSignaling(f"ws://{base_url}/ws", "web"), settings,
                      video=video, sink=jacket.sink, caps=jacket.caps,
                      layout=jacket.layout_name, boxes=jacket.boxes, name="python")
    sharer = LayoutSharer(wearer, video, BodySettings())
    task = asyncio.create_task(wearer.run())
    sharer.start()
    async with async_playwright() as pw:
        browser = await pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            page = await browser.new_page(viewport={"width": 1280, "height": 960})
            await page.goto(f"http://{base_url}/?room=web&autojoin=1&loopback=1")
            await until(page, "window.hapticchat.status === 'in a call'")
            await asyncio.wait_for(wearer.connected.wait(), 10)
            await until(page, "window.hapticchat.layout !== null && "
                              "window.hapticchat.stats.framesDecoded > 30")
            await asyncio.sleep(1.5)
            # Video both ways: the browser decodes the clip, Python receives the fake camera.
            assert wearer.remote.size is not None and wearer.remote.fps() >= 10.0
            assert await page.evaluate("window.hapticchat.stats.inFps") >= 10
            boxes = await page.evaluate("window.hapticchat.layout.boxes")
            shoulder = next(b for b in boxes if b[0] == 5)
            point = await page.evaluate(
                f"window.hapticchat.frameToClient({shoulder[1] + shoulder[3] / 2}, "
                f"{shoulder[2] + shoulder[4] / 2})")
            await page.mouse.move(point["x"], point["y"])
            await page.mouse.down()
            for _ in range(100):
                if running():
                    break
                await asyncio.sleep(0.01)
            assert set(motors) <= running()
            await asyncio.sleep(0.5)  # held: the page renews the lease
            assert set(motors) <= running()
            await page.mouse.up()
            for _ in range(100):
                if not running():
                    break
                await asyncio.sleep(0.01)
            assert not running()
            assert wearer.remote_hello is not None and not wearer.remote_hello.jacket
            assert wearer.stats.dropped_total == 0
        finally:
            await browser.close()
            await sharer.close()
            await wearer.close()
            await asyncio.wait_for(task, 10)
            await jacket.close()
