"""The touch tracker's commands: `calibrate`, `track`, `bench accuracy`, `bench speed`.

This is the I/O edge of `hapticchat.touch`: it reads touchsets, cameras and video files, saves
and opens calibrations (`hapticchat.apps.calibration_store`: the paper's YAML file, the best
tracker's folder), prints one JSON line per touch, and prints Table 1. Errors a user can cause
(no such file, a camera that will not open, a calibration that does not fit) surface as one-line
`HapticChatError`s.
"""

from __future__ import annotations

import dataclasses
import json
import statistics
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hapticchat.apps.calibration_store import (
    StagedCalibration,
    captures_from_touchset,
    describe_best,
    load_calibration,
    load_tracker,
    save_calibration,
)
from hapticchat.bench.accuracy import (
    DisplayedImages,
    calibrate_from_touchset,
    evaluate,
    format_table,
    plot_boxplots,
    report_to_json,
)
from hapticchat.errors import HapticChatError
from hapticchat.settings import Config, TrackerSettings
from hapticchat.sim.touchset import read_touchset
from hapticchat.sources import CaptureSource, apply_camera_controls
from hapticchat.touch.tracker import Touch

__all__ = [
    "bench_accuracy",
    "bench_speed",
    "calibrate_touchset",
    "load_calibration",
    "save_calibration",
    "track",
    "tracker_settings",
]


def tracker_settings(config: Config, *, method: str | None = None, continuity: bool = True,
                     shape: bool = True) -> TrackerSettings:
    """The configured tracker settings with the command line's switches applied."""
    settings = config.tracker
    changes: dict[str, Any] = {}
    if method is not None:
        changes["method"] = method
    if not continuity:
        changes["continuity_filter"] = False
    if not shape:
        changes["shape_filter"] = False
    return dataclasses.replace(settings, **changes)


def calibrate_touchset(config: Config, directory: Path, out: Path, *,
                       method: str | None = None) -> str:
    """Calibrate from a touchset's captures and save the calibration; a summary line.

    Method best saves a calibration folder of the touchset's calibration captures (its test
    frames left out); method paper the YAML file."""
    settings = tracker_settings(config, method=method)
    touchset = read_touchset(directory)
    if settings.method == "best":
        staged = StagedCalibration(out, captures_from_touchset(touchset))
        staged.commit()
        return describe_best(out, staged.calibration, len(touchset.references))
    calibration = calibrate_from_touchset(touchset, settings)
    save_calibration(calibration, out)
    r1, r2 = calibration.references[:2]
    return (f"{out}: border row {calibration.border_v_px:.1f} px, roll {calibration.roll_deg:.1f}°,"
            f" references l = {r1.length_px:.0f} / {r2.length_px:.0f} px, "
            f"d = {calibration.d_mm:.1f} mm, K = {calibration.k_px_mm:.0f} px·mm, "
            f"midline u = {calibration.midline_u_px:.1f} px, EA₁ = {calibration.ea1_px:.0f}")


def _touch_json(touch: Touch, frame: int | str) -> str:
    obs = touch.observation
    return json.dumps({
        "frame": frame, "t_ms": round(touch.t_ms, 3),
        "x_mm": round(touch.x_mm, 2), "y_mm": round(touch.y_mm, 2),
        "x_px": round(touch.x_px, 1), "y_px": round(touch.y_px, 1),
        "tip_u_px": obs.tip_u_px, "tip_v_px": obs.tip_v_px, "length_px": round(obs.length_px, 2),
        "left_u_px": obs.left_u_px, "right_u_px": obs.right_u_px,
        "confidence": round(touch.confidence, 3),
    })


Frames = Iterator[tuple[Any, np.ndarray, float, np.ndarray | None]]


def _touchset_frames(directory: Path, static: np.ndarray | None) -> Frames:
    """(name, image, t_ms, displayed): what the screen showed is `static` when given, else
    what the touchset names for the frame (`Touchset.displayed_name`), as the benches use."""
    touchset = read_touchset(directory)
    shown = DisplayedImages(touchset)
    for i, entry in enumerate(touchset.frames):
        displayed = static if static is not None else shown.get(entry)
        yield entry.image, touchset.load_image(entry.image), i * 1000.0 / 30.0, displayed


def _capture_frames(source: CaptureSource, static: np.ndarray | None) -> Frames:
    while (frame := source.read()) is not None:
        yield frame.index, frame.image, frame.t_ms, static


def _read_displayed(path: Path) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR) if path.is_file() else None
    if image is None:
        raise HapticChatError(f"{path}: cannot read the displayed image (give a PNG or JPEG "
                              "of what the screen shows)")
    return image


def track(config: Config, *, calib: Path, camera: int | None = None, video: Path | None = None,
          touchset: Path | None = None, displayed: Path | None = None) -> int:
    """Print one JSON line per located touch from a webcam, a video file or a touchset.

    The calibration decides the method (a folder: best, a YAML file: paper); a line on stderr
    says so when that is not `tracker.method`. `displayed` is a still image of what the screen
    shows, for the best tracker's silhouette path (without it, and outside a touchset that
    names its screens, the best tracker finds fingers by colour)."""
    loaded = load_tracker(calib, config.tracker)
    note = loaded.note(config.tracker.method)
    if note is not None:
        print(note, file=sys.stderr)
    tracker = loaded.tracker
    static = None if displayed is None else _read_displayed(displayed)
    source: CaptureSource | None = None
    frames: Frames
    if touchset is not None:
        frames = _touchset_frames(touchset, static)
    else:
        if video is not None and not video.is_file():
            raise HapticChatError(f"{video}: no such video file")
        cam = config.touch_camera
        source = CaptureSource(camera if camera is not None else str(video),
                               width_px=cam.width_px, height_px=cam.height_px, fps=cam.fps)
        if camera is not None:
            refused = apply_camera_controls(source.capture, cam)
            if refused:
                print(f"camera {camera}: could not set {', '.join(refused)} (the backend "
                      "refused; set them with the camera's own tool, e.g. v4l2-ctl)",
                      file=sys.stderr)
        frames = _capture_frames(source, static)
    try:
        for name, image, t_ms, shown in frames:
            touch = tracker.process(image, t_ms, shown)
            if touch is not None:
                print(_touch_json(touch, name), flush=True)
    finally:
        if source is not None:
            source.close()
    return 0


def bench_accuracy(config: Config, directory: Path, *, method: str | None, continuity: bool,
                   shape: bool, json_out: Path | None, plot_out: Path | None) -> int:
    """Print Table 1 for a touchset; optionally write the JSON document and the boxplots."""
    settings = tracker_settings(config, method=method, continuity=continuity, shape=shape)
    report = evaluate(directory, settings)
    print(format_table(report))
    if json_out is not None:
        json_out.write_text(json.dumps(report_to_json(report), indent=1) + "\n",
                            encoding="utf-8")
    if plot_out is not None:
        plot_boxplots(report, plot_out)
    return 0


def bench_speed(config: Config, directory: Path, *, method: str | None, repeat: int) -> int:
    """Time the locate step on every frame of a touchset `repeat` times, one core."""
    cv2.setNumThreads(1)
    settings = tracker_settings(config, method=method)
    touchset = read_touchset(directory)
    from hapticchat.touch.best.setup import tracker_from_touchset

    tracker, _ = tracker_from_touchset(touchset, settings)
    shown = DisplayedImages(touchset)
    kinds = [("touch" if e.touch is not None else "hover" if e.hover_mm is not None else "empty",
              touchset.load_image(e.image), shown.get(e)) for e in touchset.frames]
    if not kinds:
        raise HapticChatError(f"{directory}: the touchset has no frames to time")
    times: dict[str, list[float]] = {"touch": [], "hover": [], "empty": []}
    for _ in range(repeat):
        for kind, image, displayed in kinds:
            start = time.perf_counter()
            tracker.process(image, 0.0, displayed)
            times[kind].append((time.perf_counter() - start) * 1000.0)
    size = f"{kinds[0][1].shape[1]}×{kinds[0][1].shape[0]}"
    print(f"locate step, {size}, one core, {repeat}× {len(kinds)} frames:")
    every = times["touch"] + times["hover"] + times["empty"]
    for label, values in (("all frames", every), ("touch frames", times["touch"]),
                          ("hover frames", times["hover"]), ("empty frames", times["empty"])):
        if values:
            print(f"  {label:<13} median {statistics.median(values):.3f} ms  "
                  f"p95 {float(np.percentile(values, 95)):.3f} ms  "
                  f"max {max(values):.3f} ms  (n={len(values)})")
    return 0
