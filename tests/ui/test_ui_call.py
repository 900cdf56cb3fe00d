"""The call view in real headless Chromium: frames render, the overlay sits where Python says,
a click becomes a touch on the right box, and the page's controls reach the app."""

from __future__ import annotations

import asyncio
from typing import Any

import cv2
import numpy as np
import pytest
from skimage import data

from hapticchat import clock
from hapticchat.body import BodyLayout, BodyRegions
from hapticchat.settings import UISettings
from hapticchat.ui.letterbox import fit
from hapticchat.ui.server import ControlEvent, UIServer
from hapticchat.ui.view import LatestFrame, ScreenTouch, ViewFrame

pytestmark = [pytest.mark.browser, pytest.mark.asyncio(loop_scope="session")]

VIEW_W, VIEW_H = 960, 600
QUADRANTS = ((40, 40, 220), (40, 200, 40), (220, 80, 30), (200, 200, 200))  # BGR


ASTRONAUT = np.ascontiguousarray(cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR))


def astronaut_layout() -> BodyLayout:
    """The real pipeline on a real photograph (Haar face, Vitruvian boxes)."""
    layout = BodyRegions().process(ASTRONAUT, 0.0)
    assert layout is not None
    return layout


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


def stroke_centre(line: np.ndarray, expected: float, colour: str, reach: int = 6) -> float:
    """Centre of the overlay's stroke pixels within `reach` of `expected` along a pixel line."""
    lo = max(0, round(expected) - reach)
    segment = line[lo:round(expected) + reach + 1].astype(int)
    b, g, r = segment[:, 0], segment[:, 1], segment[:, 2]
    if colour == "red":  # #ff2a2a, unlike the orange suit it is drawn over (g well above b)
        mask = (r > 200) & (g < 70) & (b < 70) & (np.abs(g - b) < 20)
    else:  # the face's #ffd400
        mask = (r > 200) & (g > 170) & (b < 80)
    assert mask.any(), f"no {colour} stroke near {expected:.1f}"
    return float(lo + np.flatnonzero(mask).mean())


async def test_overlay_boxes_sit_where_the_python_layout_says(page: Any,
                                                             ui_settings: UISettings) -> None:
    layout = astronaut_layout()
    frames = LatestFrame()
    server = UIServer(ui_settings, frames=frames)
    url = await server.start()
    try:
        frames.put(ViewFrame(ASTRONAUT, clock.now_ms(), 0, layout))
        await open_view(page, url)
        shot = await screenshot(page)
        box = fit(VIEW_W, VIEW_H, 512, 512)
        for region in layout.all_boxes:
            colour = "yellow" if region.id == 0 else "red"
            x0, y0 = box.to_view(region.x, region.y)
            x1, y1 = box.to_view(region.x + region.w, region.y + region.h)
            row = shot[round((y0 + y1) / 2)]
            column = shot[:, round((x0 + x1) / 2)]
            # Mid-height row: the left and right edges; mid-width column: top and bottom.
            for line, edge in ((row, x0), (row, x1), (column, y0), (column, y1)):
                assert abs(stroke_centre(line, edge, colour) - edge) <= 2.0, (region.id, edge)
    finally:
        await server.stop()


async def test_a_click_on_a_shoulder_box_is_a_touch_on_that_box(page: Any,
                                                                ui_settings: UISettings) -> None:
    layout = astronaut_layout()
    shoulder = layout.box(5)
    assert shoulder.name == "left shoulder"
    touches: list[ScreenTouch] = []
    frames = LatestFrame()
    server = UIServer(ui_settings, frames=frames, on_touch=touches.append)
    url = await server.start()
    try:
        frames.put(ViewFrame(ASTRONAUT, clock.now_ms(), 5, layout))
        await open_view(page, url)
        x, y = fit(VIEW_W, VIEW_H, 512, 512).to_view(shoulder.cx, shoulder.cy)
        await page.mouse.click(x, y)
        for _ in range(50):
            if len(touches) >= 2:
                break
            await asyncio.sleep(0.02)
        assert [t.phase for t in touches] == ["down", "up"]
        assert all(t.box == 5 and t.frame_index == 5 and t.source == "mouse" for t in touches)
        first = touches[0]
        assert first.frame is not None and first.hit is not None
        assert (first.frame.fx, first.frame.fy) == pytest.approx(
            (shoulder.cx, shoulder.cy), abs=0.003)
        assert (first.hit.u_in_box, first.hit.v_in_box) == pytest.approx((0.5, 0.5), abs=0.03)
        # The page shows the touched box's number large (Fig. 18).
        await page.wait_for_function("window.hcView.touch && window.hcView.touch.box === 5")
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
