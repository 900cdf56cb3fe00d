"""`hapticchat bench accuracy`: the paper's Table 1 on a touchset.

Calibrates the tracker from the touchset's triangle capture and its first two references, locates
every frame (timing the locate step alone), scores the answers with `hapticchat.bench.scoring`,
and renders the table, the JSON report (`--json`) and the Fig. 15-style boxplots.
Touchsets are read only through `hapticchat.sim.touchset`.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hapticchat.bench.scoring import (
    AxisStats,
    FrameResult,
    GroupStats,
    false_touch_ratio,
    score_groups,
)
from hapticchat.errors import ConfigError
from hapticchat.settings import TrackerSettings
from hapticchat.sim.touchset import FrameEntry, Touchset, read_touchset
from hapticchat.touch.calibration import Calibration, ReferenceCapture, calibrate
from hapticchat.touch.tracker import TouchTracker

__all__ = [
    "AccuracyReport",
    "DisplayedImages",
    "calibrate_from_touchset",
    "evaluate",
    "format_table",
    "make_tracker",
    "plot_boxplots",
    "report_to_json",
]

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class AccuracyReport:
    touchset: str
    method: str
    options: dict[str, bool]
    references_used: int
    groups: list[GroupStats]
    total: GroupStats
    false_touch_empty: float | None
    false_touch_hover: float | None
    ms_median: float
    ms_p95: float
    frames: list[FrameResult]


def calibrate_from_touchset(touchset: Touchset, settings: TrackerSettings) -> Calibration:
    """The calibration from the touchset's triangle capture and its first two references."""
    triangle = touchset.load_image(touchset.pattern("triangle").captured)
    references = [ReferenceCapture(touchset.load_image(r.image), r.x_px, r.y_px)
                  for r in touchset.references[:2]]
    return calibrate(triangle, references, touchset.screen, settings)


def make_tracker(calibration: Calibration, settings: TrackerSettings) -> TouchTracker:
    """The tracker of `settings.method`."""
    if settings.method != "paper":
        raise ConfigError(
            f"tracker.method: {settings.method!r} needs the touchset's captures: build it with "
            "hapticchat.touch.best.setup.tracker_from_touchset")
    return TouchTracker(calibration, settings)


class DisplayedImages:
    """What the screen showed for each frame of a touchset (`Touchset.displayed_name`), each
    image read once and handed out as the same array (trackers prepare it once)."""

    def __init__(self, touchset: Touchset) -> None:
        self._touchset = touchset
        self._images: dict[str, np.ndarray] = {}

    def get(self, entry: FrameEntry) -> np.ndarray | None:
        name = self._touchset.displayed_name(entry)
        if name is None:
            return None
        if name not in self._images:
            self._images[name] = self._touchset.load_image(
                self._touchset.pattern(name).displayed)
        return self._images[name]


def _progress_line(done: int, total: int) -> None:
    if done == total or done % 25 == 0:
        sys.stderr.write(f"\rlocating {done}/{total} frames")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def evaluate(directory: str | Path, settings: TrackerSettings, *,
             progress: Progress | None = _progress_line) -> AccuracyReport:
    """Calibrate, locate every frame and score it (touchset.md's rules)."""
    cv2.setNumThreads(1)  # the paper's figure is per core; so is ours
    touchset = read_touchset(directory)
    from hapticchat.touch.best.setup import tracker_from_touchset

    tracker, references_used = tracker_from_touchset(touchset, settings)
    screen = touchset.screen
    results = []
    shown = DisplayedImages(touchset)
    for i, entry in enumerate(touchset.frames):
        image = touchset.load_image(entry.image)
        displayed = shown.get(entry)
        start = time.perf_counter()
        touch = tracker.process(image, float(i), displayed)
        ms = (time.perf_counter() - start) * 1000.0
        truth = None if entry.touch is None else (entry.touch.x_px * screen.mm_per_px_x,
                                                  entry.touch.y_px * screen.mm_per_px_y)
        results.append(FrameResult(
            entry.background, entry.user, truth,
            None if touch is None else (touch.x_mm, touch.y_mm),
            hover=entry.hover_mm is not None, ms=ms,
        ))
        if progress is not None:
            progress(i + 1, len(touchset.frames))
    groups, total = score_groups(results)
    times = np.array([r.ms for r in results]) if results else np.zeros(1)
    return AccuracyReport(
        touchset=str(directory), method=settings.method,
        options={"continuity": settings.continuity_filter, "shape": settings.shape_filter},
        references_used=references_used, groups=groups, total=total,
        false_touch_empty=false_touch_ratio(results, hover=False),
        false_touch_hover=false_touch_ratio(results, hover=True),
        ms_median=float(statistics.median(times.tolist())),
        ms_p95=float(np.percentile(times, 95)), frames=results,
    )


def _axis_json(axis: AxisStats) -> dict[str, float | None]:
    return {"median": axis.median, "p75": axis.p75, "p90": axis.p90, "worst": axis.worst,
            "avg": axis.avg}


def _group_json(group: GroupStats) -> dict[str, Any]:
    return {"background": group.background, "user": group.user, "n": group.n,
            "failures": group.failures, "failure_ratio": group.failure_ratio,
            "vertical": _axis_json(group.vertical), "horizontal": _axis_json(group.horizontal)}


def report_to_json(report: AccuracyReport) -> dict[str, Any]:
    """The `--json` report (`null` where the table prints `F`)."""
    return {
        "touchset": report.touchset, "method": report.method, "options": report.options,
        "references_used": report.references_used,
        "groups": [_group_json(g) for g in report.groups],
        "total": _group_json(report.total),
        "false_touch_ratio": {"empty": report.false_touch_empty,
                              "hover": report.false_touch_hover},
        "ms_per_frame": {"median": report.ms_median, "p95": report.ms_p95},
    }


def _mm(value: float | None) -> str:
    return "F" if value is None else f"{value:.2f}"


def _ratio(value: float | None) -> str:
    return "-" if value is None else f"{100.0 * value:.2f}%"


def format_table(report: AccuracyReport) -> str:
    """Table 1 as text: one row per background × user, then the pooled total."""
    onoff = ", ".join(f"{k} {'on' if v else 'off'}" for k, v in report.options.items())
    lines = [
        f"Table 1: {report.touchset} (method {report.method}; {onoff}; "
        f"{report.references_used} references)",
        f"{'':22} {'':>5} {'':>5} {'':>8} | {'vertical error (mm)':^39} | "
        f"{'horizontal error (mm)':^39}",
        f"{'background':<14} {'user':<7} {'N':>5} {'fail':>5} {'ratio':>8} | "
        + " ".join(f"{c:>7}" for c in ("median", "75th", "90th", "worst", "avg")) + " | "
        + " ".join(f"{c:>7}" for c in ("median", "75th", "90th", "worst", "avg")),
    ]
    for group in [*report.groups, report.total]:
        if group is report.total:
            lines.append("-" * len(lines[-1]))
        cells = []
        for axis in (group.vertical, group.horizontal):
            cells.append(" ".join(f"{_mm(v):>7}" for v in
                                  (axis.median, axis.p75, axis.p90, axis.worst, axis.avg)))
        lines.append(f"{group.background:<14} {group.user:<7} {group.n:>5} {group.failures:>5} "
                     f"{_ratio(group.failure_ratio):>8} | {cells[0]} | {cells[1]}")
    lines.append(f"false-touch ratio: empty {_ratio(report.false_touch_empty)}, "
                 f"hover {_ratio(report.false_touch_hover)}")
    lines.append(f"ms per frame (locate step, one core): median {report.ms_median:.3f}, "
                 f"p95 {report.ms_p95:.3f} over {len(report.frames)} frames")
    return "\n".join(lines)


def plot_boxplots(report: AccuracyReport, path: str | Path) -> None:
    """Fig. 15-style boxplots: vertical and horizontal errors of the successful touches."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [f"{g.background}\nuser {g.user}" for g in report.groups] + ["total"]
    figure, axes = plt.subplots(2, 1, figsize=(min(max(8.0, 0.75 * len(labels)), 24.0), 8.0))
    for axis, name, title in ((0, "vertical", "vertical error"),
                              (1, "horizontal", "horizontal error")):
        data = []
        for group in [*report.groups, None]:
            data.append([errors[axis] for f in report.frames
                         if (errors := f.errors_mm) is not None and not f.failed
                         and (group is None or (f.background, f.user) ==
                              (group.background, group.user))] or [np.nan])
        axes[axis].boxplot(data, whis=(0, 100))
        axes[axis].set_xticks(range(1, len(labels) + 1), labels, fontsize=8)
        axes[axis].set_ylabel(f"{name} error (mm)")
        axes[axis].set_title(f"{title} ({report.method}; failures excluded)")
        axes[axis].grid(axis="y", alpha=0.3)
    figure.tight_layout()
    figure.savefig(str(path), dpi=110)
    plt.close(figure)
