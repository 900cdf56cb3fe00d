"""Screenshots of the local UI for the docs (`docs/img/ui-*.png`), taken in headless Chromium.

Run from the repository root: `python tools/ui_screenshots.py` (needs /usr/bin/chromium and the
test extras). Every screen is the real page served by the real server: the call view shows the
astronaut photograph with the layout `BodyRegions` finds on it and a touch on box 08; the
calibration screens come from a run of the live flow with the synthetic touch camera; the drawing
is a scripted stroke set. Shots are taken at 1280x800 and stored at 800x500 with a 256-colour
palette to stay small.
"""

from __future__ import annotations

import asyncio
import math
import sys
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from skimage import data

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hapticchat import clock  # noqa: E402
from hapticchat.apps.draw import DrawApp  # noqa: E402
from hapticchat.body import BodyRegions  # noqa: E402
from hapticchat.settings import Config, UISettings  # noqa: E402
from hapticchat.ui.drawing import BUTTONS  # noqa: E402
from hapticchat.ui.letterbox import fit  # noqa: E402
from hapticchat.ui.server import UIServer  # noqa: E402
from hapticchat.ui.view import LatestFrame, ViewFrame  # noqa: E402

OUT = ROOT / "docs" / "img"
VIEW = {"width": 1280, "height": 800}
UI = UISettings(host="127.0.0.1", port=0, open_browser=False)


async def save(page: Any, name: str) -> None:
    png = await page.screenshot()
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    small = cv2.resize(image, (800, 500), interpolation=cv2.INTER_AREA)
    from PIL import Image  # matplotlib's dependency; a 256-colour palette keeps the PNGs small

    rgb = Image.fromarray(cv2.cvtColor(small, cv2.COLOR_BGR2RGB))
    rgb.quantize(256, method=Image.Quantize.MEDIANCUT).save(OUT / f"ui-{name}.png",
                                                             optimize=True)
    print(f"docs/img/ui-{name}.png", file=sys.stderr)


def remote_frame() -> np.ndarray:
    photo = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)
    return np.ascontiguousarray(cv2.resize(photo[:384], (640, 480), interpolation=cv2.INTER_AREA))


async def call_view(browser: Any) -> None:
    image = remote_frame()
    layout = BodyRegions().process(image, 0.0)
    assert layout is not None
    frames = LatestFrame()
    server = UIServer(UI, frames=frames)
    url = await server.start()
    page = await browser.new_page(viewport=VIEW)
    try:
        frames.put(ViewFrame(image, clock.now_ms(), 0, layout))
        server.set_status(call="connected", peer="bob@demo", jacket="emulator ok · 10 motors")
        await page.goto(url)
        await page.wait_for_function("window.hcView && window.hcView.frames > 0")
        for k in range(12):  # a little live video so fps and latency are real numbers
            frames.put(ViewFrame(image, clock.now_ms(), k + 1, layout))
            await asyncio.sleep(1 / 30)
        await page.wait_for_timeout(700)
        box = layout.box(8)
        x, y = fit(VIEW["width"], VIEW["height"], 640, 480).to_view(box.cx + 0.01, box.cy)
        await page.mouse.move(x, y)
        await page.mouse.down()
        await page.wait_for_timeout(300)
        await save(page, "call")
        await page.mouse.up()
        answer = asyncio.ensure_future(server.ask_consent("bob@demo", timeout_s=5))
        await page.wait_for_selector("#consent:not([hidden])")
        await save(page, "consent")
        await page.click("#consent-yes")
        await answer
        server.set_status(warning="The touch camera moved since calibration: touches may land "
                          "wrong. (border +6 px)")
        await page.wait_for_selector("#warning:not([hidden])")
        await save(page, "camera-moved")
    finally:
        await page.close()
        await server.stop()


async def drawing(browser: Any, tmp: Path) -> None:
    app = DrawApp(UI, out=tmp / "drawing.png", width_px=1280, height_px=800)
    url = await app.start()
    page = await browser.new_page(viewport=VIEW)
    w, h = VIEW["width"], VIEW["height"]
    try:
        await page.goto(url)
        await page.wait_for_function("window.hcDraw.buttons.length === 4")
        start = BUTTONS[0]
        await page.mouse.click((start.x + start.w / 2) * w, (start.y + start.h / 2) * h)

        async def stroke(points: list[tuple[float, float]]) -> None:
            await page.mouse.move(points[0][0] * w, points[0][1] * h)
            await page.mouse.down()
            for x, y in points[1:]:
                await page.mouse.move(x * w, y * h)
            await page.mouse.up()

        # "hi" and a heart, as a user would write them with a finger.
        await stroke([(0.25, 0.20 + 0.4 * t / 30) for t in range(31)])
        await stroke([(0.25 + 0.07 * t / 30, 0.45 - 0.09 * math.sin(math.pi * t / 30))
                      for t in range(31)] + [(0.32, 0.45 + 0.15 * t / 15) for t in range(16)])
        await stroke([(0.38, 0.36 + 0.24 * t / 20) for t in range(21)])
        await stroke([(0.38 + 0.004 * math.cos(t), 0.3 + 0.004 * math.sin(t)) for t in range(8)])
        heart = [(0.62 + 0.09 * (16 * math.sin(t) ** 3) / 16,
                  0.38 - 0.09 * (13 * math.cos(t) - 5 * math.cos(2 * t) - 2 * math.cos(3 * t)
                                 - math.cos(4 * t)) / 16 * 1.6)
                 for t in np.linspace(0, 2 * math.pi, 80)]
        await stroke(heart)
        await page.wait_for_timeout(300)
        await save(page, "draw")
    finally:
        await page.close()
        await app.stop()


async def calibration(browser: Any, tmp: Path) -> None:
    from hapticchat.apps.calibrate_live import LiveCalibration
    from hapticchat.apps.touch_camera import DotFollowingCamera

    config = Config()
    camera = DotFollowingCamera(config.screen, seed=1)
    flow: LiveCalibration
    server = UIServer(UI, on_control=lambda e: flow.on_control(e), page="calibrate.html",
                      jpeg_quality=95)
    flow = LiveCalibration(server, camera, config.screen, config.tracker,
                           out=tmp / "calib.yaml", steady_frames=4)
    flow.display.listeners.append(camera.shown)
    url = await server.start()
    run = asyncio.ensure_future(flow.run())
    page = await browser.new_page(viewport=VIEW)
    try:
        await page.goto(url)
        await page.wait_for_selector("#btn-start", state="visible")
        await save(page, "calib-start")
        await page.click("#btn-start")
        await page.wait_for_function("window.hcCalib.step && window.hcCalib.step.step === "
                                     "'triangle' && window.hcCalib.frames > 0")
        await page.wait_for_timeout(200)
        await save(page, "calib-triangle")
        await page.wait_for_selector("#btn-continue", state="visible", timeout=60000)
        await page.wait_for_timeout(300)
        await save(page, "calib-border")
        await page.click("#btn-continue")
        await page.wait_for_function("window.hcCalib.step.step === 'ref2'", timeout=60000)
        await page.wait_for_timeout(300)
        await save(page, "calib-dot")
        await page.wait_for_selector("#btn-save", state="visible", timeout=120000)
        await save(page, "calib-verify")
        await page.click("#btn-save")
        await asyncio.wait_for(run, 10)
    finally:
        if not run.done():
            run.cancel()
        await page.close()
        await server.stop()


async def main() -> None:
    from playwright.async_api import async_playwright

    OUT.mkdir(parents=True, exist_ok=True)
    tmp = Path("/tmp/hapticchat-ui-shots")
    tmp.mkdir(exist_ok=True)
    async with async_playwright() as playwright:
        browser = await playwright.chromium.launch(
            executable_path="/usr/bin/chromium", args=["--no-sandbox"])
        await call_view(browser)
        await drawing(browser, tmp)
        await calibration(browser, tmp)
        await browser.close()


if __name__ == "__main__":
    asyncio.run(main())
