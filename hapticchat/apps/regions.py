"""`hapticchat regions`: body regions on a photo, a video file or a webcam, printed and drawn.

The edge around `hapticchat.body`: reads frames (an image file, or `CaptureSource` for video files
and cameras), runs one `BodyRegions` over them, prints the layout of every frame (one line of text,
or with `--json` one JSON object per line: `frame`, `t_ms`, `face`, `boxes`, `held`, and `hit`
for `--touch`), and saves the annotated result: an image file gets the last frame, a video file
(.avi, .mp4) every frame. Exit status 0 when some frame had a face, 1 when none had.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Generator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hapticchat.body import BodyLayout, BodyRegions, Hit, draw_overlay, layout_to_dict
from hapticchat.errors import BodyError, CameraError
from hapticchat.settings import Config
from hapticchat.sources import CaptureSource

__all__ = ["RegionsRequest", "run_regions"]

_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
_VIDEO_FOURCC = {".avi": "MJPG", ".mp4": "mp4v"}


@dataclass(frozen=True)
class RegionsRequest:
    """What to read (exactly one of image, video, camera), what to print and save."""

    image: Path | None = None
    video: Path | None = None
    camera: int | None = None
    out: Path | None = None
    as_json: bool = False
    frames: int | None = None
    touch: tuple[float, float] | None = None


def run_regions(request: RegionsRequest, config: Config,
                write: Callable[[str], None] = print) -> int:
    """Process every frame of the request's source; returns the exit status."""
    _check_out(request.out)
    regions = BodyRegions(config.body)
    writer: _VideoOut | None = None
    last: np.ndarray | None = None
    found = 0
    frames = _frames(request)
    try:
        for index, t_ms, image, fps in frames:
            layout = regions.process(image, t_ms)
            found += layout is not None
            hit = layout.hit(*request.touch) if layout and request.touch else None
            write(_line(request, index, t_ms, layout, hit))
            if request.out is not None:
                touched = hit.box_id if hit else None
                last = draw_overlay(image, layout, touched, point=request.touch)
                if request.out.suffix.lower() in _VIDEO_FOURCC:
                    writer = writer or _VideoOut(request.out, fps, last.shape[1], last.shape[0])
                    writer.write(last)
    except KeyboardInterrupt:
        if request.camera is None:
            raise
        # Ctrl-C ends a live camera run normally: the outputs are still written.
    finally:
        frames.close()
        if writer is not None:
            writer.close()
    if (request.out is not None and last is not None and writer is None
            and not cv2.imwrite(str(request.out), last)):
        raise BodyError(f"{request.out}: cannot write the annotated image")
    if found == 0:
        print(f"{_name(request)}: no face found (try a frontal face in good light, or a smaller "
              "body.min_face_px)", file=sys.stderr)
        return 1
    return 0


def _check_out(out: Path | None) -> None:
    if out is None:
        return
    if out.suffix.lower() not in (*_IMAGE_SUFFIXES, *_VIDEO_FOURCC):
        raise BodyError(f"--out {out}: unknown kind of file (expected .png, .jpg, .avi or .mp4)")
    if not out.parent.is_dir():
        raise BodyError(f"--out {out}: folder {out.parent} does not exist")


def _name(request: RegionsRequest) -> str:
    if request.image is not None:
        return str(request.image)
    return str(request.video) if request.video is not None else f"camera {request.camera}"


def _frames(request: RegionsRequest) -> Generator[tuple[int, float, np.ndarray, float]]:
    """(index, t_ms, BGR image, frames per second) for every frame of the source."""
    if request.image is not None:
        if not request.image.is_file():
            raise CameraError(f"{request.image}: no such file")
        image = cv2.imread(str(request.image), cv2.IMREAD_COLOR)
        if image is None:
            raise CameraError(f"{request.image}: cannot be read as an image (PNG, JPEG, ...)")
        yield 0, 0.0, image, 1.0
        return
    if request.video is not None and not request.video.is_file():
        raise CameraError(f"{request.video}: no such file")
    device: int | str | None = request.camera if request.video is None else str(request.video)
    assert device is not None
    source = CaptureSource(device)
    fps = source.capture.get(cv2.CAP_PROP_FPS) or 30.0
    fps = fps if 1.0 <= fps <= 240.0 else 30.0
    count = 0
    try:
        while request.frames is None or count < request.frames:
            frame = source.read()
            if frame is None:
                break
            # A file's own timestamps, so the hold time means video time, not processing time.
            t_ms = frame.index * 1000.0 / fps if request.video is not None else frame.t_ms
            yield frame.index, t_ms, frame.image, fps
            count += 1
    finally:
        source.close()
    if count == 0 and request.video is not None:
        raise CameraError(f"{request.video}: no frames could be decoded")


def _line(request: RegionsRequest, index: int, t_ms: float, layout: BodyLayout | None,
          hit: Hit | None) -> str:
    if request.as_json:
        data: dict[str, Any] = {"frame": index, "t_ms": round(t_ms, 3), **layout_to_dict(layout)}
        if request.touch is not None:
            data["hit"] = None if hit is None else {
                "id": hit.box_id, "u": round(hit.u_in_box, 4), "v": round(hit.v_in_box, 4)}
        return json.dumps(data, separators=(",", ":"))
    head = f"{_name(request)}" if request.image is not None else f"frame {index} ({t_ms:.0f} ms)"
    if layout is None:
        return f"{head}: no face"
    face = layout.face
    held = " (held)" if layout.held else ""
    text = (f"{head}: face x {face.x:.3f} y {face.y:.3f} w {face.w:.3f} h {face.h:.3f} "
            f"({face.h * layout.frame_height_px:.0f} px){held}, "
            f"{sum(b.visible for b in layout.boxes)}/{len(layout.boxes)} boxes in the frame")
    if request.touch is not None:
        where = "no box" if hit is None else (
            f"{hit.box.label} at u {hit.u_in_box:.2f} v {hit.v_in_box:.2f}")
        text += f"; touch ({request.touch[0]:.3f}, {request.touch[1]:.3f}): {where}"
    if request.image is not None:
        text += "".join(
            f"\n  {b.label:<24} x {b.x:.3f} y {b.y:.3f} w {b.w:.3f} h {b.h:.3f}"
            + ("" if b.visible else f"  ({b.inside_fraction:.0%} in the frame)")
            for b in layout.boxes)
    return text


class _VideoOut:
    def __init__(self, path: Path, fps: float, width_px: int, height_px: int) -> None:
        fourcc = cv2.VideoWriter.fourcc(*_VIDEO_FOURCC[path.suffix.lower()])
        self._writer = cv2.VideoWriter(str(path), fourcc, fps, (width_px, height_px))
        if not self._writer.isOpened():
            raise BodyError(f"--out {path}: cannot write a video there")

    def write(self, image: np.ndarray) -> None:
        self._writer.write(image)

    def close(self) -> None:
        self._writer.release()
