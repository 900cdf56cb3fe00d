"""Frame sources: video files through cv2, image clips, and clear errors."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from hapticchat.errors import CameraError
from hapticchat.sources import CaptureSource, ImageClipSource


def test_video_file_frames_come_back_in_order(tmp_path: Path) -> None:
    path = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (64, 48))
    for i in range(5):
        writer.write(np.full((48, 64, 3), i * 50, np.uint8))
    writer.release()
    source = CaptureSource(str(path))
    frames = []
    while (frame := source.read()) is not None:
        frames.append(frame)
    source.close()
    assert [f.index for f in frames] == [0, 1, 2, 3, 4]
    assert [round(float(f.image.mean()) / 50) for f in frames] == [0, 1, 2, 3, 4]


def test_missing_file_is_a_camera_error(tmp_path: Path) -> None:
    with pytest.raises(CameraError, match="cannot be opened"):
        CaptureSource(str(tmp_path / "absent.avi"))


def test_image_clip_loops_with_fixed_interval() -> None:
    images = [np.full((4, 4, 3), v, np.uint8) for v in (1, 2)]
    source = ImageClipSource(images, interval_ms=40.0, loop=True)
    frames = [source.read() for _ in range(5)]
    assert [int(f.image[0, 0, 0]) for f in frames if f] == [1, 2, 1, 2, 1]
    assert [f.t_ms for f in frames if f] == [0.0, 40.0, 80.0, 120.0, 160.0]
    once = ImageClipSource(images)
    assert once.read() and once.read() and once.read() is None
