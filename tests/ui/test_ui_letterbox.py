"""The letterbox maths: the Python module, and the page's JS mirror agreeing with it in Chromium."""

from __future__ import annotations

import random
from typing import Any

import pytest

from hapticchat.errors import UIError
from hapticchat.ui.letterbox import fit
from hapticchat.ui.server import STATIC_DIR


def test_wide_frame_in_tall_view_gets_bars_above_and_below() -> None:
    box = fit(800.0, 800.0, 640.0, 480.0)
    assert (box.left_px, box.top_px, box.width_px, box.height_px) == (0.0, 100.0, 800.0, 600.0)
    assert box.to_frame(400.0, 400.0).fx == pytest.approx(0.5)
    assert box.to_frame(400.0, 400.0).fy == pytest.approx(0.5)
    assert not box.to_frame(400.0, 50.0).inside  # on the top bar
    assert box.to_frame(0.0, 100.0).inside  # the frame's corner is inside


def test_tall_frame_in_wide_view_gets_bars_left_and_right() -> None:
    box = fit(1280.0, 1024.0, 480.0, 640.0)
    assert box.height_px == 1024.0 and box.width_px == pytest.approx(768.0)
    assert box.left_px == pytest.approx(256.0) and box.top_px == 0.0
    assert box.to_view(1.0, 1.0) == pytest.approx((1024.0, 1024.0))


def test_round_trip_view_to_frame_to_view() -> None:
    rng = random.Random(3)
    for _ in range(200):
        box = fit(rng.uniform(50, 4000), rng.uniform(50, 4000), rng.uniform(16, 2000),
                  rng.uniform(16, 2000))
        x, y = rng.uniform(0, box.view_w_px), rng.uniform(0, box.view_h_px)
        point = box.to_frame(x, y)
        assert box.to_view(point.fx, point.fy) == pytest.approx((x, y), abs=1e-9)


def test_sizes_must_be_positive() -> None:
    with pytest.raises(UIError, match="positive"):
        fit(0.0, 600.0, 640.0, 480.0)


@pytest.mark.browser
@pytest.mark.asyncio(loop_scope="session")
async def test_the_page_js_gives_the_same_numbers(page: Any) -> None:
    rng = random.Random(11)
    cases = [[rng.uniform(50, 4000), rng.uniform(50, 4000), rng.uniform(16, 2000),
              rng.uniform(16, 2000), rng.uniform(-100, 4100), rng.uniform(-100, 4100),
              rng.uniform(-0.2, 1.2), rng.uniform(-0.2, 1.2)] for _ in range(300)]
    cases.append([1280, 1024, 640, 480, 0, 112, 1, 1])  # exact edges: `inside` must agree
    await page.set_content("<html><body></body></html>")
    await page.add_script_tag(content=(STATIC_DIR / "letterbox.js").read_text())
    results = await page.evaluate(
        """cases => cases.map(([vw, vh, w, h, x, y, fx, fy]) => {
             const box = Letterbox.fit(vw, vh, w, h);
             const p = Letterbox.toFrame(box, x, y);
             return [box.left, box.top, box.width, box.height, p.fx, p.fy, p.inside,
                     ...Letterbox.toView(box, fx, fy)];
           })""",
        cases,
    )
    for (vw, vh, w, h, x, y, fx, fy), js in zip(cases, results, strict=True):
        box = fit(vw, vh, w, h)
        point = box.to_frame(x, y)
        python = [box.left_px, box.top_px, box.width_px, box.height_px, point.fx, point.fy,
                  point.inside, *box.to_view(fx, fy)]
        assert js[6] == python[6]
        assert js[:6] + js[7:] == pytest.approx(python[:6] + python[7:], rel=0, abs=1e-9)
