"""`SyntheticTouchCamera`: the renderer as a `FrameSource`, playing a scripted finger.

The demo uses it as the touch camera when no webcam is attached, and tests drive the live tracker
with it. A script is a sequence of `Finger | None` (None = no finger in view), one per frame;
`tap_script` and `stroke_script` build the usual ones (approach while hovering, touch, slide,
lift). `set_finger` overrides the script live (e.g. from the UI's mouse), `set_displayed` changes
what the screen shows (e.g. the remote video). Frame times are index·interval_ms: deterministic.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np

from hapticchat.sim.renderer import Render, Renderer
from hapticchat.sim.scene import Finger, SceneSpec
from hapticchat.sources import CapturedFrame

__all__ = ["SyntheticTouchCamera", "stroke_script", "tap_script"]

Displayed = np.ndarray | Callable[[int], np.ndarray]


class SyntheticTouchCamera:
    """A `FrameSource` of rendered touch-camera frames; `last` holds the last frame's truth."""

    def __init__(self, scene: SceneSpec, script: Sequence[Finger | None], displayed: Displayed,
                 *, seed: int = 0, interval_ms: float = 1000.0 / 30.0, loop: bool = False,
                 renderer: Renderer | None = None, motion_blur: bool = False,
                 shutter: float = 0.5) -> None:
        self.renderer = renderer or Renderer(scene)
        self._script = list(script)
        self._displayed = displayed
        self._rng = np.random.default_rng(seed)
        self._interval_ms = interval_ms
        self._loop = loop
        self._index = 0
        self._override: tuple[bool, Finger | None] = (False, None)
        # Motion blur: the tip's image motion since the last frame times the shutter's share
        # of the frame interval, streaked along that motion.
        self._motion_blur = motion_blur
        self._shutter = shutter
        self._last_tip: tuple[float, float] | None = None
        self.last: Render | None = None

    def set_finger(self, finger: Finger | None) -> None:
        """From now on render `finger` (None: no finger) instead of the script."""
        self._override = (True, finger)

    def follow_script(self) -> None:
        self._override = (False, None)

    def set_displayed(self, displayed: Displayed) -> None:
        self._displayed = displayed

    def read(self) -> CapturedFrame | None:
        i = self._index
        if self._override[0]:
            finger = self._override[1]
        elif self._script and (i < len(self._script) or self._loop):
            finger = self._script[i % len(self._script)]
        elif not self._script and self._loop:
            finger = None
        else:
            return None
        shown = self._displayed(i) if callable(self._displayed) else self._displayed
        blur_px: float | None = None
        angle: float | None = None
        tip = None
        if finger is not None:
            tip = self.renderer.scene.camera.project_point(finger.x_mm, finger.y_mm,
                                                           finger.hover_mm)
        if self._motion_blur and tip is not None and self._last_tip is not None:
            du, dv = tip[0] - self._last_tip[0], tip[1] - self._last_tip[1]
            blur_px = math.hypot(du, dv) * self._shutter
            angle = math.degrees(math.atan2(dv, du))
        self._last_tip = tip
        self.last = self.renderer.render(shown, finger, self._rng, motion_blur_px=blur_px,
                                         motion_angle_deg=angle)
        self._index += 1
        return CapturedFrame(self.last.image, i * self._interval_ms, i)

    def close(self) -> None:
        self._script.clear()


def tap_script(finger: Finger, *, approach_frames: int = 8, hold_frames: int = 15,
               lift_frames: int = 6, start_hover_mm: float = 25.0, empty_frames: int = 3,
               ) -> list[Finger | None]:
    """Empty, descend from `start_hover_mm` onto the point, hold, lift off, empty."""
    steps: list[Finger | None] = [None] * empty_frames
    for k in range(approach_frames):
        h = start_hover_mm * (1 - (k + 1) / (approach_frames + 1))
        steps.append(dataclasses.replace(finger, hover_mm=max(h, 0.5)))
    steps += [dataclasses.replace(finger, hover_mm=0.0)] * hold_frames
    for k in range(lift_frames):
        steps.append(dataclasses.replace(finger, hover_mm=start_hover_mm * (k + 1) / lift_frames))
    steps += [None] * empty_frames
    return steps


def stroke_script(finger: Finger, to_mm: tuple[float, float], *, frames: int = 30,
                  approach_frames: int = 6, start_hover_mm: float = 20.0) -> list[Finger | None]:
    """Touch down at `finger`'s point, slide to `to_mm` (eased), lift."""
    steps: list[Finger | None] = [None] * 2
    for k in range(approach_frames):
        h = start_hover_mm * (1 - (k + 1) / (approach_frames + 1))
        steps.append(dataclasses.replace(finger, hover_mm=max(h, 0.5)))
    for k in range(frames):
        s = 0.5 - 0.5 * math.cos(math.pi * k / max(frames - 1, 1))
        x = finger.x_mm + (to_mm[0] - finger.x_mm) * s
        y = finger.y_mm + (to_mm[1] - finger.y_mm) * s
        steps.append(dataclasses.replace(finger, x_mm=x, y_mm=y, hover_mm=0.0))
    end = dataclasses.replace(finger, x_mm=to_mm[0], y_mm=to_mm[1])
    for k in range(approach_frames):
        steps.append(dataclasses.replace(end, hover_mm=start_hover_mm * (k + 1) /
                                         approach_frames))
    return [*steps, None, None]
