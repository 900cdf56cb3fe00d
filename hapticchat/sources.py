"""Frame sources: one small interface for cameras, video files and image clips.

Algorithms take images; the edges that produce them (the live tracker, the call's video track,
`hapticchat regions --camera`) read them from a `FrameSource`. `CaptureSource` wraps
`cv2.VideoCapture` for webcams and video files and applies the camera controls the tracker needs;
`ImageClipSource` replays images from memory (tests, stills). The synthetic renderer
(`hapticchat.sim`) provides its own source with the same interface.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np

from hapticchat import clock
from hapticchat.errors import CameraError
from hapticchat.settings import TouchCameraSettings

__all__ = [
    "CaptureSource",
    "CapturedFrame",
    "FrameSource",
    "ImageClipSource",
    "apply_camera_controls",
]


@dataclass(frozen=True)
class CapturedFrame:
    """One BGR image with the time it was taken and its index in the stream."""

    image: np.ndarray
    t_ms: float
    index: int


class FrameSource(Protocol):
    def read(self) -> CapturedFrame | None:
        """The next frame, or None at the end of the stream."""
        ...

    def close(self) -> None: ...


class CaptureSource:
    """A webcam (device index) or a video file/URL through `cv2.VideoCapture`."""

    def __init__(self, device: int | str, *, width_px: int | None = None,
                 height_px: int | None = None, fps: int | None = None) -> None:
        target: int | str = int(device) if isinstance(device, str) and device.isdigit() else device
        self.name = f"camera {target}" if isinstance(target, int) else str(target)
        self._capture = cv2.VideoCapture(target)
        if not self._capture.isOpened():
            hint = ("check that the webcam is plugged in and not used by another program"
                    if isinstance(target, int) else "check the path or URL")
            raise CameraError(f"{self.name}: cannot be opened ({hint})")
        if width_px:
            self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, width_px)
        if height_px:
            self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, height_px)
        if fps:
            self._capture.set(cv2.CAP_PROP_FPS, fps)
        self._index = 0

    @property
    def capture(self) -> cv2.VideoCapture:
        return self._capture

    def read(self) -> CapturedFrame | None:
        ok, image = self._capture.read()
        if not ok or image is None:
            return None
        frame = CapturedFrame(image, clock.now_ms(), self._index)
        self._index += 1
        return frame

    def close(self) -> None:
        self._capture.release()


# The manual controls the paper fixes: (settings field, OpenCV property).
_CONTROLS: tuple[tuple[str, int], ...] = (
    ("focus", cv2.CAP_PROP_FOCUS),
    ("brightness", cv2.CAP_PROP_BRIGHTNESS),
    ("contrast", cv2.CAP_PROP_CONTRAST),
    ("saturation", cv2.CAP_PROP_SATURATION),
    ("exposure", cv2.CAP_PROP_EXPOSURE),
    ("white_balance_k", cv2.CAP_PROP_WB_TEMPERATURE),
)


def apply_camera_controls(capture: cv2.VideoCapture, settings: TouchCameraSettings) -> list[str]:
    """Set the configured controls; returns the names the backend refused."""
    refused: list[str] = []

    def put(name: str, prop: int, value: float) -> None:
        if not capture.set(prop, value):
            refused.append(name)

    put("auto_focus", cv2.CAP_PROP_AUTOFOCUS, 1.0 if settings.auto_focus else 0.0)
    # V4L2 takes 3 for aperture-priority auto and 1 for manual exposure.
    put("auto_exposure", cv2.CAP_PROP_AUTO_EXPOSURE, 3.0 if settings.auto_exposure else 1.0)
    put("auto_white_balance", cv2.CAP_PROP_AUTO_WB, 1.0 if settings.auto_white_balance else 0.0)
    for name, prop in _CONTROLS:
        value = getattr(settings, name)
        if value is not None:
            put(name, prop, float(value))
    return refused


class ImageClipSource:
    """Replays images held in memory at a fixed frame interval, optionally looping."""

    def __init__(self, images: Sequence[np.ndarray] | Iterable[np.ndarray], *,
                 interval_ms: float = 1000.0 / 30.0, loop: bool = False) -> None:
        self._images = list(images)
        if not self._images:
            raise CameraError("image clip: no images given")
        self._interval_ms = interval_ms
        self._loop = loop
        self._index = 0

    def read(self) -> CapturedFrame | None:
        if self._index >= len(self._images) and not self._loop:
            return None
        image = self._images[self._index % len(self._images)]
        frame = CapturedFrame(image, self._index * self._interval_ms, self._index)
        self._index += 1
        return frame

    def close(self) -> None:
        self._images.clear()
