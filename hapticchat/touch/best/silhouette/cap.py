"""A round cap in the silhouette: the waists where it narrows to its end (`_waists`), the tip
row from a line fitted to the chord width squared (`_refine`), a waist's tip (`_tip_at`), and
how many touching fingers wide the finger looks there (`_ratio`)."""

from __future__ import annotations

import functools
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import cv2
import numpy as np

from hapticchat.touch.best.silhouette.changes import _median
from hapticchat.touch.best.silhouette.params import SilhouetteParams, WidthRatio, _Tip


def _tip_at(on: np.ndarray, counts: np.ndarray, waist: int, full: float, lo: int,
            params: SilhouetteParams) -> _Tip | None:
    """The tip for the waist at `waist`."""
    fitted = _refine(counts, waist, full, params)
    # The tip column: the median centre of the cap's rows (those of the w² fit), each row's
    # changed pixels within the finger above them (its centre ± half its full width). The last
    # rows alone can hold only a few pixels of a faint tip, or prediction errors beside it.
    cols = np.arange(on.shape[1])
    body = on[max(waist - 24, 0): max(waist - 8, 1)].sum(axis=0).astype(np.float64)
    start = max(waist - 30, 0)
    inside = on[start: waist + 1]
    if body.sum() > 0:
        centre = float((body * cols).sum() / body.sum())
        inside = inside & (np.abs(cols - centre) <= full / 2.0)
    n = inside.sum(axis=1)
    w = counts[start: waist + 1]
    rows = (w >= params.fit_lo * full) & (w <= params.fit_hi * full) & (n >= 3)
    if rows.sum() < 3:
        rows = n >= 1
        rows[: max(rows.size - 7, 0)] = False       # the cap's lowest rows
    if not rows.any():
        return None
    tip_u = lo + _median((inside[rows] * cols).sum(axis=1) / n[rows])
    width = _width_above(on[max(waist - 40, 0): max(waist - 8, 1)], tip_u - lo, full,
                         params.bridge_px)
    tip_v = float(waist) + 0.5 if fitted is None else fitted
    return _Tip(tip_u, tip_v, width, fitted is not None)


def _width_above(rows: np.ndarray, centre: float, full: float, bridge_px: int) -> float:
    """The finger's width over the rows above its cap: per row the run of silhouette pixels
    through the tip column, across gaps narrower than `bridge_px` (changes elsewhere in the
    crossing, such as prediction errors at content edges or the hand's edge, are not the
    finger)."""
    if rows.shape[0] == 0:
        return full
    if bridge_px > 1:
        # Gaps of a few pixels inside the finger (its shading matching the content there) do
        # not end its width.
        rows = cv2.morphologyEx(rows.astype(np.uint8), cv2.MORPH_CLOSE,
                                np.ones((1, bridge_px), np.uint8)).astype(bool)
    c = min(max(round(centre), 0), rows.shape[1] - 1)
    left, right = rows[:, c::-1], rows[:, c:]
    run_left = np.where(left.all(axis=1), left.shape[1], np.argmin(left, axis=1))
    run_right = np.where(right.all(axis=1), right.shape[1], np.argmin(right, axis=1))
    widths = (run_left + run_right - 1)[rows[:, c]]
    # Rows where the tip column is unchanged (content alike behind the finger) say nothing.
    return _median(widths) if widths.size else full


def _refine(counts: np.ndarray, waist: int, full: float,
            params: SilhouetteParams) -> float | None:
    """The tip row (region rows, sub-pixel) where the cap's chord width reaches zero, or None
    when the cap's rows give no such line."""
    start = max(waist - 30, 0)
    rows = np.arange(start, waist + 1)
    w = counts[start: waist + 1]
    use = (w >= params.fit_lo * full) & (w <= params.fit_hi * full)
    end = waist
    if waist <= params.neck_rows:
        # Near the border a faint mirror over bright content leaves a long narrow neck under
        # the tip, lowest where the mirror widens (desktop chat-1, 8–10 rows low): the line is
        # fitted over the cap only, down to where it first stops narrowing: where the width
        # rises over the lowest so far by more than 1 px of noise (a neck widening by a px a
        # row passed a test against the row before: desktop seed 4's frame 112, 19 mm low),
        # or holds its width (`_flat_from`).
        below = np.flatnonzero(w < params.waist_ratio * full)
        if below.size:
            k = int(below[0])
            low = float(w[k])
            while k + 1 < w.size and w[k + 1] <= low + 1.0 and not _flat_from(w, k, full,
                                                                               params):
                k += 1
                low = min(low, float(w[k]))
            end = start + k
            use &= rows <= end
    if use.sum() < 3:
        return None
    idx = np.flatnonzero(use)
    breaks = np.flatnonzero(np.diff(idx) > 1)
    if breaks.size:
        # The widths in the band break off and come back lower down (a faint mirror's return,
        # or prediction errors under the tip, too small a rise to end the waist: laptop
        # chat-1, 12–17 mm low): the cap is the first run, when its line ends by its last row.
        run, later = idx[: breaks[0] + 1], idx[breaks[0] + 1:]
        # ... when the widths break off below the band (narrower: the cap's end), not above it
        # (a thin line of unchanged content across the finger, its full width again after).
        ended = bool((w[run[-1] + 1: later[0]] < params.fit_lo * full).all())
        if run.size >= 3 and later.size >= 2 and ended:
            tip = _line_zero(rows[run], w[run])
            last = float(rows[run[-1]])
            if tip is not None and last - params.run_slack_px <= tip <= \
                    min(last + params.run_reach_px, float(rows[later[0]])):
                return tip
    tip = _line_zero(rows[use], w[use])
    if tip is not None and end - params.refine_up_px <= tip <= waist + params.refine_down_px:
        return tip
    return None


def _flat_from(w: np.ndarray, k: int, full: float, params: SilhouetteParams) -> bool:
    """Whether the width stops narrowing at row `k` of `w`: the cap came into it gradually
    (narrowing by more than 1 px, at most `neck_flat_drop` of the full width, in its last
    row), and the next `neck_flat_rows` rows stay within 1 px of it, still `fit_lo` of the
    width or more.

    A round cap narrows faster towards its end; a width held that long is the mirror's neck
    (desktop seed 2's frame 126: a tip 4 rows under the border, then a neck of 14–16 px over
    bright content for 6 rows, narrowing again to the waist; fitted over the neck the tip was
    7 rows, 17.4 mm, low, now 2 rows). Reached abruptly, the flat width is a band of content
    across the cap (laptop chat-1's frame 731 on every seed, 17–27 px drops: ending the fit
    there put it 5–6 rows higher, 15.6 mm off on seed 3). Measured on seeds 0–5 and the tilts:
    three tips move, each nearer (17.4 → 5.1, 7.5 → 2.6, 9.4 → 1.5 mm); 3 rows moved nine,
    one of them to 13.5 mm; 5 rows only one."""
    rows = params.neck_flat_rows
    if rows <= 0 or k < 1 or k + 1 + rows > w.size or w[k] < params.fit_lo * full:
        return False
    drop = float(w[k - 1] - w[k])
    return 1.0 < drop <= params.neck_flat_drop * full and \
        bool(np.all(np.abs(w[k + 1: k + 1 + rows] - w[k]) <= 1.0))


def _line_zero(rows: np.ndarray, w: np.ndarray) -> float | None:
    """The row where the least-squares line w² = slope · (row − mean row) + mean w² reaches
    zero, when it falls."""
    x = rows.astype(np.float64)
    y = w.astype(np.float64) ** 2
    dx = x - x.mean()
    slope = float(dx @ (y - y.mean())) / float(dx @ dx)
    if slope >= 0:
        return None
    return float(x.mean()) - float(y.mean()) / slope


def _waists(smooth: np.ndarray, full: float,
            params: SilhouetteParams) -> Iterator[tuple[int, bool]]:
    """(row, soft), top down, where the silhouette narrows to a round cap's end: below
    `waist_ratio` of the full width (or at an hourglass, `_hourglass`), lowest before it
    widens again (the mirror), and reached gradually (a band of content that happens to match
    the finger makes the width drop within a row or two, with the full width just above: that
    is not the cap, and the search goes on below it).

    The mirror has begun where the width rises by `rise_ratio` of the full width. A rise by
    `soft_rise_ratio` may be a mirror too, most of it hidden by bright content (desktop chat-1:
    the waist went on 8–10 rows to where the content darkens) or a wiggle of the width inside
    a finger over busy content: the row where the width is lowest before it comes first,
    marked soft (the caller takes it only when its cap gives a w² line), then the row before
    the full rise."""
    narrow = (smooth < params.waist_ratio * full) | _hourglass(smooth, full, params)
    row = 0
    while True:
        below = np.flatnonzero(narrow[row:])
        if below.size == 0:
            return
        first = row + int(below[0])
        # The top row's mean counts a zero row above the region (so a cap already narrow there
        # is a waist at the top row, a tip at the border); the rise from it to the second row
        # is that zero, not the mirror (measured: 11 desktop seed-0 tips 8–9 mm high with a
        # soft rise of 0.11, 2 with the full one).
        floor = float(max(smooth[0], smooth[1])) if first == 0 and smooth.size > 1 else \
            float(smooth[first])
        soft_end, soft_low = _before_rise(smooth, first, floor, params.soft_rise_ratio * full)
        # Every row before the soft rise is also before the full one, with the same lowest
        # width: the full rise is looked for from there on.
        end, lowest = _before_rise(smooth, soft_end, soft_low, params.rise_ratio * full)
        soft_waist = _lowest_row(smooth, first, soft_end, soft_low)
        waist = _lowest_row(smooth, first, end, lowest)
        for candidate, soft in ((soft_waist, True), (waist, False)):
            if soft and soft_waist == waist:
                continue
            # A tip just under the border has its cap above it: nothing to test.
            shoulder = smooth[max(candidate - params.cap_rows, 0): candidate]
            if candidate < params.top_rows + params.cap_rows or \
                    float(shoulder.mean()) <= params.cap_ratio * full:
                yield candidate, soft
        # Past this waist: the search goes on where the full width is back.
        back = np.flatnonzero(smooth[end + 1:] >= params.waist_ratio * full)
        if back.size == 0:
            return
        row = end + 1 + int(back[0])


def _hourglass(smooth: np.ndarray, full: float, params: SilhouetteParams) -> np.ndarray:
    """Rows where the width is lowest within 3 rows, under `hourglass_ratio` of the full
    width but not `waist_ratio`, and the width is back to `hourglass_back` of it within
    `hourglass_rows` above and below: a cap meeting its mirror wide, a waist too.

    Laptop seed 6's frame 658 (user 1 on chat-1): the cap meets its mirror 39 px wide, 0.43
    of the finger's 91, over a band of content of about the finger's colour; with no waist
    there the tip was taken where the mirror fades under bright content 107 rows lower, 75
    mm off. Now within a row. Over seeds 0–6 and the tilts no other report moved, with 0.5
    instead of 0.45 neither."""
    found = np.zeros(smooth.shape, bool)
    low, high = params.waist_ratio * full, params.hourglass_ratio * full
    back, reach = params.hourglass_back * full, params.hourglass_rows
    for row in np.flatnonzero((smooth >= low) & (smooth < high)):
        if not 0 < row < smooth.size - 1 or smooth[row] > smooth[max(row - 3, 0): row + 4].min():
            continue
        above, below = smooth[max(row - reach, 0): row], smooth[row + 1: row + 1 + reach]
        found[row] = above.max() >= back and below.max() >= back
    return found


def _before_rise(smooth: np.ndarray, first: int, floor: float,
                 rise: float) -> tuple[int, float]:
    """(last row, lowest width) of the rows from `first` on before the width rises by `rise`
    over the lowest so far (`floor` up to `first`)."""
    end, lowest = first, floor
    while end + 1 < smooth.size and smooth[end + 1] <= lowest + rise:
        end += 1
        lowest = min(lowest, float(smooth[end]))
    return end, lowest


def _lowest_row(smooth: np.ndarray, first: int, end: int, lowest: float) -> int:
    """The first row of first..end at the lowest width (or under it: the top row)."""
    return first + int(np.flatnonzero(smooth[first: end + 1] <= lowest + 1e-9)[0])


@functools.lru_cache(maxsize=16)
def _varied(params: SilhouetteParams, field: str, value: float) -> SilhouetteParams:
    """`params` with one field set to `value`, made once (`replace` costs 60 µs: it builds
    every field again, on every finger)."""
    changes: dict[str, Any] = {field: value}
    return replace(params, **changes)


def _ratio(tip: _Tip, start_row: int, width_ratio: WidthRatio | None) -> float:
    """How many touching fingers wide the finger looks at `tip` (1 when not known)."""
    return 1.0 if width_ratio is None else width_ratio(tip.u, start_row + tip.v, tip.width)


def _touching_wide(tip: _Tip, start_row: int, params: SilhouetteParams,
                   width_ratio: WidthRatio) -> bool:
    """Whether the finger looks `covered_ratio_lo`..`covered_ratio_hi` touching fingers wide
    at `tip`: a cap found under the first tip is taken only then."""
    return params.covered_ratio_lo <= _ratio(tip, start_row, width_ratio) <= \
        params.covered_ratio_hi


def _off(ratio: float) -> float:
    """How far a width ratio is from a touching finger's width (|log|)."""
    return abs(float(np.log(max(ratio, 1e-6))))
