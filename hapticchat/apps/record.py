"""`hapticchat record --out DIR`: record a touchset from a real webcam (the paper's evaluation).

The page shows the triangle pattern (captured for the border), the plain white, black, red,
green and blue screens (captured without a finger, for the best tracker), nine reference dots
(the paper's two first), then test dots on each chosen background (black, or image files such
as chat screenshots); for each dot the user rests a finger on it, the dot goes away and
`frames_per_dot` frames are recorded with the dot as the truth (`GuidedFlow.capture_without_dot`:
the screen then shows exactly the background), plus one empty frame per background, which is
also that background's pattern (what the screen showed during its frames). Everything is
written with `TouchsetWriter`, so `hapticchat bench accuracy DIR` scores the user's own hardware
with the paper's Table 1 rules, with either method (`--method paper` uses the triangle and the
first two references).
"""

from __future__ import annotations

import asyncio
import logging
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from hapticchat.apps.calibration_store import BEST_PATTERNS, write_reference
from hapticchat.apps.guided import Button, GuidedFlow
from hapticchat.apps.tracking import tracker_settings
from hapticchat.errors import CameraError, TouchsetError
from hapticchat.settings import Config, ScreenSettings, TrackerSettings
from hapticchat.sim.touchset import CameraSize, TouchPoint, TouchsetWriter
from hapticchat.sources import CapturedFrame, FrameSource
from hapticchat.touch.finger import find_finger
from hapticchat.ui.screens import ScreenPoint, best_reference_points, dot_screen
from hapticchat.ui.server import UIServer

__all__ = ["Background", "TouchsetRecording", "dot_grid", "load_backgrounds", "run_record"]

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Background:
    name: str
    image: np.ndarray | None  # None = black


def load_backgrounds(specs: Sequence[str]) -> list[Background]:
    """`black` or image files (named by their stem); at least black when none is given."""
    backgrounds = []
    for spec in specs or ["black"]:
        if spec == "black":
            backgrounds.append(Background("black", None))
            continue
        image = cv2.imread(spec, cv2.IMREAD_COLOR) if Path(spec).is_file() else None
        if image is None:
            raise CameraError(f"{spec}: cannot read the background image (give a PNG or JPEG)")
        name = Path(spec).stem
        # A background is also a pattern named after it: it must not take a calibration
        # screen's name (or a reference's, ref_<k>), or the touchset would say it showed that.
        if name in BEST_PATTERNS or name.startswith("ref_"):
            raise CameraError(f"{spec}: a background named {name!r} would be taken for the "
                              "calibration screen of that name; rename the file")
        backgrounds.append(Background(name, image))
    return backgrounds


def dot_grid(screen: ScreenSettings, grid_mm: float) -> list[ScreenPoint]:
    """A grid of test dots inside the camera's visible triangle (widening toward the bottom)."""
    points = []
    y_mm = 0.4 * screen.height_mm
    while y_mm <= 0.93 * screen.height_mm:
        half_mm = 0.5 * (y_mm + 20.0)  # inside a 60° camera's view at e ≈ 20 mm
        k = 0
        offsets = [0.0]
        while (k + 1) * grid_mm <= half_mm:
            k += 1
            offsets += [k * grid_mm, -k * grid_mm]
        for dx_mm in sorted(offsets):
            x_mm = screen.width_mm / 2 + dx_mm
            if 15.0 <= x_mm <= screen.width_mm - 15.0:
                points.append(ScreenPoint(x_mm / screen.mm_per_px_x, y_mm / screen.mm_per_px_y))
        y_mm += grid_mm
    return points


class TouchsetRecording(GuidedFlow):
    def __init__(self, server: UIServer, camera: FrameSource, screen: ScreenSettings,
                 settings: TrackerSettings, *, out: Path, backgrounds: Sequence[Background],
                 grid_mm: float = 30.0, frames_per_dot: int = 1, user: str = "0",
                 limit: int | None = None, steady_frames: int = 6,
                 dot_timeout_s: float = 30.0) -> None:
        self.points = dot_grid(screen, grid_mm)[:limit]
        self.references = best_reference_points(screen)
        steps = ["start", "triangle", "border", "screens",
                 *[f"ref{k + 1}" for k in range(len(self.references))],
                 *[f"bg{k}" for k in range(len(backgrounds))], "done"]
        super().__init__(server, camera, screen, steps=steps, steady_frames=steady_frames)
        self.settings = settings
        self.out = out
        self.backgrounds = list(backgrounds)
        self.frames_per_dot = frames_per_dot
        self.user = user
        self.dot_timeout_s = dot_timeout_s
        self.recorded = 0
        self.skipped = 0

    async def run(self) -> Path:
        self.step("start", "Record a touchset",
                  f"{len(self.points)} dots on {len(self.backgrounds)} background(s): rest your "
                  "finger on each red dot until the next appears. Keep the camera still.",
                  buttons=[Button("start", "Start recording", primary=True)])
        await self.button("start")
        first = await self.frame()
        height_px, width_px = first.image.shape[:2]
        writer = TouchsetWriter(self.out, screen=self.screen,
                                camera=CameraSize(width_px, height_px),
                                source={"kind": "recorded", "generator": "hapticchat record"})
        border_v = await self._triangle(writer)
        screens = await self.capture_screens()
        for plain in screens:
            writer.add_pattern(plain.name, plain.displayed, plain.captured)
        observe = self._finger(border_v)
        # The paper's two are needed by either method; a later one out of reach is left out
        # (the best tracker needs 4 of them).
        for ref in await self.capture_references(self.references, observe, required=2,
                                                 timeout_s=self.dot_timeout_s):
            write_reference(writer, ref, screens)
        for b, background in enumerate(self.backgrounds):
            await self._background(writer, b, background, observe)
        path = writer.close()
        self.display.show(dot_screen(self.screen, None))
        self.step("done", "Touchset recorded",
                  f"{self.recorded} frames written to {self.out} ({self.skipped} dots skipped). "
                  f"Score it with: hapticchat bench accuracy {self.out}")
        return path

    def _say(self, name: str) -> Callable[[str], None]:
        def say(status: str) -> None:
            title = self._last_step.get("title", "")
            self.step(name, title, status, panel=False, hint=f"{title}: {status.lower()}",
                      buttons=[Button("skip", "Skip dot")] if name.startswith("bg") else ())
        return say

    def _finger(self, border_v: float) -> Callable[[CapturedFrame], tuple[float, float] | None]:
        def observe(frame: CapturedFrame) -> tuple[float, float] | None:
            finger = find_finger(frame.image, border_v, self.settings)
            return None if finger is None or finger.length_px <= 0 else (
                finger.tip_u_px, finger.tip_v_px)
        return observe

    async def _triangle(self, writer: TouchsetWriter) -> float:
        border, pattern, capture = await self.capture_border(
            "", then="Next the screen turns white, black, red, green and blue: keep your hands "
                     "away until the first dot appears.")
        writer.add_pattern("triangle", pattern, capture)
        return border.v_px

    async def _background(self, writer: TouchsetWriter, b: int, background: Background,
                          observe: Callable[[CapturedFrame], tuple[float, float] | None]) -> None:
        group = {"background": background.name, "user": self.user}
        name = f"bg{b}"
        self.step(name, f"Background {background.name}", "Keep your hand away from the screen.",
                  panel=False, hint=f"{background.name}: keep your hand away")
        shown = dot_screen(self.screen, None, background=background.image)
        await self.show(shown)
        # The truth of this frame is "no touch" because the user was asked to keep away, not
        # because the tracker says so (judging the tracker is what the touchset is for).
        for _ in range(3):
            frame = await self.frame()
        writer.add_frame(frame.image, None, group=group)
        if background.name != "black":   # black is already a pattern, the calibration screen
            # Named like the frames' background group: what the screen showed during them
            # (`Touchset.displayed_name`), for the best tracker's silhouette path.
            writer.add_pattern(background.name, shown, frame.image)
        for k, point in enumerate(self.points):
            title = f"{background.name}: dot {k + 1} of {len(self.points)}"
            self.step(name, title, "Touch the dot and hold still.", panel=False, hint=title,
                      buttons=[Button("skip", "Skip dot")])
            await self.show(dot_screen(self.screen, point, background=background.image), point)
            rested = await self.rest_on_dot(observe, timeout_s=self.dot_timeout_s,
                                            on_wait=self._say(name))
            if rested is None:
                self.skipped += 1
                continue
            # The frames are taken with the dot gone, so the screen shows exactly the
            # background pattern (what the best tracker is told) and no bright ring under the
            # finger, as in a call; if the finger moved when the dot went, the frame with it.
            plain = await self.capture_without_dot(observe, point, rested[1],
                                                   background=background.image)
            image = rested[0].image if plain is None else plain[0]
            for n in range(self.frames_per_dot):
                if n:
                    frame = await self.frame()
                    if observe(frame) is None:
                        break
                    image = frame.image
                writer.add_frame(image, TouchPoint(point.x_px, point.y_px), group=group)
                self.recorded += 1
            print(f"\rrecorded {self.recorded} frames", end="", file=sys.stderr, flush=True)
        print(file=sys.stderr)


def run_record(config: Config, *, out: Path, camera: str, backgrounds: Sequence[str],
               grid_mm: float, frames_per_dot: int, user: str, limit: int | None) -> int:
    from hapticchat.apps.touch_camera import open_touch_camera, shown_listener

    if (out / "touchset.json").exists():
        raise TouchsetError(f"{out}: already holds a touchset; record into a new folder")
    if grid_mm < 5.0 or frames_per_dot < 1:
        raise TouchsetError("record: --grid-mm must be at least 5 and --frames-per-dot at least 1")
    chosen = load_backgrounds(backgrounds)
    source = open_touch_camera(config, camera)

    async def serve() -> Path:
        flow: TouchsetRecording
        server = UIServer(config.ui, on_control=lambda e: flow.on_control(e),
                          page="calibrate.html", jpeg_quality=95)
        flow = TouchsetRecording(server, source, config.screen, tracker_settings(config),
                                 out=out, backgrounds=chosen, grid_mm=grid_mm,
                                 frames_per_dot=frames_per_dot, user=user, limit=limit)
        listener = shown_listener(source)
        if listener is not None:
            flow.display.listeners.append(listener)
        url = await server.start()
        print(f"recording at {url}: open it full screen on the monitor the camera watches",
              file=sys.stderr)
        try:
            return await flow.run()
        finally:
            await server.stop()
            source.close()

    path = asyncio.run(serve())
    print(f"{path}: written; score it with `hapticchat bench accuracy {out}`")
    return 0
