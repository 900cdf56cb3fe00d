"""Scoring a tracker's answers the paper's way (touchset.md, "Scoring"), made exact.

Errors are absolute millimetres, vertical and horizontal apart. A touch frame fails when no touch
is reported or either error exceeds 20 mm. `median`, `p75`, `p90` rank all touch frames of a
group with failures above every success and use the nearest rank (the ⌈p·n⌉-th smallest, so the
median of an even count is the lower middle); a percentile landing on a failure is `None` (the
table's `F`). `worst` is the largest error among reported touches (it may exceed 20 mm); `avg`
counts each failure as 30 mm. False touches are counted on `touch: null` frames, separately for
empty scenes and hovers. This module is pure: results in, frozen statistics out.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = [
    "FAILURE_AVG_MM",
    "FAIL_MM",
    "AxisStats",
    "FrameResult",
    "GroupStats",
    "axis_stats",
    "false_touch_ratio",
    "group_stats",
    "nearest_rank",
    "score_groups",
]

FAIL_MM = 20.0
FAILURE_AVG_MM = 30.0


@dataclass(frozen=True)
class FrameResult:
    """One frame: its group, the truth and the tracker's answer in mm (None = no touch)."""

    background: str
    user: str
    truth_mm: tuple[float, float] | None
    reported_mm: tuple[float, float] | None
    hover: bool = False
    ms: float = 0.0

    @property
    def errors_mm(self) -> tuple[float, float] | None:
        """(vertical, horizontal) absolute errors, or None without a truth or an answer."""
        if self.truth_mm is None or self.reported_mm is None:
            return None
        return (abs(self.reported_mm[1] - self.truth_mm[1]),
                abs(self.reported_mm[0] - self.truth_mm[0]))

    @property
    def failed(self) -> bool:
        errors = self.errors_mm
        return errors is None or max(errors) > FAIL_MM


@dataclass(frozen=True)
class AxisStats:
    median: float | None
    p75: float | None
    p90: float | None
    worst: float | None
    avg: float | None


@dataclass(frozen=True)
class GroupStats:
    background: str
    user: str
    n: int
    failures: int
    failure_ratio: float | None
    vertical: AxisStats
    horizontal: AxisStats


def nearest_rank(n: int, p: float) -> int:
    """0-based index of the p-quantile among n sorted values (nearest-rank definition)."""
    return max(math.ceil(p * n), 1) - 1


def axis_stats(frames: Sequence[FrameResult], axis: int) -> AxisStats:
    """Statistics of one axis (0 vertical, 1 horizontal) over touch frames."""
    n = len(frames)
    if n == 0:
        return AxisStats(None, None, None, None, None)
    reported = [(errors[axis], f.failed) for f in frames if (errors := f.errors_mm) is not None]
    successes = sorted(error for error, failed in reported if not failed)

    def quantile(p: float) -> float | None:
        k = nearest_rank(n, p)
        return successes[k] if k < len(successes) else None

    failures = n - len(successes)
    avg = (sum(successes) + FAILURE_AVG_MM * failures) / n
    return AxisStats(quantile(0.5), quantile(0.75), quantile(0.9),
                     max(e for e, _ in reported) if reported else None, avg)


def group_stats(background: str, user: str, frames: Sequence[FrameResult]) -> GroupStats:
    touches = [f for f in frames if f.truth_mm is not None]
    failures = sum(f.failed for f in touches)
    return GroupStats(background, user, len(touches), failures,
                      failures / len(touches) if touches else None,
                      axis_stats(touches, 0), axis_stats(touches, 1))


def score_groups(frames: Sequence[FrameResult]) -> tuple[list[GroupStats], GroupStats]:
    """One row per (background, user) with touch frames, in first-seen order, and the total."""
    keys: dict[tuple[str, str], list[FrameResult]] = {}
    for frame in frames:
        if frame.truth_mm is not None:
            keys.setdefault((frame.background, frame.user), []).append(frame)
    groups = [group_stats(b, u, fs) for (b, u), fs in keys.items()]
    return groups, group_stats("total", "", list(frames))


def false_touch_ratio(frames: Sequence[FrameResult], *, hover: bool) -> float | None:
    """Share of `touch: null` frames (empty scenes, or hovers) on which a touch was reported."""
    empty = [f for f in frames if f.truth_mm is None and f.hover == hover]
    if not empty:
        return None
    return sum(f.reported_mm is not None for f in empty) / len(empty)
