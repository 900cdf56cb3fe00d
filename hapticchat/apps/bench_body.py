"""`hapticchat bench body`: milliseconds of face detection plus layout per 640×480 frame.

The speed goal (≤ 15 ms per frame on one core at the default settings) lives here,
not in unit tests. OpenCV is held to one thread. The frames are a synthetic remote video: the
astronaut photograph from scikit-image (a test dependency) moving and growing across a wall, or
any video file given with `--video`. Three costs are measured over the same frames: the
full-frame search plus layout (a face being found, or nobody in view), a tracked frame through
`BodyRegions.process` (the steady state of a call: search around the face, track, layout), and
the layout with a hit test alone. Each is reported as median, 95th percentile and maximum.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from hapticchat.body import BodyRegions, build_layout
from hapticchat.body.synthetic import Pose, moving_photo_clip
from hapticchat.errors import BodyError, CameraError
from hapticchat.settings import BodySettings
from hapticchat.sources import CaptureSource

__all__ = ["BodyBenchResult", "Timing", "bench_body", "format_result"]

TARGET_MS = 15.0


@dataclass(frozen=True)
class Timing:
    median_ms: float
    p95_ms: float
    max_ms: float

    @classmethod
    def of(cls, samples_ms: list[float]) -> Timing:
        values = np.asarray(samples_ms, dtype=float)
        return cls(float(np.median(values)), float(np.percentile(values, 95)), float(values.max()))


@dataclass(frozen=True)
class BodyBenchResult:
    frames: int
    width_px: int
    height_px: int
    full_search: Timing
    tracked: Timing
    layout_and_hit: Timing
    faces_found: int


def _synthetic_frames(count: int) -> list[np.ndarray]:
    try:
        from skimage import data
    except ImportError as exc:
        raise BodyError("bench body needs scikit-image for its test photograph: "
                        "pip install -e '.[test]' (or pass --video FILE)") from exc
    photo = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)  # type: ignore[no-untyped-call]
    clip = moving_photo_clip(photo, start=Pose(0.9, 250, 270), end=Pose(1.15, 390, 250),
                             frames=count)
    return [f.image for f in clip]


def _video_frames(path: Path, count: int) -> list[np.ndarray]:
    if not path.is_file():
        raise CameraError(f"{path}: no such file")
    source = CaptureSource(str(path))
    frames: list[np.ndarray] = []
    try:
        while len(frames) < count and (frame := source.read()) is not None:
            frames.append(cv2.resize(frame.image, (640, 480), interpolation=cv2.INTER_AREA))
    finally:
        source.close()
    if not frames:
        raise CameraError(f"{path}: no frames could be decoded")
    return frames


def _time(run: Callable[[], object]) -> float:
    start = time.perf_counter()
    run()
    return (time.perf_counter() - start) * 1000.0


def bench_body(settings: BodySettings, *, frames: int = 90, video: Path | None = None,
               progress: Callable[[str], None] | None = None) -> BodyBenchResult:
    """Time the three costs over `frames` 640×480 frames with OpenCV on one thread."""
    images = _video_frames(video, frames) if video else _synthetic_frames(frames)
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        regions = BodyRegions(settings)
        full: list[float] = []
        for i, image in enumerate(images):
            t0 = time.perf_counter()
            for face in regions.detector.detect(image)[:1]:
                build_layout((face.x_px, face.y_px, face.w_px, face.h_px), 640, 480, settings)
            full.append((time.perf_counter() - t0) * 1000.0)
            if progress and (i + 1) % 30 == 0:
                progress(f"full-frame search: {i + 1}/{len(images)} frames")
        tracked: list[float] = []
        found = 0
        for i, image in enumerate(images):
            t0 = time.perf_counter()
            layout = regions.process(image, i * 1000.0 / 30.0)
            tracked.append((time.perf_counter() - t0) * 1000.0)
            found += layout is not None and not layout.held
        # The first tracked frame is the acquisition (a full search): count the steady state.
        tracked = tracked[1:] or tracked
        layout_times = [
            _time(lambda: build_layout((280.0, 60.0, 80.0, 80.0), 640, 480, settings).hit(0.5, 0.4))
            for _ in range(200)
        ]
    finally:
        cv2.setNumThreads(threads)
    return BodyBenchResult(len(images), 640, 480, Timing.of(full), Timing.of(tracked),
                           Timing.of(layout_times), found)


def format_result(result: BodyBenchResult, settings: BodySettings) -> str:
    def row(name: str, t: Timing) -> str:
        verdict = "meets" if t.median_ms <= TARGET_MS else "MISSES"
        return (f"  {name:<30} median {t.median_ms:6.2f} ms  p95 {t.p95_ms:6.2f} ms  "
                f"max {t.max_ms:6.2f} ms  ({verdict} the {TARGET_MS:.0f} ms target)")

    head = (f"body regions, {result.frames} frames of {result.width_px}x{result.height_px}, "
            f"1 OpenCV thread; detect_width_px {settings.detect_width_px}, scale_factor "
            f"{settings.scale_factor}, min_face_px {settings.min_face_px}, roi_search "
            f"{str(settings.roi_search).lower()}")
    lt = result.layout_and_hit
    return "\n".join([
        head,
        row("full-frame search + layout", result.full_search),
        row("tracked frame (process)", result.tracked),
        f"  {'layout + hit test alone':<30} median {lt.median_ms:6.3f} ms",
        f"  face tracked on {result.faces_found}/{result.frames} frames",
    ])


def run_bench_body(settings: BodySettings, *, frames: int, video: Path | None) -> int:
    result = bench_body(settings, frames=frames, video=video,
                        progress=lambda line: print(line, file=sys.stderr))
    print(format_result(result, settings))
    return 0
