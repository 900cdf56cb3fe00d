"""Open the touch camera the user named: a webcam index, a video file, or `synthetic`.

`synthetic` is the renderer's `SyntheticTouchCamera` (`hapticchat.sim.source`) driven by a
scripted user: it renders whatever the calibration page currently displays (it listens to the
flow's `ScreenDisplay`) and a finger that lifts when a new dot appears and then rests on it,
with a little tremor (a new screen for the same dot leaves the finger where it is). That makes
the live calibration and recording flows runnable, and testable, without a webcam.
"""

from __future__ import annotations

import sys
import threading
from typing import Any

import numpy as np

from hapticchat import clock
from hapticchat.settings import Config, ScreenSettings
from hapticchat.sources import CapturedFrame, CaptureSource, FrameSource, apply_camera_controls
from hapticchat.ui.screens import ScreenPoint

__all__ = ["DotFollowingCamera", "open_touch_camera", "shown_listener"]


class DotFollowingCamera:
    """The renderer's `SyntheticTouchCamera` with a finger that follows the displayed dot."""

    def __init__(self, screen: ScreenSettings, *, seed: int = 0, lift_frames: int = 6,
                 tremor_mm: float = 0.3, skin: str = "light-medium") -> None:
        from hapticchat.sim.scene import SceneSpec
        from hapticchat.sim.source import SyntheticTouchCamera

        self.screen = screen
        blank = np.zeros((screen.height_px, screen.width_px, 3), np.uint8)
        self.camera = SyntheticTouchCamera(SceneSpec.default_for(screen), [], blank,
                                           seed=seed, loop=True)
        self.lift_frames = lift_frames
        self.tremor_mm = tremor_mm
        self.skin = skin
        self._rng = np.random.default_rng(seed + 1)
        self._lock = threading.Lock()
        self._dot: ScreenPoint | None = None
        self._since = 0

    def shown(self, image: np.ndarray, dot: ScreenPoint | None) -> None:
        """The display changed (a `ScreenDisplay` listener)."""
        with self._lock:
            self.camera.set_displayed(image)
            if dot != self._dot:   # the same dot on a new screen: the finger stays
                self._dot, self._since = dot, 0

    def read(self) -> CapturedFrame | None:
        from hapticchat.sim.scene import Finger

        with self._lock:
            dot, since = self._dot, self._since
            self._since += 1
            finger = None
            if dot is not None and since >= self.lift_frames:
                dx, dy = self._rng.normal(0.0, self.tremor_mm, 2)
                finger = Finger(dot.x_px * self.screen.mm_per_px_x + dx,
                                dot.y_px * self.screen.mm_per_px_y + dy, skin=self.skin)
            self.camera.set_finger(finger)
            frame = self.camera.read()
        if frame is None:
            return None
        return CapturedFrame(frame.image, clock.now_ms(), frame.index)

    def close(self) -> None:
        self.camera.close()


def open_touch_camera(config: Config, camera: str) -> FrameSource:
    """`synthetic`, a device index (camera controls applied) or a video file/URL."""
    if camera == "synthetic":
        return DotFollowingCamera(config.screen)
    settings = config.touch_camera
    source = CaptureSource(camera, width_px=settings.width_px, height_px=settings.height_px,
                           fps=settings.fps)
    if camera.isdigit():
        refused = apply_camera_controls(source.capture, settings)
        if refused:
            print(f"{source.name}: the camera refused {', '.join(refused)}; set them by hand "
                  "(auto-focus, auto-exposure and auto white balance must be off)",
                  file=sys.stderr)
    return source


def shown_listener(source: Any) -> Any:
    """The source's `shown(image, dot)` if it renders the display (synthetic), else None."""
    return getattr(source, "shown", None)
