"""`hapticchat draw`: the paper's writing/drawing application (§4.3.2) on the local UI.

Touches (from the page's mouse or touch screen, or from the webcam tracker when a calibration
is given) go through `UIServer`'s touch path into a `Drawing`; the page shows the buttons and
the smoothed ink it is sent. "Save PNG" writes the drawing at the screen's resolution.
"""

from __future__ import annotations

import asyncio
import logging
import sys
from pathlib import Path

import cv2

from hapticchat.apps.calibration_store import load_tracker
from hapticchat.apps.camera_touch import CameraTouches, ui_touch_sink
from hapticchat.apps.touch_camera import open_touch_camera
from hapticchat.errors import UIError
from hapticchat.settings import Config, UISettings
from hapticchat.ui.drawing import Drawing
from hapticchat.ui.server import ControlEvent, UIServer
from hapticchat.ui.view import ScreenTouch

__all__ = ["DrawApp", "run_draw"]

_log = logging.getLogger(__name__)


class DrawApp:
    """The drawing page and its model; `touch` is the UI's touch sink."""

    def __init__(self, ui: UISettings, *, out: Path, width_px: int, height_px: int) -> None:
        self.out = out
        self.size_px = (width_px, height_px)
        self.model = Drawing()
        self.saved = 0
        self.server = UIServer(ui, on_touch=self.touch, on_control=self.control,
                               page="draw.html")

    async def start(self) -> str:
        return await self.server.start()

    async def stop(self) -> None:
        await self.server.stop()

    def touch(self, event: ScreenTouch) -> None:
        x, y = event.x_px / event.view_w_px, event.y_px / event.view_h_px
        button = self.model.button_at(x, y) if event.phase == "down" else None
        if button is not None:
            self.press(button.name)
            return
        ink = self.model.touch(event.phase, x, y)
        if ink is not None:
            op, stroke, (px, py) = ink
            self.server.publish("ink", {"op": op, "stroke": stroke, "x": px, "y": py})

    def control(self, event: ControlEvent) -> None:
        if event.name == "sync":
            self.server.publish("drawing", self.model.to_json())

    def press(self, name: str) -> None:
        if name == "save":
            self.save()
            return
        self.model.press(name)
        self.server.publish("drawing", self.model.to_json())

    def save(self) -> Path:
        image = self.model.render(*self.size_px)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(self.out), image):
            raise UIError(f"{self.out}: cannot write the PNG (check the folder exists and is "
                          "writable)")
        self.saved += 1
        _log.info("saved %s (%d strokes)", self.out, len(self.model.strokes))
        self.server.publish("saved", {"path": str(self.out), "strokes": len(self.model.strokes)})
        return self.out


async def _serve(app: DrawApp, duration_s: float | None,
                 camera: CameraTouches | None = None) -> None:
    url = await app.start()
    print(f"drawing at {url} (Ctrl-C to quit); Save PNG writes {app.out}", file=sys.stderr)
    if camera is not None:
        camera.start()
    try:
        if duration_s is None:
            await asyncio.Event().wait()
        else:
            await asyncio.sleep(duration_s)
    finally:
        if camera is not None:
            await camera.stop()
        await app.stop()


def run_draw(config: Config, *, out: Path, calib: Path | None = None,
             camera: str | None = None, duration_s: float | None = None) -> int:
    """Serve the drawing page until interrupted (or for `duration_s`); 0 on a clean exit."""
    if (calib is None) != (camera is None):
        raise UIError("draw: give both --calib DIR|FILE and --camera N for webcam touches, or "
                      "neither")
    app = DrawApp(config.ui, out=out, width_px=config.screen.width_px,
                  height_px=config.screen.height_px)
    touches = None
    if calib is not None and camera is not None:
        # The page draws the board itself, so the best tracker is not told what is displayed
        # and finds fingers by colour; the paper's method never needs it.
        loaded = load_tracker(calib, config.tracker)
        note = loaded.note(config.tracker.method)
        if note is not None:
            print(note, file=sys.stderr)
        touches = CameraTouches(open_touch_camera(config, camera), loaded.tracker,
                                ui_touch_sink(app.server, config.screen))
    asyncio.run(_serve(app, duration_s, touches))
    return 0
