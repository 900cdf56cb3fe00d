"""`hapticchat calibrate --camera N|synthetic` with method best: the improved tracker's flow.

Full screen -> the triangle pattern (its border seeds the best tracker's border line and the
resting-finger test) -> the border check -> white, black, red, green and blue full-screen with
no finger (the border line, the empty band, the screen model) -> nine reference dots: the
paper's two, then seven spread over the camera's view (a dot not reached within a while is left
out; the homography needs 4) -> the captures are written beside `--out` and the calibration is
fitted from them exactly as loading will refit it -> verification: the five dots of the paper's
flow, tracked by the `BestTracker` told what the screen shows (the dot screen, as a call tells
it the remote video) -> Save moves the calibration folder into place.
"""

from __future__ import annotations

import asyncio
import math
import statistics
from pathlib import Path

from hapticchat.apps.calibrate_live import VerificationResult, fingertip, verify_dots
from hapticchat.apps.calibration_store import BestCaptures, ScreenCapture, StagedCalibration
from hapticchat.apps.guided import Button, GuidedFlow
from hapticchat.errors import CalibrationError
from hapticchat.settings import ScreenSettings, TrackerSettings
from hapticchat.sources import FrameSource
from hapticchat.touch.best.calibration import BestCalibration
from hapticchat.touch.best.tracker import BestTracker
from hapticchat.ui.screens import best_reference_points, dot_screen
from hapticchat.ui.server import UIServer

__all__ = ["BestLiveCalibration"]

REFERENCES = 9


class BestLiveCalibration(GuidedFlow):
    """The flow; `run()` returns the saved calibration, or None if the user quit."""

    def __init__(self, server: UIServer, camera: FrameSource, screen: ScreenSettings,
                 settings: TrackerSettings, *, out: Path, steady_frames: int = 6,
                 dot_timeout_s: float = 60.0, reference_timeout_s: float = 20.0) -> None:
        self.points = best_reference_points(screen)
        steps = ["start", "triangle", "border", "screens",
                 *[f"ref{k + 1}" for k in range(len(self.points))],
                 *[f"verify{k + 1}" for k in range(5)], "save"]
        super().__init__(server, camera, screen, steps=steps, steady_frames=steady_frames)
        self.settings = settings
        self.out = out
        self.dot_timeout_s = dot_timeout_s
        self.reference_timeout_s = reference_timeout_s
        self.calibration: BestCalibration | None = None
        self.results: list[VerificationResult] = []
        self.references_captured = 0

    async def run(self) -> BestCalibration | None:
        self.step("start", "Calibrate the touch screen",
                  "The page goes full screen and shows a pattern, then plain white, black, red, "
                  "green and blue screens (keep your hands away from the screen), then "
                  f"{len(self.points)} dots to touch and five to check. Keep the webcam still "
                  "on top of the monitor. Touch each dot with your index finger and hold still "
                  "until the next one appears.",
                  buttons=[Button("start", "Start calibration", primary=True)])
        await self.button("start")
        while True:
            staged = await self._calibrate()
            if staged is None:
                continue
            try:
                if await self._verify_and_save(staged):
                    return staged.calibration
            finally:
                if not staged.committed:   # "Calibrate again", or the flow was stopped
                    staged.discard()

    async def _calibrate(self) -> StagedCalibration | None:
        """Capture everything, write it beside `out` and fit it; None after a failed fit."""
        border, pattern, triangle = await self.capture_border(
            "Keep the camera still.",
            then="Next the screen turns white, black, red, green and blue: keep your hands "
                 "away until the first dot appears.")
        screens = await self.capture_screens()
        references = await self.capture_references(
            self.points, fingertip(border.v_px, self.settings), required=2,
            timeout_s=self.reference_timeout_s)
        self.references_captured = len(references)
        captures = BestCaptures(self.screen, (ScreenCapture("triangle", pattern, triangle),
                                              *screens), tuple(references))
        self.display.show(dot_screen(self.screen, None))
        last = f"ref{len(self.points)}"
        self.step(last, "Fitting the calibration", f"{len(references)} of {len(self.points)} "
                  "reference touches captured.")
        try:
            # Off the event loop: the fit reads the captures back and takes a second or two.
            return await asyncio.to_thread(StagedCalibration, self.out, captures)
        except CalibrationError as exc:
            self.step(last, "The calibration failed", str(exc), error=True,
                      buttons=[Button("retry", "Start again", primary=True)])
            await self.button("retry")
            return None

    async def _verify_and_save(self, staged: StagedCalibration) -> bool:
        calibration = staged.calibration
        self.calibration = calibration
        self.results = await verify_dots(self, BestTracker(calibration),
                                         timeout_s=self.dot_timeout_s, displayed=True)
        errors = [r.error_mm for r in self.results if r.error_mm is not None]
        median = statistics.median(errors) if errors else math.nan
        failed = len(self.results) - len(errors)
        results = [r.to_json() for r in self.results]
        self.display.show(dot_screen(self.screen, None))
        self.step("save", f"Verification: median error {median:.1f} mm",
                  f"Five dots touched; {failed} not found. {calibration.references_used} of "
                  f"{self.references_captured} references fit the map. Save this calibration "
                  f"to the folder {self.out}, or calibrate again.", results=results,
                  buttons=[Button("retry", "Calibrate again"),
                           Button("save", "Save calibration", primary=True)])
        if await self.button("retry", "save") != "save":
            return False
        await asyncio.to_thread(staged.commit, results)
        self.step("save", "Calibration saved", f"Saved to the folder {self.out}. You can close "
                  "this page.", results=results)
        return True

