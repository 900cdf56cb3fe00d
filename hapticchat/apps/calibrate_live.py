"""`hapticchat calibrate --camera N|synthetic`: the touch calibration as a guided flow.

Method paper (the paper's §3.2): full screen -> the triangle pattern -> capture -> the detected
bottom border shown on the camera preview -> dot 1 -> a steady finger (N frames) -> capture ->
dot 2 -> capture -> the calibration (eqs. 5, 7, 11-14 in `hapticchat.touch`) -> verification:
five dots, each touched, the located point's error in mm shown (the paper's Fig. 12 procedure)
-> save the YAML file. Method best has its own flow (`hapticchat.apps.calibrate_best_live`) and
shares the verification (`verify_dots`). With `--camera synthetic` the renderer is the touch
camera and a scripted finger touches each displayed dot, so the whole flow runs (and is tested)
without a webcam.
"""

from __future__ import annotations

import asyncio
import logging
import math
import statistics
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hapticchat.apps.calibration_store import check_best_out, save_calibration
from hapticchat.apps.guided import Button, GuidedFlow, Observe
from hapticchat.apps.touch_camera import open_touch_camera, shown_listener
from hapticchat.apps.tracking import tracker_settings
from hapticchat.errors import CalibrationError
from hapticchat.settings import Config, ScreenSettings, TrackerSettings
from hapticchat.sources import CapturedFrame, FrameSource
from hapticchat.touch.best.calibration import BestCalibration
from hapticchat.touch.best.setup import AnyTracker
from hapticchat.touch.border import Border
from hapticchat.touch.calibration import Calibration, ReferenceCapture, calibrate
from hapticchat.touch.finger import find_finger
from hapticchat.touch.tracker import TouchTracker
from hapticchat.ui.screens import (
    ScreenPoint,
    dot_screen,
    reference_points,
    verification_points,
)
from hapticchat.ui.server import UIServer

__all__ = ["LiveCalibration", "VerificationResult", "fingertip", "run_calibrate_live",
           "verify_dots"]

_log = logging.getLogger(__name__)
STEPS = ("start", "triangle", "border", "ref1", "ref2", "verify1", "verify2", "verify3",
         "verify4", "verify5", "save")


@dataclass(frozen=True)
class VerificationResult:
    """One verification dot: where it was and where the tracker put the finger (mm)."""

    x_mm: float
    y_mm: float
    found_x_mm: float | None
    found_y_mm: float | None

    @property
    def error_mm(self) -> float | None:
        if self.found_x_mm is None or self.found_y_mm is None:
            return None
        return math.hypot(self.found_x_mm - self.x_mm, self.found_y_mm - self.y_mm)

    def to_json(self) -> dict[str, float | None]:
        return {"x_mm": self.x_mm, "y_mm": self.y_mm, "found_x_mm": self.found_x_mm,
                "found_y_mm": self.found_y_mm, "error_mm": self.error_mm}


class LiveCalibration(GuidedFlow):
    """The flow; `run()` returns the saved calibration, or None if the user quit."""

    def __init__(self, server: UIServer, camera: FrameSource, screen: ScreenSettings,
                 settings: TrackerSettings, *, out: Path, steady_frames: int = 6,
                 dot_timeout_s: float = 60.0) -> None:
        super().__init__(server, camera, screen, steps=STEPS, steady_frames=steady_frames)
        self.settings = settings
        self.out = out
        self.dot_timeout_s = dot_timeout_s
        self.calibration: Calibration | None = None
        self.results: list[VerificationResult] = []

    async def run(self) -> Calibration | None:
        self.step("start", "Calibrate the touch screen",
                  "The page goes full screen and shows a pattern, then dots to touch. Keep the "
                  "webcam still on top of the monitor. Touch each dot with your index finger and "
                  "hold still until the next one appears.",
                  buttons=[Button("start", "Start calibration", primary=True)])
        await self.button("start")
        while True:
            border, triangle = await self._border()
            references = await self._references(border)
            try:
                calibration = calibrate(triangle, references, self.screen, self.settings)
            except CalibrationError as exc:
                self.step("ref2", "The calibration failed", str(exc), error=True,
                          buttons=[Button("retry", "Start again", primary=True)])
                await self.button("retry")
                continue
            self.calibration = calibration
            self.results = await self._verify(TouchTracker(calibration, self.settings))
            errors = [r.error_mm for r in self.results if r.error_mm is not None]
            median = statistics.median(errors) if errors else math.nan
            failed = len(self.results) - len(errors)
            self.display.show(dot_screen(self.screen, None))
            self.step("save", f"Verification: median error {median:.1f} mm",
                      f"Five dots touched; {failed} not found. Save this calibration to "
                      f"{self.out}, or calibrate again.",
                      results=[r.to_json() for r in self.results],
                      buttons=[Button("retry", "Calibrate again"),
                               Button("save", "Save calibration", primary=True)])
            if await self.button("retry", "save") == "save":
                save_calibration(calibration, self.out)
                self.step("save", "Calibration saved", f"Saved to {self.out}. You can close "
                          "this page.", results=[r.to_json() for r in self.results])
                return calibration

    async def _border(self) -> tuple[Border, np.ndarray]:
        border, _, capture = await self.capture_border("Keep the camera still.")
        return border, capture

    def _finger(self, border: Border) -> Observe:
        return fingertip(border.v_px, self.settings)

    async def _references(self, border: Border) -> list[ReferenceCapture]:
        captures: list[ReferenceCapture] = []
        for k, point in enumerate(reference_points(self.screen)):
            name = f"ref{k + 1}"
            await self._dot(name, point, f"Reference {k + 1} of 2")
            rested = None
            while rested is None:
                rested = await self.rest_on_dot(self._finger(border),
                                                on_wait=self.waiting(name))
            frame, _ = rested
            captures.append(ReferenceCapture(frame.image, point.x_px, point.y_px))
        return captures

    async def _verify(self, tracker: TouchTracker) -> list[VerificationResult]:
        return await verify_dots(self, tracker, timeout_s=self.dot_timeout_s)

    async def _dot(self, name: str, point: ScreenPoint, title: str) -> None:
        self.step(name, title, "Touch the red dot and hold still.", panel=False,
                  hint=f"{title}: touch the red dot")
        await self.show(dot_screen(self.screen, point), point)


def fingertip(border_v_px: float, settings: TrackerSettings) -> Observe:
    """The paper's fingertip below the border (camera pixels): what a resting finger is."""
    def observe(frame: CapturedFrame) -> tuple[float, float] | None:
        finger = find_finger(frame.image, border_v_px, settings)
        if finger is None or finger.length_px <= 0:
            return None
        return finger.tip_u_px, finger.tip_v_px
    return observe


async def verify_dots(flow: GuidedFlow, tracker: AnyTracker, *, timeout_s: float,
                      displayed: bool = False) -> list[VerificationResult]:
    """Five dots, each touched; where `tracker` puts the resting finger vs. the dot (mm).

    With `displayed` the tracker is told what the screen shows (the dot screen), as the best
    tracker is in a call; the paper's method does not use it."""
    results = []
    screen = flow.screen
    mm_x, mm_y = screen.mm_per_px_x, screen.mm_per_px_y
    tolerance_px = 3.0 / min(mm_x, mm_y)  # the tip wobbles by a few camera pixels

    def observe(frame: CapturedFrame) -> tuple[float, float] | None:
        touch = tracker.process(frame.image, frame.t_ms,
                                flow.display.image if displayed else None)
        return None if touch is None else (touch.x_px, touch.y_px)

    for k, point in enumerate(verification_points(screen)):
        name, title = f"verify{k + 1}", f"Verification dot {k + 1} of 5"
        flow.step(name, title, "Touch the red dot and hold still.", panel=False,
                  hint=f"{title}: touch the red dot")
        await flow.show(dot_screen(screen, point), point)
        rested = await flow.rest_on_dot(observe, tolerance_px=tolerance_px, space="screen",
                                        timeout_s=timeout_s, on_wait=flow.waiting(name))
        found = None if rested is None else rested[1]
        results.append(VerificationResult(
            point.x_px * mm_x, point.y_px * mm_y,
            None if found is None else found[0] * mm_x,
            None if found is None else found[1] * mm_y))
        _log.info("verification dot %d: error %s mm", k + 1, results[-1].error_mm)
    return results


async def _serve(config: Config, camera: FrameSource, out: Path,
                 ready: Callable[[str], None] | None = None, *,
                 method: str | None = None) -> Calibration | BestCalibration | None:
    from hapticchat.apps.calibrate_best_live import BestLiveCalibration

    flow: LiveCalibration | BestLiveCalibration
    server = UIServer(config.ui, on_control=lambda e: flow.on_control(e), page="calibrate.html",
                      jpeg_quality=95)
    settings = tracker_settings(config, method=method)
    if settings.method == "best":
        flow = BestLiveCalibration(server, camera, config.screen, settings, out=out)
    else:
        flow = LiveCalibration(server, camera, config.screen, settings, out=out)
    listener = shown_listener(camera)
    if listener is not None:
        flow.display.listeners.append(listener)
    url = await server.start()
    print(f"calibration at {url}: open it on the monitor the camera watches, full screen",
          file=sys.stderr)
    if ready is not None:
        ready(url)
    try:
        return await flow.run()
    finally:
        await server.stop()
        camera.close()


def run_calibrate_live(config: Config, *, camera: str, out: Path,
                       method: str | None = None) -> int:
    if tracker_settings(config, method=method).method == "best":
        check_best_out(out)  # before the user touches a single dot
    source = open_touch_camera(config, camera)
    calibration = asyncio.run(_serve(config, source, out, method=method))
    return 0 if calibration is not None else 1
