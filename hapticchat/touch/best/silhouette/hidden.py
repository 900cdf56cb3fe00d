"""A cap the silhouette loses in content of its colour, found by what it still does: it covers a
band's lower edge (`_under_hidden_band`), it is darker than the content alone can be
(`_covered_end`), it comes back under a gap (`_cap_after_gap`), or its rim shows
(`_rim_end`)."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from hapticchat.touch.best.screen_model import GAMMA, BlackFn, ExpectFn
from hapticchat.touch.best.silhouette.cap import (
    _before_rise,
    _line_zero,
    _lowest_row,
    _off,
    _ratio,
    _tip_at,
    _touching_wide,
)
from hapticchat.touch.best.silhouette.changes import _Changes, _median
from hapticchat.touch.best.silhouette.mask import _fill_hidden_bands, _run_ends, _smooth_widths
from hapticchat.touch.best.silhouette.params import SilhouetteParams, WidthRatio, _Tip


def _under_hidden_band(seen: _Changes, on: np.ndarray, clean: np.ndarray,
                       found: tuple[int, _Tip], full: float, lo: int, start_row: int,
                       params: SilhouetteParams,
                       width_ratio: WidthRatio | None) -> tuple[int, _Tip]:
    """`found`, or the cap's end under a hidden band that the finger covers below its waist.

    A band of content of the finger's colour can hide a cap's lower half: the change fades
    into the band gradually, like a round cap, and the waist is taken there (laptop user 2 on
    chat-1, frames 758 and 761 of seeds 1 and 5: within 0–8 levels of the band, the tip 14
    rows, 16.7 mm, high). But the band's fill (`_fill_hidden_bands`) goes on under that
    waist: the finger hides the band's lower edge, so it reaches below it, and its last rows
    show again over the content there, narrowing to where the mirror begins. Where the
    finger at the waist looks more than `band_tip_ratio` touching fingers wide (a tip that
    high would be narrower) and at least `band_share` of the silhouette in the `band_rows`
    rows under the waist is fill, or in those down to it (the waist in the band's last rows,
    the cap's end showing under it: seed 7's frame 752, the same point, 17.2 mm high), the
    narrowest row within `band_reach_rows` under the fill's end, before the width rises by
    `soft_rise_ratio`, is the tip when the finger looks nearer a touching one's width there
    and it lies within `band_shift_ratio` of the finger's width of the tip's column. Without
    the `band_tip_ratio` test 16 other touches went wrong on seeds 0–5 (desktop chat-3, and
    chat-1's point at (100, 530), where the band lies across the contact point, its lower
    edge hidden by the mirror), without the nearness test too 42; without the column test 2
    (that point again: the fill was a bar 30 px beside the tip); with all three, these three
    frames alone change on seeds 0–7. A finger looking 1.25–1.4 touching fingers wide there
    is only a little too wide, so its tip is only a little high: it is moved at most
    `band_near_ratio` of the finger's width (users 2 and 3 at the same point, 8–14 mm high on
    12 frames of seeds 6–31, and desktop user 0 on chat-1 at (205, 195) mm, 12–14 mm high on
    seeds 8 and 30: moved 0.05–0.13 of it). Further down, the fill was a band across the
    contact (desktop chat-3 and chat-4: right tips moved 0.16–0.34 of the width, 4 of them
    over 20 mm off and one 16 mm). Wider fingers are moved as far as before (laptop user 3 at
    (102.5, 130) mm, 0.17 of the width on seeds 7, 9 and 26)."""
    waist, tip = found
    if width_ratio is None or waist + 1 + params.band_rows > on.shape[0]:
        return found
    ratio = _ratio(tip, start_row, width_ratio)
    if ratio <= params.band_tip_ratio:
        return found
    above = slice(max(waist + 1 - params.band_rows, 0), waist + 1)
    under = slice(waist + 1, waist + 1 + params.band_rows)
    fill = _fill_hidden_bands(np.zeros_like(on), seen.region, seen.empty, params)
    fill &= seen.change < params.change_level

    def filled(rows: slice) -> bool:
        shown = int(np.count_nonzero(on[rows]))
        return shown > 0 and int(np.count_nonzero(fill[rows])) >= params.band_share * shown

    rows = under if filled(under) else above if filled(above) else None
    if rows is None:
        return found
    cols = np.flatnonzero(fill[rows].any(axis=0))
    band_end = int(_median(_run_ends(fill[rows.start:, cols]))) + rows.start
    top = band_end + 1
    # The widths from the fill's end on (its last row's real width, not a zero, in the mean).
    smooth = _smooth_widths(clean[band_end:])[1:]
    if smooth.size < params.band_reach_rows:
        return found
    # The cap's last rows widen out of the fill, then narrow to its end.
    peak = int(np.argmax(smooth[:6]))
    end, lowest = _before_rise(smooth, peak, float(smooth[peak]), params.soft_rise_ratio * full)
    row = _lowest_row(smooth, peak, end, lowest)
    if row > params.band_reach_rows or end + 1 >= smooth.size or lowest >= smooth[peak]:
        return found
    counts = on[top:].sum(axis=1).astype(np.float64)
    deeper = _tip_at(on[top:], counts, row, full, lo, params)
    if deeper is None or abs(deeper.u - tip.u) > params.band_shift_ratio * tip.width:
        return found
    # Its width is the finger's above the cap, which these rows do not show.
    deeper = replace(deeper, v=deeper.v + top, width=tip.width)
    if ratio <= params.band_wide_ratio and deeper.v - tip.v > params.band_near_ratio * full:
        return found                    # a finger a little too wide has its tip a little high
    deeper_ratio = _ratio(deeper, start_row, width_ratio)
    if deeper_ratio > params.max_width_ratio or _off(deeper_ratio) >= _off(ratio):
        return found
    return row + top, deeper


def _covered_end(image: np.ndarray, expect: ExpectFn, black: BlackFn, seen: _Changes,
                 on: np.ndarray, found: tuple[int, _Tip], lo: int, hi: int, start_row: int,
                 params: SilhouetteParams, width_ratio: WidthRatio) -> tuple[int, _Tip]:
    """`found`, or the end of an opaque cap under it.

    The finger's mirror image in the glass takes the place of part of the room's reflection,
    which is in the black screen's light; so wherever only the mirror changes the screen, the
    camera sees at least the displayed content's own light (the prediction without the black
    screen's). Pixels darker than that are covered by something opaque. Where such a piece,
    joined to the silhouette (`on`) above the tip, runs on under the waist found and ends as
    wide as a touching finger there, it is the cap, unseen by the silhouette over content of
    its colour (desktop chat-3, user 0 on the photo's skin: tips taken 38 and 56 rows high, at
    a rim and at the cap's upper rows, 19 and 29 mm off); other parts of the hand that dark
    under a tip end far narrower than a finger."""
    tip = found[1]
    row = int(tip.v)
    first = max(row - params.covered_above, 0)
    # Such a piece crosses every row from the tip's down to its end: none darker in the row
    # `covered_min_rows` under the tip, none that ends low enough (most frames end here).
    gate = int(np.ceil(tip.v + params.covered_min_rows))
    if gate >= seen.change.shape[0] or not _darker(seen, black, image.shape[0], gate,
                                                   gate + 1, lo, params).any():
        return found
    for extend in (False, True):
        if extend:
            end = min(seen.v0 + row + params.covered_rows, image.shape[0])
            if end <= seen.v1:
                return found
            seen = _Changes.of(image, expect, seen.v0, end, lo, hi, params.shift_px, seen)
        piece = _covered_piece(seen, black, image.shape[0], first, row, on, tip, lo, params)
        if piece is None:
            return found
        if first + piece.shape[0] < seen.change.shape[0]:
            break                   # it ends inside the rows taken
    else:
        return found
    bottom = first + piece.shape[0] - 1
    if bottom - tip.v < params.covered_min_rows:
        return found
    # A cap: its rows narrow to its end along a w² line (a rim's line of darker pixels, or
    # a band's edge, does not), at least `covered_share` of the finger's width above the
    # tip, and the finger, as wide as it looks above the tip or in the piece, as wide as a
    # touching one there.
    counts = piece.sum(axis=1).astype(np.float64)
    width = float(counts[-40:].max())
    rows = np.arange(first, bottom + 1)
    # The cap's rows: from the last as wide as `fit_hi` of the piece's width to its end.
    wide = np.flatnonzero(counts > params.fit_hi * width)
    use = (rows > first + (int(wide[-1]) if wide.size else -1)) & (
        counts >= params.fit_lo * width)
    fitted = _line_zero(rows[use], counts[use]) if use.sum() >= 3 else None
    if fitted is None or not bottom - 2.0 <= fitted <= bottom + 4.0:
        return found
    if width < params.covered_share * tip.width:
        return found                # a line along a content edge, or a shadow's
    end_u = lo + float(np.flatnonzero(piece[-1]).mean())
    width = max(width, tip.width)
    ratio = width_ratio(end_u, start_row + bottom, width)
    if not params.covered_ratio_lo <= ratio <= params.covered_ratio_hi:
        return found
    return bottom, _Tip(end_u, fitted, width, True)


def _cap_after_gap(on: np.ndarray, counts: np.ndarray, found: tuple[int, _Tip], lo: int,
                   start_row: int, ended: int, params: SilhouetteParams, full: float,
                   width_ratio: WidthRatio) -> tuple[int, _Tip]:
    """`found`, or the cap of the finger where it comes back under a gap below that waist.

    Where the finger's middle matches content of its colour for many rows, the silhouette
    narrows there as at a cap, with a w² line (desktop user 0 on chat-3, seed 17's frame 258:
    27 rows, the tip taken 70 rows high, 38 mm off). A touching tip's mirror begins at the tip
    and no mirror ends in a cap pointing down: where, after `return_gap_rows` rows narrower
    than `waist_ratio` of the finger's width, the silhouette is back at `return_ratio` of it
    and its last rows (`ended`: the silhouette's end) are a cap with a line that looks a
    touching finger wide (`covered_ratio_lo`..`covered_ratio_hi`), that cap is the tip.
    Under a waist without a line the gap is `return_neck_rows` rows narrower than
    `waist_ratio` of `full`, the border crossing's width."""
    waist, tip = found
    if waist + 1 >= ended or (not tip.fitted and params.return_neck_rows <= 0):
        return found
    below = counts[waist + 1: ended]
    wide = np.flatnonzero(below >= params.return_ratio * tip.width)
    if wide.size == 0:
        return found
    back = waist + 1 + int(wide[0])
    # Under a waist without a line the gap is measured against the border crossing: a piece
    # of change beside the finger that narrows away makes such a waist (laptop user 5 on
    # chat-1, seed 23's frame 969: a crossing 172 px wide, the finger 114, the neck 54–67 px
    # for 7 rows, the tip taken 83 rows high, 55.7 mm).
    narrow = params.waist_ratio * (tip.width if tip.fitted else full)
    rows = params.return_gap_rows if tip.fitted else params.return_neck_rows
    if np.count_nonzero(counts[waist + 1: back] < narrow) < rows:
        return found
    end = back + int(np.flatnonzero(counts[back: ended])[-1])
    width = float(counts[back: end + 1].max())
    lower = _tip_at(on, counts, end, width, lo, params)
    if lower is None or not lower.fitted or not _touching_wide(lower, start_row, params,
                                                               width_ratio):
        return found
    return end, lower


def _rim_end(seen: _Changes, counts: np.ndarray, found: tuple[int, _Tip], lo: int,
             start_row: int, params: SilhouetteParams,
             width_ratio: WidthRatio) -> tuple[int, _Tip]:
    """`found`, or the end of the cap's rim where it runs on, curving in, under that tip.

    A light finger over content of its colour (desktop user 0 on chat-1's skin band, seeds 5
    and 20: its cap's last 20 rows change the view by 3–7, under every level) shows only its
    rim, a line of change 8–15 along its edge; the silhouette narrows above, with a w² line,
    and the finger looks 1.4 touching fingers wide at that tip, too wide for it.

    From the last row as wide as `fit_hi` of the finger, each side's outermost pixel changed
    by `faint_level` is followed down (`_rim_trace`): at most `rim_step_px` in a row and one
    out, a row's gap allowed; under the tip it must keep moving in (4 rows without it end the
    rim: a mirror widens or runs straight). A rim followed `rim_rows` under the tip, moving
    in there at least as fast as over the tip's last `rim_rows` rows (a cap's edge curves in
    ever faster to its end; the edge of a mirror's neck or of a shadow under a tip found
    right slows: laptop frames 371 and 1180 of seeds 20 and 5, tips 2 mm off, went 7 mm low
    without this test), gives the finger's axis (half its width in from where the rim began,
    or midway between two) and the cap's chord widths. Their w² line ends the cap: taken when
    it ends within `rim_reach_px` under the rim's last row and the finger looks a touching one
    wide there (`covered_ratio_lo`..`covered_ratio_hi`)."""
    tip = found[1]
    if not tip.fitted or _ratio(tip, start_row, width_ratio) < params.rim_ratio:
        return found
    change = seen.change
    t0 = int(np.ceil(tip.v))
    wide = np.flatnonzero(counts[:t0] >= params.fit_hi * tip.width)
    if wide.size == 0:
        return found
    first = int(wide[-1])
    out = np.flatnonzero(change[first] >= params.faint_level)
    if out.size == 0:
        return found
    traces: list[tuple[int, int, list[tuple[int, int]]]] = []
    for side in (1, -1):
        start = int(out[-1] if side > 0 else out[0])
        trace = _rim_trace(change, first, start, side, t0, params)
        if trace and trace[-1][0] - t0 >= params.rim_rows and \
                _rim_speed(trace, t0, trace[-1][0]) >= \
                _rim_speed(trace, t0 - params.rim_rows, t0):
            traces.append((side, start, trace))
    if not traces:
        return found
    if len(traces) == 2:
        axis = (traces[0][1] + traces[1][1]) / 2.0
    else:
        side, start, _ = traces[0]
        axis = start - side * tip.width / 2.0
    points = np.array([p for _, _, trace in traces for p in trace], np.float64)
    w = 2.0 * np.abs(points[:, 1] - axis)
    use = (w >= params.fit_lo * tip.width) & (w <= params.fit_hi * tip.width)
    if use.sum() < 3:
        return found
    end = _line_zero(points[use, 0], w[use])
    last = float(points[:, 0].max())
    if end is None or not last - params.run_slack_px <= end <= last + params.rim_reach_px:
        return found
    lower = _Tip(lo + axis, end, tip.width, True)
    if not _touching_wide(lower, start_row, params, width_ratio):
        return found
    return int(last), lower


def _rim_speed(trace: list[tuple[int, int]], after: int, until: int) -> float:
    """Pixels a row the rim moved in over its rows after `after` up to `until` (0: none)."""
    rows = [(row, x) for row, x in trace if after < row <= until]
    if len(rows) < 2:
        return 0.0
    return abs(rows[-1][1] - rows[0][1]) / (rows[-1][0] - rows[0][0])


def _rim_trace(change: np.ndarray, first: int, start: int, side: int, t0: int,
               params: SilhouetteParams) -> list[tuple[int, int]]:
    """(row, column) of a rim from column `start` of row `first` down (`side` 1: the right
    rim, moving left; −1: the left), as `_rim_end` follows it."""
    x, missed = start, 0
    trace: list[tuple[int, int]] = []
    for row in range(first + 1, change.shape[0]):
        a = max(x - params.rim_step_px if side > 0 else x - 1, 0)
        b = min(x + 1 if side > 0 else x + params.rim_step_px, change.shape[1] - 1)
        hit = np.flatnonzero(change[row, a: b + 1] >= params.faint_level)
        if hit.size == 0:
            missed += 1
            if missed > 1:
                break
            continue
        missed = 0
        x = a + int(hit[-1] if side > 0 else hit[0])
        trace.append((row, x))
        if row > t0 and len(trace) > 4 and side * (trace[-5][1] - x) < 1:
            del trace[-4:]          # the rim stopped curving in four rows ago
            break
    return trace


def _darker(seen: _Changes, black: BlackFn, height: int, r0: int, r1: int, lo: int,
            params: SilhouetteParams) -> np.ndarray:
    """Region rows r0:r1 of `seen`: where the frame is darker than the content's own light
    (the prediction without the black screen's) by `covered_level`, at every shift of the
    prediction, in runs of 3 pixels or more along a row (uint8 0/1)."""
    s = params.shift_px
    frame = seen.region[r0:r1]
    v0 = seen.v0 + r0 - s
    v1 = min(seen.v0 + r1 + s, height)
    light = black(v0, v1, lo, lo + frame.shape[1])
    if v1 < seen.v0 + r1 + s:       # rows beyond the image repeat its last, as predicted
        light = np.concatenate([light, np.repeat(light[-1:], seen.v0 + r1 + s - v1, axis=0)])
    predicted = cv2.pow(seen.empty[r0: r1 + 2 * s] * np.float32(1.0 / 255.0), GAMMA)
    content = cv2.pow(np.maximum(predicted - light, 0.0), 1.0 / GAMMA) * np.float32(255.0)
    darker: np.ndarray | None = None
    for d in range(2 * s + 1):
        below = content[d: d + frame.shape[0]] - frame
        # The channels' maximum taken pairwise: numpy's reduction over a last axis of 3
        # took 2-15 times as long (1 and 60 rows of 150 px).
        most = np.maximum(np.maximum(below[..., 0], below[..., 1]), below[..., 2])
        darker = most if darker is None else np.minimum(darker, most)
    assert darker is not None
    mask: np.ndarray = cv2.morphologyEx((darker > params.covered_level).view(np.uint8),
                                        cv2.MORPH_OPEN, np.ones((1, 3), np.uint8))
    return mask


def _covered_piece(seen: _Changes, black: BlackFn, height: int, first: int, row: int,
                   on: np.ndarray, tip: _Tip, lo: int, params: SilhouetteParams,
                   ) -> np.ndarray | None:
    """Rows `first`.. of the opaque piece (`_covered_end`) that reaches lowest of those joined
    to the silhouette between `first` and the tip's `row`, within a finger width of the tip,
    trimmed after its last row; None if there is none."""
    s = params.shift_px
    mask = _darker(seen, black, height, first, seen.change.shape[0], lo, params)
    count, labels = cv2.connectedComponents(mask, connectivity=8)
    if count <= 1:
        return None
    # Joined: next to the silhouette's pixels in the rows down to the tip, near its column
    # (within the prediction's shifts: at a content edge neither is sure).
    reach = np.ones((2 * s + 3, 3), np.uint8)
    near = cv2.dilate(on[first: row + 1].view(np.uint8), reach) > 0
    centre = int(tip.u) - lo
    near[:, : max(centre - int(tip.width), 0)] = False
    near[:, centre + int(tip.width) + 1:] = False
    joined = np.unique(labels[: row + 1 - first][near])
    best: np.ndarray | None = None
    best_end = -1
    for label in joined[joined > 0]:
        piece = labels == label
        end = int(np.flatnonzero(piece.any(axis=1))[-1])
        if end > best_end:
            best, best_end = piece, end
    return None if best is None else best[: best_end + 1]
