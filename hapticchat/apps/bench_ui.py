"""`hapticchat bench ui`: the call view's video path measured in real headless Chromium.

Frames (the astronaut photograph, 640x480, with its body layout) are put into the UI at a fixed
rate for a few seconds while a headless Chromium shows the call view; the server's own
acknowledgement timing gives the displayed frame rate, the capture-to-drawn latency (p50, p95)
and how many frames were skipped because the page was still drawing the previous one (dropped,
never queued). Needs Chromium (`--chromium PATH`) and the test extras (playwright).
"""

from __future__ import annotations

import asyncio
import json
import statistics
import sys
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hapticchat import clock
from hapticchat.errors import UIError
from hapticchat.settings import Config, UISettings
from hapticchat.ui.server import UIServer
from hapticchat.ui.view import LatestFrame, ViewFrame

__all__ = ["run_bench_ui"]


def _frame() -> np.ndarray:
    from skimage import data

    photo = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)  # type: ignore[no-untyped-call]
    return np.ascontiguousarray(cv2.resize(photo[:384], (640, 480), interpolation=cv2.INTER_AREA))


async def _measure(chromium: Path, seconds: float, fps: float) -> dict[str, Any]:
    try:
        from playwright.async_api import async_playwright
    except ImportError as exc:
        raise UIError("bench ui needs playwright: pip install -e '.[test]'") from exc
    from hapticchat.body import BodyRegions

    image = _frame()
    layout = BodyRegions().process(image, 0.0)
    frames = LatestFrame()
    server = UIServer(UISettings(host="127.0.0.1", port=0, open_browser=False), frames=frames)
    url = await server.start()
    put = 0
    try:
        async with async_playwright() as playwright:
            try:
                browser = await playwright.chromium.launch(
                    executable_path=str(chromium), args=["--no-sandbox"])
            except Exception as exc:  # playwright raises its own Error for a missing binary
                raise UIError(f"{chromium}: cannot start Chromium ({exc.__class__.__name__}); "
                              "install it or pass --chromium PATH") from exc
            page = await browser.new_page(viewport={"width": 1280, "height": 800})
            await page.goto(url)
            frames.put(ViewFrame(image, clock.now_ms(), 0, layout))
            await page.wait_for_function("window.hcView && window.hcView.frames > 0")
            server.latency_log_ms.clear()
            drawn_before = server.frames_drawn
            start = clock.now_ms()
            interval_ms = 1000.0 / fps
            while clock.now_ms() - start < seconds * 1000.0:
                put += 1
                frames.put(ViewFrame(image, clock.now_ms(), put, layout))
                await asyncio.sleep(max(0.0, (start + put * interval_ms - clock.now_ms()) / 1e3))
            elapsed_s = (clock.now_ms() - start) / 1000.0
            await asyncio.sleep(0.3)  # the last frames' acknowledgements
            drawn = server.frames_drawn - drawn_before
            await browser.close()
    finally:
        await server.stop()
    latencies = sorted(server.latency_log_ms)
    if not latencies:
        raise UIError("bench ui: the page drew no frame")
    return {
        "frames_put": put, "frames_drawn": drawn, "dropped": put - drawn,
        "displayed_fps": round(drawn / elapsed_s, 1),
        "latency_ms": {"p50": round(statistics.median(latencies), 1),
                       "p95": round(latencies[int(0.95 * (len(latencies) - 1))], 1)},
    }


def run_bench_ui(config: Config, *, chromium: Path, seconds: float, fps: float,
                 as_json: bool) -> int:
    result = asyncio.run(_measure(chromium, seconds, fps))
    if as_json:
        print(json.dumps(result))
    else:
        print(f"call view, 640x480 at {fps:g} fps for {seconds:g} s in headless Chromium "
              f"(1280x800): displayed {result['displayed_fps']} fps, "
              f"capture-to-drawn latency p50 {result['latency_ms']['p50']} ms, "
              f"p95 {result['latency_ms']['p95']} ms, "
              f"{result['dropped']} of {result['frames_put']} frames skipped (never queued)",
              file=sys.stdout)
    return 0
