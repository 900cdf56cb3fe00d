"""The tip of one finger's border crossing (`silhouette_tip`): rows taken chunk by chunk, the
first waist and the checks after it, and the change under the tip that tells touch from hover
(`_mirror_contrast`)."""

from __future__ import annotations

import numpy as np

from hapticchat.touch.best.screen_model import BlackFn, ExpectFn
from hapticchat.touch.best.silhouette.changes import _Changes, _median, change_map
from hapticchat.touch.best.silhouette.faint import _dim_waist, _faint_waist, _noise_beside
from hapticchat.touch.best.silhouette.hidden import (
    _cap_after_gap,
    _covered_end,
    _rim_end,
    _under_hidden_band,
)
from hapticchat.touch.best.silhouette.mask import _silhouette, _silhouette_end
from hapticchat.touch.best.silhouette.params import SilhouetteParams, SilhouetteTip, WidthRatio
from hapticchat.touch.best.silhouette.waist import _first_waist


def silhouette_tip(image: np.ndarray, expect: ExpectFn, left: int, right: int,
                   start_row: int, params: SilhouetteParams,
                   width_ratio: WidthRatio | None = None,
                   touch_row: float | None = None,
                   black: BlackFn | None = None) -> SilhouetteTip | None:
    """The tip of the finger crossing the border at columns left..right, from `start_row` down.

    `width_ratio(tip_u, tip_v, width_px)` (the calibration knows how wide a touching finger
    looks at each row) rules out a waist where a touching finger would look much narrower than
    the finger does: the search goes on below it (`_first_waist`). `touch_row`, the image row
    where a touching finger as wide as the crossing has its tip, sizes the first rows taken.
    `black`, the black screen's light that `expect` includes, lets a cap hidden in content of
    its colour be found by what no mirror can do: darken the screen below the content's own
    light (`_covered_end`; it needs `width_ratio` too)."""
    height, width = image.shape[:2]
    lo, hi = max(left, 0), min(right + 1, width)
    if start_row >= height - 4 or hi - lo < 5:
        return None
    # The rows are taken in growing chunks until the waist is found with rows to spare below
    # it; the first chunk reaches a little below where a touching finger this wide would end
    # (measured: 95 % of tips lie within 15 rows under it), or takes `chunk_rows`.
    first = params.chunk_rows if touch_row is None else max(
        params.chunk_min_rows,
        int(np.ceil(touch_row)) - start_row + params.chunk_slack + params.chunk_margin)
    rows = min(first, height - start_row)
    seen: _Changes | None = None
    while True:
        seen = _Changes.of(image, expect, start_row, start_row + rows, lo, hi, params.shift_px,
                           seen)
        on, clean = _silhouette(seen, params)
        counts = on.sum(axis=1).astype(np.float64)
        full = float(counts[: params.top_rows].max())
        # A silhouette a few rows tall and narrower than the border crossing is the end of a
        # cap touching just under the border, or the blurred lower edge of a finger hovering
        # beyond the screen's edge: its mirror tells them apart (`_border_tip`).
        tall = int(np.argmax(counts < params.waist_ratio * full))
        if full < 4:
            return None
        if tall < params.min_rows and full < params.cross_ratio * (hi - lo):
            return _border_tip(on, counts, tall, hi - lo, lo, start_row, params)
        # A tip just under the border has its cap above it: the first rows under the border
        # are narrower than the finger, whose width the crossing gives.
        full = max(full, params.cross_full_ratio * (hi - lo))
        # A silhouette that stops for `end_rows` rows has ended: changes further down are
        # content the prediction misses, not the finger (laptop seed 6's frame 1241: a dark
        # finger's cap fades out over a light band, the teeth 63 rows under it were taken for
        # its tip, 27 mm low; with 20 or 30 rows it is a failure, one other tip 2.5 mm higher).
        ended = _silhouette_end(counts, params.end_rows)
        if ended is not None:
            on[ended:], clean[ended:], counts[ended:] = False, False, 0.0
        found = _first_waist(on, counts, clean, full, lo, start_row, params, width_ratio)
        if found is not None and params.faint_level < params.change_level:
            first_waist = found
            found = _faint_waist(seen, on, found, full, lo, start_row, params, width_ratio)
            if params.dim_level < params.faint_level:
                found = _dim_waist(seen, on, first_waist, found, full, lo, start_row, params,
                                   width_ratio, lambda waist: _noise_beside(
                                       image, expect, (lo, hi), start_row + waist, params))
            if params.band_tip_ratio > 0:
                found = _under_hidden_band(seen, on, clean, found, full, lo, start_row,
                                           params, width_ratio)
        complete = start_row + rows >= height or ended is not None
        if complete or (found is not None and found[0] + params.chunk_margin < rows):
            break
        rows = min(2 * rows, height - start_row)
    if found is None:
        return None             # the finger runs off the image bottom: no visible tip
    if black is not None and width_ratio is not None and params.covered_level > 0:
        found = _covered_end(image, expect, black, seen, on, found, lo, hi, start_row,
                             params, width_ratio)
    if params.return_gap_rows > 0 and width_ratio is not None and ended is not None:
        found = _cap_after_gap(on, counts, found, lo, start_row, ended, params, full, width_ratio)
    if params.rim_ratio > 0 and width_ratio is not None:
        found = _rim_end(seen, counts, found, lo, start_row, params, width_ratio)
    waist, tip = found
    contrast = _mirror_contrast(image, expect, tip.u, start_row + tip.v, tip.width, params)
    under = _stem_under(on, waist, full, lo, params)
    if under is not None and contrast is not None:
        # A tip on a thin stem (step 39) may meet its mirror only through the stem's gap in
        # bright content: the change under it measured there counts too (laptop user 9 on
        # chat-1 at (182.5, 70) mm, failures on 6 seeds, 0.2–0.4 mm; taken alone, it made
        # 8 touches failures where the stem is prediction error under a mirror shown wide).
        stem = _mirror_contrast(image, expect, tip.u, start_row + tip.v, tip.width, params,
                                under)
        contrast = contrast if stem is None else max(contrast, stem)
    return SilhouetteTip(tip.u, start_row + tip.v, tip.width, contrast, waist)


def _stem_under(on: np.ndarray, waist: int, full: float, lo: int,
                params: SilhouetteParams) -> tuple[float, float] | None:
    """(centre column, half width) of a stem narrower than `stem_ratio` of the width running
    on at least `stem_rows` rows right under `waist`, or None."""
    rows = on[waist + 1: waist + 1 + params.stem_rows]
    if params.stem_rows <= 0 or rows.shape[0] < params.stem_rows:
        return None
    widths = rows.sum(axis=1)
    if not ((widths > 0) & (widths < params.stem_ratio * full)).all():
        return None
    centre = float(np.median((rows * np.arange(on.shape[1])).sum(axis=1) / widths))
    return lo + centre, max(float(np.median(widths)) / 2.0, 2.0)


def _border_tip(on: np.ndarray, counts: np.ndarray, tall: int, cross: int, lo: int,
                start_row: int, params: SilhouetteParams) -> SilhouetteTip | None:
    """A tip touching just under the border: only its cap's last rows (`tall`) show under it.

    So does the blurred lower edge of a finger hovering beyond the screen's edge. A touching
    tip's mirror widens again close below (its own cap, lit only by the screen, is dim: a gap of
    a few rows); a hovering finger's mirror lies far below, if in view at all. The mirror test
    under the tip says nothing here (that gap), so the tip has none (`mirror_contrast` None)."""
    back = np.flatnonzero(counts[tall:] >= params.waist_ratio * cross)
    if back.size == 0 or back[0] > params.border_gap_ratio * cross:
        return None
    end = tall + int(np.argmax(counts[tall:] < params.speck_px))   # the cap's last row + 1
    n = counts[:end]
    if not n.any():
        return None
    cols = np.arange(on.shape[1])
    centres = (on[:end] * cols).sum(axis=1)[n > 0] / n[n > 0]
    return SilhouetteTip(lo + _median(centres), start_row + end + 0.5, float(cross),
                         None, end)


def _mirror_contrast(image: np.ndarray, expect: ExpectFn, tip_u: float, tip_v: float,
                     width_px: float, params: SilhouetteParams,
                     under_px: tuple[float, float] | None = None) -> float | None:
    """Median change right under the tip over that beside the finger in the same rows.

    A touching fingertip meets its mirror image in the glass, which adds a share of the
    finger's light to the screen right under the tip (faint for a dark finger, but above the
    prediction's error beside it); a hovering finger leaves a gap of unchanged screen of about
    2 · hover · (width_px / width_mm) rows there. `under_px` (centre column, half width) are
    the columns to measure under the tip where it is not the tip's middle (a stem's). None
    when the rows or the sides are outside the image."""
    height, width = image.shape[:2]
    rows = max(params.mirror_min_rows, round(params.mirror_rows_per_width * width_px))
    v0 = int(np.ceil(tip_v)) + params.mirror_skip_px
    v1 = v0 + rows
    if v1 > height:
        return None
    far = params.side_far * width_px
    a0, a1 = max(int(tip_u - far), 0), min(int(np.ceil(tip_u + far)) + 1, width)
    m = 3                       # margin for the blur
    b0, b1 = max(v0 - m, 0), min(v1 + m, height)
    change = change_map(image, expect, b0, b1, a0, a1, params.shift_px)[v0 - b0: v1 - b0]
    centre = tip_u - a0
    # The columns under the tip: its middle, or those of a stem (the sides stay the finger's).
    under_centre, half = (centre, max(2.0, width_px / 4.0)) if under_px is None else \
        (under_px[0] - a0, under_px[1])
    u0, u1 = max(int(under_centre - half), 0), min(int(np.ceil(under_centre + half)) + 1,
                                                   change.shape[1])
    near = params.side_near * width_px
    sides = [change[:, : max(int(centre - near), 0)],
             change[:, min(int(centre + near), change.shape[1]):]]
    beside = np.concatenate([side.ravel() for side in sides])
    if u1 <= u0 or beside.size < rows:
        return None
    under = _median(change[:, u0:u1])
    return under / max(_median(beside), params.noise_floor)
