"""Table 1 totals of one method on several touchsets, each and pooled, as Markdown rows.

`python tools/pool_accuracy.py METHOD DIR...` runs the same `evaluate()` as
`hapticchat bench accuracy DIR --method METHOD` on every DIR and prints one row per touchset and
a pooled row: failures, vertical and horizontal median/p75/p90/worst/avg (mm), false touches on
empty and hover frames, on hover frames of at least 10 mm, and the median ms per frame.
"""

from __future__ import annotations

import statistics
import sys

from hapticchat.bench.accuracy import evaluate
from hapticchat.bench.scoring import FrameResult, false_touch_ratio, score_groups
from hapticchat.settings import TrackerSettings
from hapticchat.sim.touchset import read_touchset


def _mm(value: float | None) -> str:
    return "F" if value is None else f"{value:.2f}"


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100.0 * value:.2f} %"


def row(method: str, name: str, frames: list[FrameResult], hover10: list[bool]) -> str:
    _, total = score_groups(frames)
    high = [r for r, h in zip(frames, hover10, strict=True) if h]
    high_ratio = sum(r.reported_mm is not None for r in high) / len(high) if high else None
    axes = [total.vertical, total.horizontal]
    cells = [_mm(v) for a in axes for v in (a.median, a.p75, a.p90, a.worst, a.avg)]
    return (f"| {method} | {name} | {total.n} | {total.failures} "
            f"({_pct(total.failure_ratio)}) | " + " | ".join(cells) +
            f" | {_pct(false_touch_ratio(frames, hover=False))} | "
            f"{_pct(false_touch_ratio(frames, hover=True))} | {_pct(high_ratio)} ({len(high)}) | "
            f"{statistics.median([r.ms for r in frames]):.2f} |")


def main(argv: list[str]) -> int:
    method, dirs = argv[0], argv[1:]
    pooled: list[FrameResult] = []
    pooled_hover: list[bool] = []
    for directory in dirs:
        report = evaluate(directory, TrackerSettings(method=method), progress=None)  # type: ignore[arg-type]
        hover10 = [(e.hover_mm or 0.0) >= 10.0 for e in read_touchset(directory).frames]
        print(row(method, directory, report.frames, hover10), flush=True)
        pooled += report.frames
        pooled_hover += hover10
    if len(dirs) > 1:
        print(row(method, "pooled", pooled, pooled_hover))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
