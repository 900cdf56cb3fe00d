"""The drawing app: the model's smoothing and buttons, and a scripted stroke in real Chromium
appearing on the page's canvas and in the saved PNG."""

from __future__ import annotations

import asyncio
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

from hapticchat.apps.draw import DrawApp
from hapticchat.settings import UISettings
from hapticchat.ui.drawing import BOARD_BGR, BUTTONS, INK_BGR, Drawing


def centre(name: str) -> tuple[float, float]:
    button = next(b for b in BUTTONS if b.name == name)
    return button.x + button.w / 2, button.y + button.h / 2


def test_ink_only_while_started_and_not_on_buttons() -> None:
    model = Drawing(smoothing=0.0, min_step=0.0)
    assert model.touch("down", 0.5, 0.5) is None  # not started
    model.press("start")
    assert model.touch("down", *centre("clear")) is None  # a button is not paper
    assert model.touch("down", 0.1, 0.1) == ("start", 0, (0.1, 0.1))
    assert model.touch("move", 0.2, 0.1) == ("point", 0, (0.2, 0.1))
    model.touch("up", 0.2, 0.1)
    assert model.touch("move", 0.3, 0.3) is None  # lifted: no ink until the next down
    model.press("stop")
    assert model.touch("down", 0.4, 0.4) is None
    model.press("clear")
    assert model.strokes == []


def test_smoothing_damps_jitter_and_follows_the_line() -> None:
    rng = np.random.default_rng(5)
    model = Drawing(smoothing=0.6, min_step=0.0)
    model.press("start")
    model.touch("down", 0.1, 0.5)
    for k in range(1, 200):
        model.touch("move", 0.1 + k * 0.004, 0.5 + rng.normal(0.0, 0.004))
    ys = np.array([p[1] for p in model.strokes[0].points[20:]])
    assert np.std(ys) < 0.5 * 0.004  # jitter at least halved
    assert abs(model.strokes[0].points[-1][0] - 0.896) < 0.01  # lags the pen by < 1 % of width


@pytest.mark.browser
@pytest.mark.asyncio(loop_scope="session")
async def test_a_scripted_stroke_appears_on_the_canvas_and_in_the_png(
        page: Any, ui_settings: UISettings, tmp_path: Path) -> None:
    out = tmp_path / "drawing.png"
    app = DrawApp(ui_settings, out=out, width_px=1280, height_px=800)
    url = await app.start()
    try:
        await page.goto(url)
        await page.wait_for_function("window.hcDraw.buttons.length === 4", timeout=5000)
        width, height = 960, 600

        async def tap(name: str) -> None:
            x, y = centre(name)
            await page.mouse.click(x * width, y * height)

        await tap("start")
        await page.wait_for_function("window.hcDraw.drawing === true", timeout=3000)
        # A diagonal stroke from (0.2, 0.2) to (0.7, 0.6) of the view.
        await page.mouse.move(0.2 * width, 0.2 * height)
        await page.mouse.down()
        await page.mouse.move(0.7 * width, 0.6 * height, steps=40)
        await page.mouse.up()
        await page.wait_for_function(
            "window.hcDraw.strokes.length === 1 && window.hcDraw.strokes[0].length > 20")
        shot = cv2.imdecode(np.frombuffer(await page.screenshot(), np.uint8), cv2.IMREAD_COLOR)
        for t in (0.3, 0.5, 0.7):  # points well inside the stroke (the smoothing lags the ends)
            x, y = (0.2 + 0.5 * t) * width, (0.2 + 0.4 * t) * height
            patch = shot[int(y) - 4:int(y) + 5, int(x) - 4:int(x) + 5].astype(int)
            ink = (patch[..., 0] > 200) & (patch[..., 2] > 110)  # #8fd8ff
            assert ink.any(), (t, patch[4, 4])
        assert (shot[int(0.7 * height), int(0.2 * width)] < 30).all()  # off the stroke: board
        await tap("save")
        for _ in range(100):
            if app.saved:
                break
            await asyncio.sleep(0.02)
        png = cv2.imread(str(out))
        assert png.shape == (800, 1280, 3)
        x, y = int((0.2 + 0.25) * 1280), int((0.2 + 0.2) * 800)
        assert (png[y - 4:y + 5, x - 4:x + 5] == INK_BGR).all(axis=-1).any()
        assert tuple(png[int(0.7 * 800), int(0.2 * 1280)]) == BOARD_BGR
        await tap("clear")
        await page.wait_for_function("window.hcDraw.strokes.length === 0", timeout=3000)
    finally:
        await app.stop()
