"""Media for the apps: the committed demo clip and a chat-camera source from a CLI argument.

`demo_clip()` loads `assets/demo/astronaut-sway/` (made by `tools/make_demo_clip.py`) into a
looping `ImageClipSource`; `chat_source(spec)` turns `--chat-camera` (a device index, a video
file, a folder of frames, or `demo`) into a `FrameSource`.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from hapticchat.errors import CameraError
from hapticchat.paths import asset_path
from hapticchat.sources import CaptureSource, FrameSource, ImageClipSource

__all__ = ["DEMO_CLIP", "chat_source", "demo_clip", "load_frames"]

DEMO_CLIP = asset_path("demo", "astronaut-sway")


def load_frames(folder: Path) -> list[np.ndarray]:
    """Every `*.jpg`/`*.png` in `folder`, in name order, as BGR images."""
    paths = sorted(p for p in folder.glob("*") if p.suffix.lower() in (".jpg", ".jpeg", ".png"))
    if not paths:
        raise CameraError(f"{folder}: no image frames (regenerate the demo clip with "
                          "`python tools/make_demo_clip.py`)")
    images = []
    for path in paths:
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise CameraError(f"{path}: not a readable image")
        images.append(image)
    return images


def demo_clip(fps: float = 30.0) -> ImageClipSource:
    """The astronaut clip, looped."""
    return ImageClipSource(load_frames(DEMO_CLIP), interval_ms=1000.0 / fps, loop=True)


def chat_source(spec: str, *, width_px: int, height_px: int, fps: int) -> FrameSource:
    """`demo`, a folder of frames, a video file or a camera index."""
    if spec == "demo":
        return demo_clip(fps)
    path = Path(spec).expanduser()
    if path.is_dir():
        return ImageClipSource(load_frames(path), interval_ms=1000.0 / fps, loop=True)
    return CaptureSource(spec, width_px=width_px, height_px=height_px, fps=fps)
