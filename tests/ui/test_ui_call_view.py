"""`CallView` in real Chromium: a person jumping between two places on alternate frames, streamed
at 30 fps; every frame the page draws carries the layout found on that very frame (a layout from
the neighbouring frame would put the face box 80 px off). Frames whose layout is held (the face
was not detected on them, so the body package keeps the last one) say so and are skipped."""

from __future__ import annotations

import asyncio
from typing import Any

import cv2
import numpy as np
import pytest
from skimage import data

from hapticchat import clock
from hapticchat.apps.call_view import CallView
from hapticchat.settings import BodySettings, UISettings

pytestmark = [pytest.mark.browser, pytest.mark.asyncio(loop_scope="session")]

PHOTO = cv2.resize(cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)[:384], (640, 480))


def shifted(dx_px: int) -> np.ndarray:
    """The photo moved right by `dx_px` (edge pixels repeated), like a person swaying."""
    matrix = np.float32([[1, 0, dx_px], [0, 1, 0]])
    return cv2.warpAffine(PHOTO, matrix, (640, 480), borderMode=cv2.BORDER_REPLICATE)


async def test_each_drawn_frame_carries_its_own_layout(page: Any,
                                                       ui_settings: UISettings) -> None:
    # No smoothing: the face box is exactly the detection on its frame.
    view = CallView(ui_settings, BodySettings(smoothing=0.0, max_jump_faces=2.0))
    url = await view.start()
    drawn: list[tuple[int, float]] = []
    try:
        await page.goto(url)
        await page.expose_function("hcRecord", lambda index, face_x: drawn.append(
            (int(index), float(face_x))))
        await page.evaluate("""() => {
            const original = window.hcView;
            let last = -1;
            setInterval(() => {
              const h = original.header;
              if (h && h.index !== last && h.boxes && !h.held) {
                last = h.index; window.hcRecord(h.index, h.boxes[0].x);
              }
            }, 5);
        }""")
        shifts: dict[int, int] = {}
        for k in range(45):  # 1.5 s of video
            dx = 80 * (k % 2)
            view.submit(shifted(dx), clock.now_ms())
            shifts[view.frames_in] = dx
            await asyncio.sleep(1 / 30)
        await asyncio.sleep(0.3)
    finally:
        await view.stop()
    assert len(drawn) >= 15, drawn
    xs = np.array([x for _, x in drawn]) * 640
    dxs = np.array([shifts[index] for index, _ in drawn])
    assert set(dxs) == {0, 80}  # both places were drawn
    x0 = np.median(xs[dxs == 0])
    # Haar boxes jitter by up to ~16 px between detections (the detector runs at 320 px); the
    # neighbour's layout would be 80 px off, so 30 px tells them apart.
    assert np.abs(xs - (x0 + dxs)).max() <= 30.0, list(zip(dxs, xs, strict=True))
    assert view.frames_shown <= view.frames_in
