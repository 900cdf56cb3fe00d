"""Table 1 scoring on hand-made rows: failures, nearest-rank percentiles, F, worst, avg."""

from __future__ import annotations

import pytest

from hapticchat.bench.scoring import (
    FrameResult,
    false_touch_ratio,
    nearest_rank,
    score_groups,
)


def touch(err_v: float, err_h: float, group: str = "black") -> FrameResult:
    return FrameResult(group, "0", (100.0, 200.0), (100.0 + err_h, 200.0 - err_v))


def miss(group: str = "black") -> FrameResult:
    return FrameResult(group, "0", (100.0, 200.0), None)


def test_nearest_rank_indices() -> None:
    assert [nearest_rank(10, p) for p in (0.5, 0.75, 0.9)] == [4, 7, 8]
    assert [nearest_rank(4, p) for p in (0.5, 0.75, 0.9)] == [1, 2, 3]
    assert nearest_rank(1, 0.5) == 0


def test_a_group_with_failures_ranked_above_every_success() -> None:
    # 10 touch frames: 7 successes, one miss, one vertical > 20 mm, one horizontal > 20 mm.
    frames = [touch(v, h) for v, h in ((1, 2), (2, 1), (3, 4), (4, 3), (5, 6), (6, 5), (7, 8))]
    frames += [miss(), touch(25.0, 1.0), touch(2.0, 21.0)]
    groups, total = score_groups(frames)
    (black,) = groups
    assert (black.n, black.failures) == (10, 3)
    assert black.failure_ratio == pytest.approx(0.3)
    v = black.vertical
    assert v.median == pytest.approx(5.0)        # 5th smallest of 10
    assert v.p75 is None and v.p90 is None       # 8th and 9th land on failures: F
    assert v.worst == pytest.approx(25.0)        # a reported touch over 20 mm still counts
    assert v.avg == pytest.approx((28 + 3 * 30) / 10)
    h = black.horizontal
    assert h.median == pytest.approx(5.0) and h.worst == pytest.approx(21.0)
    assert total.n == 10 and total.failures == 3


def test_groups_keep_their_order_and_the_total_pools_them() -> None:
    frames = [touch(1, 1, "chat"), touch(3, 3, "black"), touch(2, 2, "chat"), miss("black")]
    groups, total = score_groups(frames)
    assert [(g.background, g.n, g.failures) for g in groups] == [("chat", 2, 0), ("black", 2, 1)]
    assert groups[0].vertical.median == pytest.approx(1.0)
    assert groups[1].vertical.median == pytest.approx(3.0)
    assert groups[1].vertical.p75 is None
    assert total.vertical.median == pytest.approx(2.0)  # 2nd of 4: 1, 2, 3, F
    assert total.vertical.avg == pytest.approx((1 + 2 + 3 + 30) / 4)


def test_exactly_20_mm_is_a_success() -> None:
    (group,), _ = score_groups([touch(20.0, 20.0)])
    assert group.failures == 0 and group.vertical.median == pytest.approx(20.0)


def test_false_touch_ratio_separates_empty_and_hover_frames() -> None:
    frames = [
        FrameResult("black", "0", None, None),
        FrameResult("black", "0", None, (1.0, 1.0)),
        FrameResult("black", "0", None, (1.0, 1.0), hover=True),
        FrameResult("black", "0", None, (1.0, 1.0), hover=True),
        FrameResult("black", "0", None, None, hover=True),
        FrameResult("black", "0", None, None, hover=True),
        touch(1, 1),
    ]
    assert false_touch_ratio(frames, hover=False) == pytest.approx(0.5)
    assert false_touch_ratio(frames, hover=True) == pytest.approx(0.5)
    assert false_touch_ratio([touch(1, 1)], hover=True) is None
