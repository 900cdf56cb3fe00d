"""The machinery of the guided full-screen flows (`calibrate` live, `record`).

A flow shows screen images on the calibration page (`ScreenDisplay`: the page draws them over
the whole view, and listeners such as the synthetic touch camera learn what is displayed), reads
the touch camera off the event loop, streams a small preview of it with the detected border,
waits for the page's buttons, and waits for a finger to rest on a dot: first the finger must
leave the previous dot (a frame without it, or seen far from where it last rested), so the
previous touch is never reused; then the observation must be steady for N frames
(`Steadiness`). Frames taken before the page drew the new screen are discarded. The best
tracker's captures are shared by `calibrate` and `record`: the plain screens
(`capture_screens`) and the reference dots, each with the screen it showed
(`capture_references`).
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import math
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from hapticchat import clock
from hapticchat.apps.calibration_store import BEST_PATTERNS, ReferenceTouch, ScreenCapture
from hapticchat.errors import CalibrationError, CameraError
from hapticchat.settings import ScreenSettings
from hapticchat.sim.backgrounds import load_background
from hapticchat.sources import CapturedFrame, FrameSource
from hapticchat.touch.border import Border, detect_border
from hapticchat.ui.screens import ScreenPoint, Steadiness, dot_screen, triangle_pattern
from hapticchat.ui.server import ControlEvent, UIServer
from hapticchat.ui.view import ViewFrame

__all__ = ["PLAIN_SCREENS", "Button", "GuidedFlow", "Observe", "ScreenDisplay", "ShownListener"]

# The screens the best tracker calibrates on besides the triangle, in the order shown: the
# white-minus-black step is its border line, black its empty band, red, green and blue its
# screen model (the colours of `hapticchat.sim.backgrounds`, as the rendered touchsets).
PLAIN_SCREENS = BEST_PATTERNS[1:]

ShownListener = Callable[[np.ndarray, ScreenPoint | None], None]
Observe = Callable[[CapturedFrame], tuple[float, float] | None]


@dataclass(frozen=True)
class Button:
    name: str
    label: str
    primary: bool = False


class ScreenDisplay:
    """Puts screen images on the page; `listeners` hear what is shown (and which dot)."""

    def __init__(self, server: UIServer, screen: ScreenSettings) -> None:
        self.server = server
        self.screen = screen
        self.listeners: list[ShownListener] = []
        self.image: np.ndarray = np.zeros((screen.height_px, screen.width_px, 3), np.uint8)
        self.dot: ScreenPoint | None = None
        self._index = 0

    def show(self, image: np.ndarray, dot: ScreenPoint | None = None) -> int:
        self.image, self.dot = image, dot
        self._index += 1
        seq = self.server.frames.put(ViewFrame(image, clock.now_ms(), self._index))
        for listener in self.listeners:
            listener(image, dot)
        return seq


class GuidedFlow:
    """Steps, buttons, camera frames and the steady-finger wait shared by the flows."""

    settle_frames = 2
    preview_interval_ms = 250.0

    def __init__(self, server: UIServer, camera: FrameSource, screen: ScreenSettings, *,
                 steps: Sequence[str], steady_frames: int = 6) -> None:
        self.server = server
        self.camera = camera
        self.screen = screen
        self.display = ScreenDisplay(server, screen)
        self.steps = list(steps)
        self.steady_frames = steady_frames
        self.controls: asyncio.Queue[ControlEvent] = asyncio.Queue()
        self.border_v_px: float | None = None
        self._last_step: dict[str, Any] = {}
        self._preview_ms = -1e9
        self._rested: dict[str, tuple[float, float]] = {}

    # --- the page ---------------------------------------------------------------------------

    def on_control(self, event: ControlEvent) -> None:
        """The UI server's control sink."""
        if event.name == "sync":
            if self._last_step:
                self.server.publish("calib", self._last_step)
            return
        self.controls.put_nowait(event)

    def step(self, name: str, title: str, text: str, *, buttons: Iterable[Button] = (),
             panel: bool = True, show_preview: bool = False, hint: str = "",
             error: bool = False, results: Sequence[Mapping[str, Any]] | None = None) -> None:
        message = {
            "step": name, "index": self.steps.index(name), "count": len(self.steps),
            "title": title, "text": text, "panel": panel, "show_preview": show_preview,
            "hint": hint, "error": error, "results": None if results is None else list(results),
            "buttons": [{"name": b.name, "label": b.label, "primary": b.primary}
                        for b in buttons],
        }
        self._last_step = message
        self.server.publish("calib", message)

    async def button(self, *names: str) -> str:
        """Wait for one of the named buttons."""
        while True:
            event = await self.controls.get()
            if event.name in names:
                return event.name

    # --- the camera -------------------------------------------------------------------------

    async def frame(self) -> CapturedFrame:
        frame = await asyncio.to_thread(self.camera.read)
        if frame is None:
            raise CameraError("touch camera: the stream ended; check the camera and start again")
        self.preview(frame)
        return frame

    async def show(self, image: np.ndarray, dot: ScreenPoint | None = None) -> None:
        """Display a screen and return once the camera sees it (page drawn, frames settled)."""
        seq = self.display.show(image, dot)
        await self.server.wait_drawn(seq)
        for _ in range(self.settle_frames):
            await self.frame()

    def preview(self, frame: CapturedFrame, *, force: bool = False) -> None:
        now = clock.now_ms()
        if not force and now - self._preview_ms < self.preview_interval_ms:
            return
        self._preview_ms = now
        image = frame.image
        scale = 440.0 / image.shape[1]
        small = cv2.resize(image, (440, max(1, round(image.shape[0] * scale))),
                           interpolation=cv2.INTER_AREA)
        caption = "touch camera"
        if self.border_v_px is not None:
            row = round(self.border_v_px * scale)
            cv2.line(small, (0, row), (small.shape[1] - 1, row), (0, 230, 255), 1, cv2.LINE_AA)
            caption = f"touch camera · bottom border at row {self.border_v_px:.1f}"
        ok, jpeg = cv2.imencode(".jpg", small, [cv2.IMWRITE_JPEG_QUALITY, 75])
        if ok:
            self.server.publish("preview", {"jpeg": base64.b64encode(jpeg.tobytes()).decode(),
                                            "caption": caption})

    async def capture_border(self, hint: str, *, then: str = ""
                             ) -> tuple[Border, np.ndarray, np.ndarray]:
        """Show the triangle, find the bottom border, let the user confirm or retry.

        `then` is added to the confirmation card: what comes after Continue. Returns the
        border, the displayed pattern and the camera's capture of it.
        """
        while True:
            self.border_v_px = None
            self.step("triangle", "Capturing the screen's border", hint, panel=False)
            pattern = triangle_pattern(self.screen)
            await self.show(pattern)
            capture = (await self.frame()).image
            try:
                border = detect_border(capture)
            except CalibrationError as exc:
                self.display.show(dot_screen(self.screen, None))
                self.step("border", "The border was not found", str(exc), error=True,
                          show_preview=True, buttons=[Button("retry", "Try again", primary=True)])
                await self.button("retry")
                continue
            self.border_v_px = border.v_px
            self.display.show(dot_screen(self.screen, None))
            self.preview(await self.frame(), force=True)
            self.step("border", "Is the yellow line on the screen's bottom edge?",
                      f"The bottom border was found at camera row {border.v_px:.1f} (roll "
                      f"{border.roll_deg:.1f}°). If the line is off, move the camera and retry."
                      + (f" {then}" if then else ""),
                      show_preview=True, buttons=[Button("retry", "Retry"),
                                                  Button("continue", "Continue", primary=True)])
            if await self.button("retry", "continue") == "continue":
                return border, pattern, capture

    async def capture_screens(self, *, frames: int = 4) -> list[ScreenCapture]:
        """Show each plain screen full-screen (no card, no hint) and capture it, no finger.

        Each capture is the mean of `frames` frames: the black one is what every later frame's
        border band is compared with, so its sensor noise would add to every comparison."""
        captures = []
        for name in PLAIN_SCREENS:
            self.step("screens", f"Capturing the {name} screen", "", panel=False)
            shown = load_background(name, self.screen)
            await self.show(shown)
            images = [(await self.frame()).image for _ in range(frames)]
            mean = np.stack(images).astype(np.float32).mean(axis=0)
            captures.append(ScreenCapture(name, shown, np.round(mean).astype(np.uint8)))
        return captures

    async def capture_references(self, points: Sequence[ScreenPoint], observe: Observe, *,
                                 required: int, timeout_s: float) -> list[ReferenceTouch]:
        """A reference touch on each dot, with the screen shown during its capture.

        The first `required` dots wait for the finger as long as it takes (the paper's two);
        a later one is left out after `timeout_s` (a dot the camera cannot see or the user
        cannot reach: the best tracker fits its map to the others). Once the finger rests, the
        dot is taken away and the finger captured again on the plain black screen
        (`capture_without_dot`)."""
        touches = []
        for k, point in enumerate(points):
            name, title = f"ref{k + 1}", f"Reference {k + 1} of {len(points)}"
            self.step(name, title, "Touch the red dot and hold still.", panel=False,
                      hint=f"{title}: touch the red dot")
            shown = dot_screen(self.screen, point)
            await self.show(shown, point)
            rested = None
            while rested is None:
                rested = await self.rest_on_dot(
                    observe, timeout_s=None if k < required else timeout_s,
                    on_wait=self.waiting(name))
                if rested is None and k >= required:
                    break
            if rested is None:
                continue
            image = rested[0].image
            self.step(name, title, "Keep still…", panel=False, hint=f"{title}: keep still")
            plain = await self.capture_without_dot(observe, point, rested[1])
            if plain is not None:
                image, shown = plain
            touches.append(ReferenceTouch(point.x_px, point.y_px, image, shown))
        return touches

    async def capture_without_dot(self, observe: Observe, point: ScreenPoint,
                                  tip: tuple[float, float], *,
                                  background: np.ndarray | None = None, near_px: float = 12.0,
                                  ) -> tuple[np.ndarray, np.ndarray] | None:
        """The resting finger on the screen without its dot (black, or `background`):
        (capture, that screen).

        The dot's bright ring lights the fingertip and its mirror image in the glass, which
        moves where the tip is seen: on the synthetic camera, references captured on their dot
        screens put touches on plain content ~4 mm off (median) where the same references on
        black put them ~0.4 mm off; touches in use have no dot under them. The capture is
        the mean of N frames in a row whose tip is within `near_px` of where the finger rested
        (not the resting rule's 4 px: without the ring the tip's lowest row is darker and more
        ragged, so the observed tip shifts and wobbles by several pixels although the finger
        stays). None when the finger lifts or moves meanwhile (the caller keeps the capture
        with the dot)."""
        blank = dot_screen(self.screen, None, background=background)
        await self.show(blank, point)   # the same dot: the user keeps resting on it
        recent: deque[np.ndarray] = deque(maxlen=self.steady_frames)
        absent = 0
        for _ in range(4 * self.steady_frames):   # a few tremors' worth, then give up
            frame = await self.frame()
            seen = observe(frame)
            absent = absent + 1 if seen is None else 0
            if absent >= 2:
                return None   # lifted: the dot went away, so the user thought it was done
            if seen is None or math.dist(seen, tip) > near_px:
                recent.clear()
                continue
            recent.append(frame.image)
            if len(recent) == self.steady_frames:
                mean = np.stack(list(recent)).astype(np.float32).mean(axis=0)
                return np.round(mean).astype(np.uint8), blank
        return None

    def waiting(self, name: str) -> Callable[[str], None]:
        """An `on_wait` that shows the status as the step's hint (the card stays hidden)."""
        def say(status: str) -> None:
            title = self._last_step.get("title", "")
            self.step(name, title, status, panel=False, hint=f"{title}: {status.lower()}")
        return say

    async def rest_on_dot(self, observe: Observe, *, tolerance_px: float = 4.0,
                          space: str = "camera", timeout_s: float | None = None,
                          on_wait: Callable[[str], None] | None = None,
                          ) -> tuple[CapturedFrame, tuple[float, float]] | None:
        """Wait for a lift, then for N steady observations (within `tolerance_px`).

        The default suits fingertips in camera pixels: the paper's tip (the midpoint of the
        lowest finger row) wobbles by ±3 px between frames of a resting finger.

        Returns a capture and the median of the N observations (for a measurement). The capture
        is the mean of the N steady frames, which averages the sensor's noise away (the finger
        rests, so it hardly blurs), stamped with the last frame's time and index. None on timeout
        (the user could not reach the dot) or when the page's "skip" is pressed.
        """
        rule = Steadiness(frames=self.steady_frames, tolerance_px=tolerance_px)
        recent: deque[tuple[CapturedFrame, tuple[float, float] | None]] = deque(
            maxlen=self.steady_frames)
        absent, left = 0, False
        previous = self._rested.get(space)
        far_px = 10.0 * tolerance_px
        deadline = None if timeout_s is None else clock.now_ms() + timeout_s * 1000.0
        said = ""
        while deadline is None or clock.now_ms() < deadline:
            with contextlib.suppress(asyncio.QueueEmpty):
                if self.controls.get_nowait().name == "skip":
                    return None
            frame = await self.frame()
            point = observe(frame)
            rule.feed(point)
            recent.append((frame, point))
            # Left the previous dot: a frame without a finger since this dot appeared, or the
            # finger seen far from where it rested last time; nothing to leave before the
            # first rest. (Not "N frames in a row": a tracker's odd false detection on an empty
            # screen must not hold the flow up.)
            if point is None:
                absent += 1
            elif previous is not None and math.dist(point, previous) > far_px:
                left = True
            left = left or absent >= 1 or not self._rested
            if not left:
                status = "Lift your finger…"
            elif rule.steady:
                mean = np.stack([f.image for f, _ in recent]).astype(np.float32).mean(axis=0)
                capture = CapturedFrame(np.round(mean).astype(np.uint8), frame.t_ms,
                                        frame.index)
                self._rested[space] = rule.median
                return capture, rule.median
            else:
                status = "Hold still…" if point is not None else "Touch the dot and hold still"
            if on_wait is not None and status != said:
                said = status
                on_wait(status)
        return None
