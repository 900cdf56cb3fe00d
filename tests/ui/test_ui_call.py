"""The call view in real headless Chromium: frames render, the overlay sits where Python says,
a click becomes a touch on the right box, and the page's controls reach the app."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import pytest

from hapticchat import clock
from hapticchat.settings import UISettings
from hapticchat.ui.letterbox import fit
from hapticchat.ui.server import ControlEvent, UIServer
from hapticchat.ui.view import LatestFrame, ScreenTouch, ViewFrame

pytestmark = [pytest.mark.browser, pytest.mark.asyncio(loop_scope="session")]

VIEW_W, VIEW_H = 960, 600
QUADRANTS = ((40, 40, 220), (40, 200, 40), (220, 80, 30), (200, 200, 200))  # BGR


@dataclass(frozen=True)
class Region:
    id: int
    x: float
    y: float
    w: float
    h: float


@dataclass(frozen=True)
class Layout:
    boxes: tuple[Region, ...]

    def hit(self, fx: float, fy: float) -> int | None:
        for box in self.boxes:
            if box.x <= fx < box.x + box.w and box.y <= fy < box.y + box.h:
                return box.id
        return None


def quadrant_image(width_px: int = 640, height_px: int = 480) -> np.ndarray:
    image = np.zeros((height_px, width_px, 3), np.uint8)
    hw, hh = width_px // 2, height_px // 2
    for k, colour in enumerate(QUADRANTS):
        image[(k // 2) * hh:(k // 2 + 1) * hh, (k % 2) * hw:(k % 2 + 1) * hw] = colour
    return image


async def open_view(page: Any, url: str) -> None:
    await page.goto(url)
    await page.wait_for_function("window.hcView && window.hcView.frames > 0", timeout=5000)


async def screenshot(page: Any) -> np.ndarray:
    png = await page.screenshot()
    return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)


async def test_frames_render_letterboxed_with_their_colours(page: Any,
                                                            ui_settings: UISettings) -> None:
    frames = LatestFrame()
    server = UIServer(ui_settings, frames=frames)
    url = await server.start()
    try:
        frames.put(ViewFrame(quadrant_image(), clock.now_ms(), 0))
        await open_view(page, url)
        shot = await screenshot(page)
        box = fit(VIEW_W, VIEW_H, 640, 480)
        for k, colour in enumerate(QUADRANTS):
            x, y = box.to_view(0.25 + 0.5 * (k % 2), 0.25 + 0.5 * (k // 2))
            pixel = shot[int(y), int(x)].astype(int)
            assert np.abs(pixel - colour).max() <= 12, (k, pixel, colour)
        # The letterbox bars (left and right of a 4:3 frame in a 16:10 view) are black.
        assert shot[VIEW_H // 2, int(box.left_px) // 2].max() <= 10
        # A second frame replaces the first: the page shows the newest one.
        frames.put(ViewFrame(np.full((480, 640, 3), (0, 255, 255), np.uint8), clock.now_ms(), 1))
        await page.wait_for_function("window.hcView.header.index === 1", timeout=5000)
        shot = await screenshot(page)
        assert np.abs(shot[VIEW_H // 2, VIEW_W // 2].astype(int) - (0, 255, 255)).max() <= 12
    finally:
        await server.stop()


def red_run_centre(line: np.ndarray, expected: float, reach: int = 6) -> float:
    """Centre of the red stroke pixels within `reach` of `expected` along a pixel line."""
    lo = max(0, round(expected) - reach)
    segment = line[lo:round(expected) + reach + 1].astype(int)
    red = (segment[:, 2] > 180) & (segment[:, 1] < 90) & (segment[:, 0] < 90)
    assert red.any(), f"no red stroke near {expected:.1f}"
    return float(lo + np.flatnonzero(red).mean())


async def test_overlay_boxes_sit_where_the_python_layout_says(page: Any,
                                                             ui_settings: UISettings) -> None:
    layout = Layout((
        Region(1, 0.10, 0.55, 0.16, 0.16), Region(2, 0.26, 0.55, 0.16, 0.16),
        Region(7, 0.62, 0.40, 0.21, 0.30),
    ))
    frames = LatestFrame()
    server = UIServer(ui_settings, frames=frames)
    url = await server.start()
    try:
        frames.put(ViewFrame(np.full((480, 640, 3), 90, np.uint8), clock.now_ms(), 0, layout))
        await open_view(page, url)
        shot = await screenshot(page)
        box = fit(VIEW_W, VIEW_H, 640, 480)
        for region in layout.boxes:
            x0, y0 = box.to_view(region.x, region.y)
            x1, y1 = box.to_view(region.x + region.w, region.y + region.h)
            row = shot[round((y0 + y1) / 2)]
            column = shot[:, round((x0 + x1) / 2)]
            # Row at mid-height of the box: left and right edges; column: top and bottom.
            assert abs(red_run_centre(row, x0) - x0) <= 2.0, region
            assert abs(red_run_centre(row, x1) - x1) <= 2.0, region
            assert abs(red_run_centre(column, y0) - y0) <= 2.0, region
            assert abs(red_run_centre(column, y1) - y1) <= 2.0, region
    finally:
        await server.stop()


async def test_a_click_on_a_box_is_a_touch_on_that_box(page: Any,
                                                      ui_settings: UISettings) -> None:
    layout = Layout((Region(0, 0.40, 0.10, 0.20, 0.30), Region(8, 0.55, 0.55, 0.15, 0.15)))
    touches: list[ScreenTouch] = []
    frames = LatestFrame()
    server = UIServer(ui_settings, frames=frames, on_touch=touches.append)
    url = await server.start()
    try:
        frames.put(ViewFrame(quadrant_image(), clock.now_ms(), 5, layout))
        await open_view(page, url)
        x, y = fit(VIEW_W, VIEW_H, 640, 480).to_view(0.625, 0.625)
        await page.mouse.click(x, y)
        for _ in range(50):
            if len(touches) >= 2:
                break
            await asyncio.sleep(0.02)
        assert [t.phase for t in touches] == ["down", "up"]
        assert all(t.box == 8 and t.frame_index == 5 and t.source == "mouse" for t in touches)
        assert touches[0].frame is not None
        assert touches[0].frame.fx == pytest.approx(0.625, abs=0.002)
        assert touches[0].frame.fy == pytest.approx(0.625, abs=0.002)
        # The bars are outside the frame: no box, inside False.
        await page.mouse.click(20, VIEW_H / 2)
        await page.wait_for_timeout(150)
        assert touches[-1].box is None and touches[-1].frame is not None
        assert not touches[-1].frame.inside
    finally:
        await server.stop()


async def test_mute_and_consent_reach_the_app(page: Any, ui_settings: UISettings) -> None:
    controls: list[ControlEvent] = []
    server = UIServer(ui_settings, on_control=controls.append)
    url = await server.start()
    try:
        await page.goto(url)
        await page.wait_for_function("window.hcStatus !== undefined", timeout=5000)
        server.set_status(call="connected", peer="bob", jacket="emulator ok")
        await page.wait_for_function("document.getElementById('st-peer').textContent === 'bob'")
        await page.click("#mute")
        await page.wait_for_function("window.hcStatus.muted === true", timeout=3000)
        assert server.status.muted and controls[-1] == ControlEvent("mute", True)
        answer = asyncio.ensure_future(server.ask_consent("bob", timeout_s=5.0))
        await page.wait_for_selector("#consent:not([hidden])", timeout=3000)
        await page.click("#consent-yes")
        assert await answer is True
        assert await page.is_hidden("#consent")
    finally:
        await server.stop()
