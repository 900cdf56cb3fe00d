"""The fingertip from the finger's silhouette against the predicted empty screen.

When the displayed image is known, the screen model predicts what the camera would see without a
finger, so every pixel the finger (or its mirror image in the glass) covers is a change from that
prediction, whatever the finger's shade or nail colour. Where the content behind it has the
finger's colour there is no change, but the finger still hides that content's edges, and the rows
between two hidden edges are filled in, as are the holes it leaves inside the finger. Row by row
inside the finger's border crossing, the changed pixels form the finger's silhouette (its waists
are looked for without specks of noise, runs of a pixel or two): constant width, then the rounded
cap narrowing to the contact point, then (for a touch) the mirror's cap widening again right under
it. The tip is that waist: the first row where the width falls below `waist_ratio` of the finger's
width and reaches its minimum before it widens again (by `rise_ratio`, or by `soft_rise_ratio` when
the cap above gives a w² line: a mirror mostly hidden by bright content), reached gradually (a band
of content of the finger's colour behind it makes an abrupt dip instead) and where a touching
finger that wide could end (the caller's `width_ratio`). Near a round cap the chord width w obeys
w² ∝ (v_tip − v), so the tip row is refined to a fraction of a pixel by a line fitted to w² over
the cap's lower rows (over their first run alone when the widths break off and come back lower
down: prediction errors under the tip). Under a touching tip the mirror changes the screen; under a
hovering one the unchanged screen shows through a gap: the change right under the tip over that
beside the finger (`mirror_contrast`) tells touch from hover. A tip just under the border has its
cap above it: the finger is then as wide as its border crossing, and when only the cap's last rows
show under the border, the mirror's return close below tells a touch from a finger hovering beyond
the screen's edge.
A dark cap's underside changes the view less than the finger's sides: fainter changes joined
to the silhouette continue it down to a waist below, when they still make a cap there. A cap
over content of its colour may still be darker than that content's own light (the prediction
without the black screen's, which holds the room's reflection): no mirror darkens the screen so
far, so such pixels ending in a cap under the tip found are the cap (`_covered_end`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from typing import Any

import cv2
import numpy as np

from hapticchat.touch.best.screen_model import GAMMA, BlackFn, ExpectFn

__all__ = ["SilhouetteParams", "SilhouetteTip", "WidthRatio", "change_map", "silhouette_tip"]

# (tip_u_px, tip_v_px, width_px) -> that width over the width of a touching finger there.
WidthRatio = Callable[[float, float, float], float]


@dataclass(frozen=True)
class _Tip:
    """A waist's tip: u in the image, v in region rows (sub-pixel), the finger's width, and
    whether v comes from the cap's w² line (else it is the waist row's middle)."""

    u: float
    v: float
    width: float
    fitted: bool


@dataclass(frozen=True)
class SilhouetteParams:
    """Thresholds of the silhouette tip."""

    change_level: float = 12.0      # mean |frame − predicted empty| (0–255) of a finger pixel
    faint_level: float = 8.0        # pixels changed this much, joined to the finger, may
    faint_rows: int = 34            # carry its waist down this many rows at most (or
    faint_far_rows: int = 60        # this many where the finger is wider than
    faint_far_ratio: float = 1.2    # this many touching fingers at the first waist, or
    faint_gap_rows: int = 60        # this many where it is wider than one at a first waist
    #                                 that is a band across it (`_band_across`; 0: never), or
    faint_line_rows: int = 70       # this many to a faint waist with a w² line looking within
    #                                 `dim_off` of a touching finger under a first waist
    #                                 without one, or with one where it looks narrower than
    #                                 `neck_ratio` touching fingers, 0: not so far); then
    faint_above_off: float = 0.3    # a faint waist above a first one without a line looking
    #                                 under `neck_ratio` touching fingers: taken where the
    #                                 finger looks within this (|log|) of one (0: never)
    faint_mirror_ratio: float = 0.6  # a first waist without a line where the faint silhouette
    #                                 is this share of the finger's width lies in the mirror:
    #                                 a faint waist above it with a line is the tip (0: never)
    faint_stem_ratio: float = 0.25  # a faint waist reached down a stem narrower than this
    faint_stem_rows: int = 12       # share of the width and at least this many rows long,
    #                                 under the finger's own end below a band: that end is the
    #                                 tip (0: never; `_end_over_stem`)
    faint_from_tip: bool = True     # the faint silhouette must not widen from a first tip's
    #                                 line end down either (a widening under the cap's end is
    #                                 the mirror); below, the tests from the first waist down:
    faint_widen_ratio: float = 0.1  # it may widen by this share of its width, as it may
    faint_gap_ratio: float = 0.45   # where the faint one is this share of it at the waist),
    faint_min: int = 4              # more than this many (a blurred edge's few rows), when ...
    faint_cap_ratio: float = 0.25   # ... they make it this share of its width there (a dark
    #                                 cap's underside, not the faint edge of a tilted finger)
    faint_inside_ratio: float = 0.4  # or fewer rows, under a first tip whose line ends where
    #                                 the faint silhouette is still this share of the width
    #                                 and narrows from there on (0: never; `_inside_faint_cap`)
    faint_waist_ratio: float = 0.5  # the faint silhouette's cap has begun below this share
    dim_off: float = 0.2            # a tip without a cap line where the finger looks this far
    #                                 (|log| of the width ratio) from a touching one is looked
    dim_noise_ratio: float = 3.0    # for again with pixels changed this many times the noise
    dim_level: float = 4.0          # beside the finger, and at least this much (0–255),
    noise_gap_px: int = 8           # the noise measured from this far beside the crossing
    noise_side_px: int = 24         # over this many columns each side, in the rows
    noise_rows: int = 30            # around the waist (a third of them above it)
    top_rows: int = 8               # rows under the border giving the finger's full width
    min_rows: int = 3               # a finger on the screen is this many rows tall under it
    cross_ratio: float = 0.6        # or this wide a share of its border crossing
    waist_ratio: float = 0.4        # the cap has begun where the width is below this share,
    hourglass_ratio: float = 0.45   # or lowest under this share with the width back to
    hourglass_back: float = 0.9     # this share of it within this many rows above and
    hourglass_rows: int = 25        # below (a cap meeting its mirror wide)
    stem_ratio: float = 0.1         # a waist at the end of a stem narrower than this share
    stem_rows: int = 12             # of the width and this many rows long or more gives way
    stem_tip_ratio: float = 1.3     # to its top where the cap's w² line ends there and the
    #                                 finger looks at most this many touching fingers wide
    rise_ratio: float = 0.15        # the mirror has begun where the width rises by this share,
    soft_rise_ratio: float = 0.06   # or by this share when the cap above gives a w² line
    fit_lo: float = 0.15            # w² is fitted where w/width lies within [fit_lo, fit_hi]
    fit_hi: float = 0.75
    run_slack_px: float = 2.0       # a cap's line over its first run of rows in the band ends
    run_reach_px: float = 4.0       # within this far above or below the run's last row
    refine_up_px: float = 13.0      # the fitted cap end may lie this far above the waist
    #                                 (12 left a line 12.2 rows up unused, the tip 14 mm low
    #                                 at the waist: laptop seed 2's frame 900; 14 put another
    #                                 tip 12.3 mm high)
    refine_down_px: float = 2.0     # ... or this far below it,
    soft_down_px: float = 4.0       # or this far below a soft waist (a cap meeting its mirror
    #                                 wide, mostly hidden: its line ends under the narrowest
    #                                 row; 6 put desktop frames 83 and 86 of eight seeds 5–11
    #                                 mm low)
    neck_rows: int = 20             # a waist this near the border: the fit ends where the cap
    #                                 first stops narrowing (the neck of a faint mirror)
    neck_flat_rows: int = 4         # ... or where its width is held within 1 px this many
    neck_flat_drop: float = 0.12    # rows, reached narrowing by at most this share (0: no test)
    mirror_skip_px: int = 2         # rows under the tip skipped (the tip's own edge)
    mirror_rows_per_width: float = 0.25
    mirror_min_rows: int = 4
    side_near: float = 0.8          # the sides: from this many widths beside the tip ...
    side_far: float = 1.3           # ... to this many
    noise_floor: float = 1.0        # the smallest change beside the finger taken as noise
    shift_px: int = 2               # vertical tolerance of the prediction
    chunk_rows: int = 96            # rows under the border examined first, unless ...
    chunk_slack: int = 16           # ... the row where a touching finger that wide ends is
    #                                 known: then down to this many rows under it, plus the
    chunk_margin: int = 24          # rows the waist must leave below it in a chunk,
    chunk_min_rows: int = 40        # and at least this many
    cap_rows: int = 8               # over this many rows above its end a cap is ...
    cap_ratio: float = 0.65         # ... on average narrower than this share of the width
    edge_level: float = 16.0        # a content edge: rows 2 apart differ by this much (0–255)
    edge_keep: float = 0.3          # ... hidden where the frame keeps less than this share of it
    fill_rows: int = 40             # content between hidden edges this close is behind the finger
    hole_wall_px: int = 9           # unchanged screen enclosed by runs this wide is a hole in
    #                                 the finger (0: none filled), or by runs
    middle_wall_px: int = 3         # this wide (0: none), breaks of a row closed, when it
    middle_rows: int = 14           # covers this many rows of a column in the crossing's
    middle_share: float = 0.3       # middle (this share of its width)
    bridge_px: int = 9              # the finger's width runs across gaps narrower than this
    band_tip_ratio: float = 1.4     # a tip where the finger looks this many touching fingers
    band_rows: int = 4              # wide, with this many rows under it mostly (this share)
    band_share: float = 0.6         # a hidden band's fill, lies under the band: its narrowest
    band_reach_rows: int = 12       # row this near under the fill, if that is nearer a
    band_shift_ratio: float = 0.2   # touching one's width and this near the tip's column
    #                                 (a share of the finger's width; 0 ratio: not looked for)
    end_rows: int = 30              # the silhouette ends at this many empty rows (0: never)
    covered_level: float = 6.0      # pixels darker than the content alone by this much (0–255)
    covered_min_rows: int = 4       # (0: no test), run on at least this many rows under the
    covered_rows: int = 70          # tip (looked at over this many), joined to the silhouette
    covered_above: int = 30         # this far above it, end a cap there when they are at
    covered_share: float = 0.5      # least this share of the finger's width, and it looks
    covered_ratio_lo: float = 0.75  # this many touching fingers wide at their end, at least
    covered_ratio_hi: float = 1.35  # and at most
    side_rows: int = 8              # a piece of change beside the finger, begun this far
    side_ratio: float = 0.1         # above its end and narrower than this share of it, is no
    #                                 mirror (0 rows: none dropped)
    speck_px: int = 3               # changed runs shorter than this along a row are noise
    return_gap_rows: int = 10       # a finger back, under this many rows of a gap under its
    return_ratio: float = 0.75      # waist, at this share of its width and ending in a cap
    #                                 that looks a touching finger wide, is its tip (0 rows: no)
    return_neck_rows: int = 5       # ... or under a waist without a w² line, this many rows
    #                                 narrower than `waist_ratio` of the crossing (0: none)
    rim_ratio: float = 1.3          # a fitted tip where the finger looks this many touching
    rim_rows: int = 8               # fingers wide, with a rim of change running on this many
    rim_step_px: int = 4            # rows under it, moving in by at most this many px a row,
    rim_reach_px: float = 8.0       # gives way to the end of that rim's w² line, this far
    #                                 under the rim's last row at most (0 ratio: never)
    strip_rows: int = 10            # alone in its rows this many rows, in the same columns,
    strip_px: int = 12              # a run this wide that stood beside the finger above is
    #                                 no finger (0 rows: none cleared)
    strip_gap_px: int = 2           # ... across gaps this narrow (0: unbroken runs only)
    cross_full_ratio: float = 0.85  # the finger is at least this share of its crossing wide
    border_gap_ratio: float = 0.75  # a tip at the border: its mirror returns this many
    #                                 crossing widths below it at most
    max_width_ratio: float = 1.6    # a waist where the finger is wider than this many touching
    #                                 fingers is content behind it, not the tip ...
    soft_width_ratio: float = 1.76  # ... unless it is below this and the waists below it are
    #                                 further from a touching finger's width
    neck_ratio: float = 0.6         # a waist where it looks narrower than this many touching
    soft_near_lo: float = 0.85      # fingers gives way to a soft waist above it without a w²
    soft_near_hi: float = 1.3       # line where it looks within this many of one (and, with
    #                                 no line itself, to a faint one: `faint_above_off`)
    neck_mirror_rows: int = 60      # ... unless the silhouette this many rows under it is
    #                                 wide enough to make it look wider (0: not looked at)
    lined_neck_share: float = 0.25  # a soft waist with a line over a neck this share of the
    #                                 width, ending where the finger looks far too narrow but
    #                                 its mirror as wide as a touching one (0: never)


@dataclass(frozen=True)
class SilhouetteTip:
    """Tip (u, v) in image px (sub-pixel), the finger's width above its cap, the mirror test."""

    tip_u_px: float
    tip_v_px: float
    width_px: float
    mirror_contrast: float | None   # change under the tip ÷ beside it (None: not measurable)
    rows: int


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


def _first_waist(on: np.ndarray, counts: np.ndarray, clean: np.ndarray, full: float, lo: int,
                 start_row: int, params: SilhouetteParams, width_ratio: WidthRatio | None,
                 ) -> tuple[int, _Tip] | None:
    """(waist row, its tip) of the first waist where a touching finger could end.

    A waist a little too wide (under `soft_width_ratio`) is kept aside: it is taken instead of
    the first good waist below it when that one is further from a touching finger's width (a
    finger seen at a tilt near the image corner, where the map is least sure of widths, looks
    a little too wide; the next waist, its mirror running off the image, far too narrow).

    A soft waist without a w² line is no tip of its own, but where the finger looks as wide as
    a touching one (`soft_near_lo`..`soft_near_hi`) it is taken instead of the full waist
    below it when the finger looks far too narrow there (under `neck_ratio`): laptop chat-1,
    waists 30–60 rows down a neck of prediction error or of a mirror mostly hidden, 13 mm to
    a failure (6 touches on seeds 0–3 right, none moved wrong; with 0.5, 5 right; with 0.7
    and 0.8..1.3, 7 right but one more failure). Not where the silhouette within
    `neck_mirror_rows` under the full waist is wide enough for the finger to look at least
    `neck_ratio` touching fingers wide: a finger is as wide as its mirror, so the neck is the
    finger's middle, its sides hidden by content of its colour (desktop user 0 on chat-1 at
    the image's left edge, frame 75: a neck a third of the width for 45 rows, its mirror back
    to 0.85 of it; taking the soft waist above put it 43.9 mm high on seed 14 and made it a
    failure on seeds 4 and 10). Under the necks where the soft waist is right the widest row
    was 0–0.44 of the width. A soft waist with a w² line is taken, but over such a neck,
    averaging `lined_neck_share` of the width or more, where the full waist at its end looks
    far too narrow by its own width and within `soft_near_lo`..`soft_near_hi` of a touching
    finger by its mirror's, the full waist is (the same frame 75 on seed 25, 36.0 mm high:
    the neck's top fitted a line; the necks under lines that are right were 0.07–0.16 of the
    width, and without this test 7 reports moved further, 0.3 mm to a failure). A soft
    waist's line may end further under it
    (`soft_down_px`) than a full one's (`refine_down_px`): the cap meets the hidden mirror
    wide."""
    aside: tuple[float, int, _Tip] | None = None
    # Waists from the silhouette without specks; the tip's place from all of it (specks under a
    # tip are mirror, the cap's last rows are narrow runs). Zeros beyond the region lower the
    # first row's mean: a cap already narrow there is a waist at the top row, a tip at the
    # border (measured: edge rows repeated instead, desktop seeds 1 and 2 fail 5 → 7 touches).
    smooth = _smooth_widths(clean)
    held: tuple[int, _Tip] | None = None
    lined: tuple[int, _Tip] | None = None
    for waist, soft in _waists(smooth, full, params):
        tip = _tip_at(on, counts, waist, full, lo, params)
        if tip is None:
            continue
        ratio = _ratio(tip, start_row, width_ratio)
        top = _stem_top(smooth, waist, full, params) if width_ratio is not None else None
        if top is not None:
            # A waist at the end of a thin stem under the cap: the stem is no cap (a round
            # cap is that narrow for a row or two), but a mirror seen through a gap in bright
            # content, or prediction error. Where the cap's line ends at its top and the
            # finger looks as wide as a touching one there, the cap ended there (without the
            # line, laptop seed 16's frame 857: a neck under the tip, 0.28 → 9.7 mm).
            above = _tip_at(on, counts, top, full, lo, params)
            if above is not None and above.fitted and \
                    _ratio(above, start_row, width_ratio) <= params.stem_tip_ratio:
                waist, tip = top, above
                ratio = _ratio(tip, start_row, width_ratio)
        if lined is not None:
            # A soft waist with a line at the top of a neck as wide as the finger's middle,
            # whose end has a mirror as wide as a touching finger: the neck's end is the tip.
            # (A waist moved up a stem can lie above the soft one: no neck between them.)
            if not soft and ratio < params.neck_ratio and waist > lined[0] and \
                    float(smooth[lined[0] + 1: waist + 1].mean()) >= \
                    params.lined_neck_share * full and \
                    params.soft_near_lo <= _mirror_ratio(smooth, waist, tip, start_row, params,
                                                         width_ratio) <= params.soft_near_hi:
                return waist, tip
            return lined
        if soft and not tip.fitted and params.soft_down_px > params.refine_down_px:
            # A cap meeting a mostly hidden mirror wide: its narrowest row is still a fifth of
            # the width or more, and its w² line ends rows under it (laptop user 4 on chat-1,
            # seed 13's frame 899: 2.4 rows; without its line the neck below was taken, 12.4
            # mm low).
            again = _tip_at(on, counts, waist, full, lo,
                            _varied(params, "refine_down_px", params.soft_down_px))
            if again is not None and again.fitted:
                tip = again
                ratio = _ratio(tip, start_row, width_ratio)
        if soft and not tip.fitted:
            # Held for a full waist below it where the finger looks far too narrow: that one
            # lies in a neck under the tip (a mirror mostly hidden, or prediction error), and
            # the rows above it, where its width is measured, are the cap's.
            near = params.soft_near_lo <= ratio <= params.soft_near_hi
            held = (waist, tip) if near else None
            continue
        off = _off(ratio)
        if ratio <= params.max_width_ratio:
            # Unless the mirror under this waist shows the finger wider: a finger is as
            # wide as its mirror, and the neck is then its middle, its sides hidden.
            if held is not None and ratio < params.neck_ratio and \
                    _mirror_ratio(smooth, waist, tip, start_row, params, width_ratio) < \
                    params.neck_ratio:
                return held
            if aside is not None and aside[0] < off:
                return aside[1], aside[2]
            if soft and params.lined_neck_share > 0 and width_ratio is not None:
                lined = waist, tip
                continue
            return waist, tip
        if ratio <= params.soft_width_ratio and (aside is None or off < aside[0]):
            aside = off, waist, tip
    if lined is not None:
        return lined
    return None if aside is None else (aside[1], aside[2])


def _stem_top(smooth: np.ndarray, waist: int, full: float,
              params: SilhouetteParams) -> int | None:
    """The top row of a stem narrower than `stem_ratio` of the width running at least
    `stem_rows` rows down to `waist`, or None."""
    if params.stem_rows <= 0:
        return None
    top = waist
    limit = params.stem_ratio * full
    while top > 0 and smooth[top - 1] < limit:
        top -= 1
    return top if waist - top >= params.stem_rows else None


def _mirror_ratio(smooth: np.ndarray, waist: int, tip: _Tip, start_row: int,
                  params: SilhouetteParams, width_ratio: WidthRatio | None) -> float:
    """How many touching fingers wide the finger looks at `tip`, at least as wide as the
    silhouette's widest row within `neck_mirror_rows` under its waist."""
    below = smooth[waist + 1: waist + 1 + params.neck_mirror_rows]
    width = max(tip.width, float(below.max())) if below.size else tip.width
    return _ratio(_Tip(tip.u, tip.v, width, tip.fitted), start_row, width_ratio)


def _median(values: np.ndarray) -> float:
    """`np.median` of `values` (at least one, none NaN): the same value, at half to two thirds
    of its cost on the few hundred values of a region (its checks dominate there)."""
    flat = values.ravel()
    k = flat.size // 2
    if flat.size % 2:
        return float(np.partition(flat, k)[k])
    # np.median's own mean of the two middle values, for the same rounding.
    return float(np.mean(np.partition(flat, (k - 1, k))[k - 1: k + 1]))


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


def _faint_waist(seen: _Changes, on: np.ndarray, found: tuple[int, _Tip], full: float,
                 lo: int, start_row: int, params: SilhouetteParams,
                 width_ratio: WidthRatio | None) -> tuple[int, _Tip]:
    """`found`, or the waist of the silhouette with its faint continuation below it.

    A dark cap's underside, lit only by the screen, can change the view by less than
    `change_level`: the silhouette ends rows above the tip (laptop, dark fingers on dark
    content: 15–25 rows). Pixels changed by `faint_level`, joined to the silhouette, continue
    it. Their waist is taken when
    - it lies more than `faint_min` rows below the first (near the border a desktop row is
      3–4 mm, and a few rows of faint pixels are the edge's blur or a faint mirror: a tilted
      camera's tip went 5 rows low, 4.4 → 15.7 mm, with 2), or at most that far under a first
      tip whose line ends inside a faint cap (`_inside_faint_cap`), and within `faint_rows` (34:
      a dark finger on black, laptop seed 4's frame 620, ends 32 rows below; with 30 it was
      12 mm high, and seeds 0–3 are the same either way), or
      `faint_far_rows` where the finger is wider at the first waist than `faint_far_ratio`
      touching fingers (a band of content of about its colour across its lower part makes
      that waist, 40–50 rows above the tip: desktop chat-3 and laptop user 9 on chat-1,
      19–26 mm high; 60 rows for every finger also put a laptop tip 13 mm low), or
      `faint_gap_rows` where it is wider than a touching one at a first waist that is a band
      across it (`_band_across`: desktop chat-3 again, the finger 1.18–1.20 wide there), or
      `faint_line_rows` where the first waist has no w² line and the faint one has, looking
      within `dim_off` of a touching finger's width (a very dark finger on black: laptop user
      9, frames 608–610 of seeds 9–11, the faint cap 34–65 rows under the first waist,
      12–25 mm high; it only reaches further, the tests below are the same), or has one where
      the finger looks narrower than `neck_ratio` touching fingers (the same point on seed
      27, frame 615: a line ending 48 rows above the faint one, 0.44 of a touching finger,
      16.4 mm high);
    - the faint silhouette is still a cap at the first waist (`faint_cap_ratio` of the
      finger's width: the faint edge of a finger seen at a tilt is a thin tail, and following
      it put rendered tips 3–4 mm low);
    - and it does not widen on the way down, from the first waist or, where the first tip has
      a w² line, from that line's end (it would have entered the mirror, or a prediction error
      beside the tip), but for `faint_widen_ratio` of the finger's width where the finger
      is too wide at the first waist (the band's faint pixels fill it to a px or two less than
      the rows below: six of those tips 14–30 mm high; 0.06 and 0.08 moved five of the six,
      0.15 also put two others 12–13 mm off), or where the faint silhouette is still
      `faint_gap_ratio` of the finger's width at the first waist: that waist is then a gap of a
      few rows across the cap, content differing from the finger in one channel alone (desktop
      chat-4, frame 280 of seeds 0 and 5, 12.4 mm high; 0.35–0.5 change the same frames of
      seeds 0–3). Where it is narrower there, the tip is a true waist with a faint lobe below
      it (0.08 of the width for every finger put two seed-0 tips 12.3 and 12.5 mm low and
      lost a third).
    Its waist is looked for under `faint_waist_ratio` of the finger's width, not the
    silhouette's `waist_ratio`: the faint cap meets its mirror wider than the changed one
    narrows (laptop user 3 on chat-1, frame 800 of seeds 4 and 5: the cap hidden in a gap of
    content of its colour under the border, its faint silhouette 0.47 of the width at the
    tip, 12.4–13.5 mm high; 0.45 found the tip on seed 5 only, 0.5 and 0.55 on both, and
    none of the three changed another bad frame of seeds 0–5).
    Its cap need not give a w² line: a finger whose lower part matches the content shows its
    cap faintly all the way (laptop chat-1 at image (384, 500), 12–14 mm high on every seed
    while a line was required). The other way round, a faint cap with a line above a first
    waist without one is taken when the finger there is nearer a touching one's width (the
    first waist ended a neck of prediction error: two laptop seed-3 tips 19 and 32 mm low).
    And a first waist with a line stands against a faint one without where the finger looks
    further from a touching one's width (laptop seed 1, frame 860: 12.6 mm low), but for a
    band across the finger (`_band_across`: its line is the band's upper edge). A faint waist
    above a first one with neither line is taken where the first looks narrower than
    `neck_ratio` touching fingers and the faint one within `faint_above_off` of one (taken
    under first waists with a line too, it brought desktop frame 323 of four seeds from 9.2–9.7
    to 3.4–6.3 mm but took five other tips 0.5–3.9 mm further off). And a first waist without
    a line where the faint silhouette is still `faint_mirror_ratio` of the finger's width
    lies inside the faint mirror, at the end of a stem of strong change: the faint waist above
    it with a line, where the mirror begins, is the tip (whatever the widths: both are
    measured over the rows above each waist, and the stem's rows make the first look narrower
    than the cap's do)."""
    waist = found[0]
    faint = seen.change >= params.faint_level
    # The faint silhouette is at most this wide at the waist (the width tested last): most
    # tips stop here, before the components are labelled.
    near = (faint[max(waist - 1, 0): waist + 2] | on[max(waist - 1, 0): waist + 2]).sum(axis=1)
    if float(near.max()) < params.faint_cap_ratio * full:
        return found
    count, found_labels = cv2.connectedComponents(faint.astype(np.uint8), connectivity=8)
    labels: np.ndarray = np.asarray(found_labels)
    joined = np.bincount(labels[on], minlength=count) > 0
    joined[0] = False                   # the background of `faint`
    grown: np.ndarray = joined[labels] | on
    clean = _without_specks(grown, params.speck_px)
    smooth = _smooth_widths(clean)      # the faint silhouette's widths, for the tests below
    deeper = _first_waist(grown, grown.sum(axis=1).astype(np.float64), clean, full, lo,
                          start_row, _varied(params, "waist_ratio", params.faint_waist_ratio),
                          width_ratio)
    tip = found[1]
    ratio = _ratio(tip, start_row, width_ratio)
    if params.faint_above_off > 0 and deeper is not None and width_ratio is not None and \
            deeper[0] < waist and not tip.fitted and ratio < params.neck_ratio and \
            _off(_ratio(deeper[1], start_row, width_ratio)) <= params.faint_above_off:
        # A first waist without a line where the finger looks far narrower than a touching
        # one, under a faint waist where it looks like one: the faint one is the cap's end
        # and the first a neck below it (laptop users 3 and 4 on chat-1's skin band: the cap
        # meets its mirror under half the width, the neck 22–47 rows under it, 10.6–13.2
        # mm off).
        return deeper
    if params.faint_mirror_ratio > 0 and deeper is not None and deeper[0] < waist and \
            deeper[1].fitted and not tip.fitted and \
            smooth[waist] >= params.faint_mirror_ratio * full:
        # A first waist without a line where the faint silhouette is most of the finger's
        # width: that waist is the end of a stem of strong change inside the faint mirror,
        # which widens from the faint waist above, the cap's end (laptop user 4 on chat-1,
        # seed 10's frame 889: a stem 14 rows long, 14.9 mm low; held-out seed 15's frame
        # 579, user 9 on black, 16.5 mm).
        return deeper
    # A first waist the faint silhouette crosses wide may be a band of content across the
    # finger: both tests of that read the strong silhouette's widths and waists.
    strong: _Strong | None = None
    if deeper is not None and width_ratio is not None and \
            (params.faint_stem_ratio > 0 or params.faint_gap_rows > 0) and \
            smooth[waist] >= params.faint_gap_ratio * full:
        widths = _smooth_widths(_without_specks(on, params.speck_px))
        strong = widths, list(_waists(widths, full, params))
    stem = _end_over_stem(strong, grown, smooth, found, deeper, full, lo, start_row, params,
                          width_ratio)
    if stem is not None:
        return stem
    band = _band_across(strong, smooth, found, deeper, full, ratio, start_row, params,
                        width_ratio)
    if deeper is not None and width_ratio is not None and deeper[1].fitted != tip.fitted:
        # Of a waist with a w² line and one without, the one where the finger looks nearer a
        # touching one's width: a faint cap above a neck of prediction error, or a fitted tip
        # above a faint stem of it.
        other = _ratio(deeper[1], start_row, width_ratio)
        if deeper[0] < waist and deeper[1].fitted and _off(other) < _off(ratio):
            return deeper
        if deeper[0] > waist and tip.fitted and not band and _off(other) > _off(ratio):
            return found
    # A finger wider than a touching one at the first waist ends lower than it, if it touches
    # (a band of the finger's colour across it makes the waist): the faint silhouette may
    # carry it further.
    wide = ratio > params.faint_far_ratio
    reach = params.faint_far_rows if wide else params.faint_rows
    if band:
        reach = max(reach, params.faint_gap_rows)
    # A faint round cap as wide as a touching finger's, under a first waist that is no cap's
    # end (no w² line, or one where the finger is far too narrow for a touch), may lie
    # further: a very dark finger on black shows its cap's lower half only faintly (laptop
    # user 9, 34–65 rows under the silhouette's end, 12–25 mm high).
    if params.faint_line_rows > 0 and deeper is not None and deeper[1].fitted and \
            (not tip.fitted or ratio < params.neck_ratio) and width_ratio is not None and \
            _off(_ratio(deeper[1], start_row, width_ratio)) <= params.dim_off:
        reach = max(reach, params.faint_line_rows)
    if deeper is None or deeper[0] > waist + reach or not (
            waist + params.faint_min < deeper[0] or
            _inside_faint_cap(smooth, found, deeper, full, ratio, start_row, params,
                              width_ratio)):
        return found
    gap = smooth[waist] >= params.faint_gap_ratio * full
    widen = params.faint_widen_ratio * full if wide or gap else 0.0
    if smooth[waist] < params.faint_cap_ratio * full or \
            (deeper[0] > waist and  # a faint waist at the first one's row (`_inside_faint_cap`)
             smooth[waist + 1: deeper[0] + 1].max() > smooth[waist] + widen):
        return found
    # Under a first tip with a line the widths are compared from the cap's end, above the
    # waist: a faint silhouette widening there is the mirror beginning, and its waist lower
    # down a narrowing of the mirror over the content (desktop chat-4, seed 16's frame 332:
    # 8 rows low, 15.8 mm).
    top = min(int(np.ceil(tip.v)), waist) if params.faint_from_tip and tip.fitted else waist
    if top < waist and smooth[top + 1: deeper[0] + 1].max() > smooth[top] + widen:
        return found
    return deeper


# The strong silhouette's smoothed widths and its waists (row, soft), top down.
_Strong = tuple[np.ndarray, list[tuple[int, bool]]]


def _end_over_stem(strong: _Strong | None, grown: np.ndarray, smooth: np.ndarray,
                   found: tuple[int, _Tip], deeper: tuple[int, _Tip] | None, full: float,
                   lo: int, start_row: int, params: SilhouetteParams,
                   width_ratio: WidthRatio | None) -> tuple[int, _Tip] | None:
    """The finger's own end under a band of content across it, when the faint waist `deeper`
    lies further down a stem of prediction error; or None.

    As in `_band_across`, the faint silhouette (`grown`, its widths `smooth`) crosses the first
    waist at `faint_gap_ratio` of the finger's width (`strong` is None where it does not), and
    the finger comes back strongly under it (the silhouette's widths in `strong` at
    `waist_ratio` of the width) to a waist of its own, the faint
    silhouette not widening on the way (by more than `faint_widen_ratio` of the width). But
    the faint silhouette runs on under that end as a stem narrower than `faint_stem_ratio` of
    the width for `faint_stem_rows` rows or more, down to the faint waist: the end is the tip,
    placed and measured on the faint silhouette, where the finger looks at least `neck_ratio`
    touching fingers wide there. Laptop user 5 on chat-1 touching (212.5, 120) mm, seed 31's
    frame 927: a band 25 rows above the tip, the finger 0.79 touching fingers wide there, its
    lower part 0.44 of the width, the stem 0.19 of it and 24 rows long, 21.2 mm low. A shorter
    stem is a dark cap's faint last rows (laptop user 9 on black, 5–9 rows on the three looked
    at: with any stem, 21 tips went 0.6–2.4 mm further off, while desktop chat-4 at (130, 120)
    mm, 7 rows on seed 0, came up to 2.4 mm nearer on 22 seeds); without the stem (any end
    under a band), 194 reports moved, twenty of them to 10–16 mm off."""
    waist = found[0]
    if params.faint_stem_ratio <= 0 or strong is None or deeper is None or width_ratio is None:
        return None
    widths, waists = strong
    # Soft waists are wiggles of the width inside the finger's lower part.
    ends = [row for row, soft in waists
            if not soft and waist + params.faint_min < row < deeper[0] - params.faint_min]
    if not ends:
        return None
    end = ends[0]
    if deeper[0] - end < params.faint_stem_rows or \
            float(widths[waist + 1: end + 1].max()) < params.waist_ratio * full or \
            float(smooth[waist + 1: end + 1].max()) > \
            smooth[waist] + params.faint_widen_ratio * full or \
            float(smooth[end + params.faint_min: deeper[0] + 1].max()) > \
            params.faint_stem_ratio * full:
        return None
    tip = _tip_at(grown, grown.sum(axis=1).astype(np.float64), end, full, lo, params)
    if tip is None or _ratio(tip, start_row, width_ratio) < params.neck_ratio:
        return None
    return end, tip


def _band_across(strong: _Strong | None, smooth: np.ndarray, found: tuple[int, _Tip],
                 deeper: tuple[int, _Tip] | None, full: float, ratio: float, start_row: int,
                 params: SilhouetteParams, width_ratio: WidthRatio | None) -> bool:
    """Whether the first waist `found`, where the finger looks `ratio` touching fingers wide,
    is a band of content across the finger and the faint waist `deeper` its cap's end.

    It is where the finger looks wider than a touching one there, the faint silhouette
    (`smooth`) still crosses it at `faint_gap_ratio` of the finger's width (`strong` is None
    where it does not), the finger comes back strongly under it (the silhouette's widths in
    `strong` again at that share of the width) and ends
    within `faint_min` rows of the faint waist, and the faint waist looks at least
    `neck_ratio` touching fingers wide. Desktop user 0 on chat-3 touching (145, 105) mm, frame
    264 of seed 27 and 263 of seed 30: the band 46 rows above the tip, the finger 1.18 and 1.20
    touching fingers wide there (seed 27's under `faint_far_ratio`; seed 30's with a line,
    which stood against the faint waist without one), the faint silhouette 0.6 of its width,
    the finger's lower part half its width and ending a row above the faint waist, 22.6 and
    22.9 mm high. Under a first waist narrower than a touching finger (laptop user 5 on
    chat-1, frame 927 of seeds 3, 23 and 28; desktop chat-3 at (175, 105) mm, seeds 7, 25 and
    26), or over a faint stem of prediction error under the finger's end, it is not a band:
    with the longer reach alone, six tips at those points went 0.8–18.5 mm further off."""
    if params.faint_gap_rows <= 0 or strong is None or deeper is None or \
            width_ratio is None or ratio <= 1.0 or deeper[0] <= found[0] + params.faint_min or \
            _ratio(deeper[1], start_row, width_ratio) < params.neck_ratio:
        return False
    widths, waists = strong
    lobe = widths[found[0] + 1: deeper[0] + 1]
    if lobe.size == 0 or float(lobe.max()) < params.faint_gap_ratio * full:
        return False
    return any(abs(row - deeper[0]) <= params.faint_min
               for row, _ in waists if row > found[0])


def _inside_faint_cap(smooth: np.ndarray, found: tuple[int, _Tip], deeper: tuple[int, _Tip],
                      full: float, ratio: float, start_row: int, params: SilhouetteParams,
                      width_ratio: WidthRatio | None) -> bool:
    """Whether a first tip's w² line ends inside a faint cap that goes on to the faint waist
    `deeper` (at most `faint_min` rows under the first waist, the rows a blurred edge takes).

    A dark cap over content of nearly its colour loses its sides first: its strong change
    narrows faster than the cap, and its line ends rows above the true tip (laptop chat-1:
    user 2 at (384, 500) in the image, 6–10 rows high on every seed, and user 9 at two points
    beside it). There the faint silhouette is still `faint_inside_ratio` of the finger's width
    at the line's end and narrows row by row to the faint waist, whose own line ends more than
    `faint_min` rows lower where the finger looks nearer a touching one's width. A blurred
    edge or a faint mirror under a right tip is narrower there (desktop chat-1 near the
    border: 0.41–0.49 of the width) or widens on the way down."""
    waist, tip = found
    if params.faint_inside_ratio <= 0 or width_ratio is None or not tip.fitted or \
            not deeper[1].fitted or deeper[0] < waist or \
            deeper[1].v - tip.v <= params.faint_min:
        return False
    end = int(tip.v)
    return smooth[min(end, waist)] >= params.faint_inside_ratio * full and \
        bool(np.all(np.diff(smooth[end: deeper[0] + 1]) <= 0)) and \
        _off(_ratio(deeper[1], start_row, width_ratio)) < _off(ratio)


def _dim_waist(seen: _Changes, on: np.ndarray, first_waist: tuple[int, _Tip],
               found: tuple[int, _Tip], full: float, lo: int, start_row: int,
               params: SilhouetteParams, width_ratio: WidthRatio | None,
               noise_at: Callable[[int], float | None]) -> tuple[int, _Tip]:
    """`found`, or the faint waist below `first_waist` of pixels changed less than
    `faint_level` but well above the noise beside the finger (`noise_at(waist)`).

    A tip without a w² line where the finger looks far from a touching one's width (`dim_off`)
    may be no cap's end: a finger of about the content's colour changes it by less than
    `faint_level` over most of its cap (laptop user 5 on chat-1, seed 3's frame 927: only the
    cap's lower lobe and its side showed, its tip 23 mm high and 0.70 of a touching finger's
    width). Where the screen beside the finger is quiet, its change beside the crossing
    (`noise_gap_px` off, `noise_side_px` wide, over `noise_rows` rows round its waist) gives
    the level that still shows the cap: `dim_noise_ratio` times its median, at least
    `dim_level`. The faint silhouette is grown again from the first waist at that level, and
    its waist is taken when it lies lower and the finger looks nearer a touching one's width
    there. A tip with a line, or with a plausible width, stays: a dimmer level also joins
    caps to prediction errors and faint mirrors below them (seeds 0–5: looking again at every
    tip, 25 touches went wrong, 17 of them 12–19 mm low; at every tip without a line, 1, 12.2
    mm low where the finger looked further from a touching one's width; without `dim_off`, a
    desktop tip on chat-3 went from 0.1 to 7–8 mm low)."""
    if found[1].fitted or width_ratio is None:
        return found
    off = _off(_ratio(found[1], start_row, width_ratio))
    if off <= params.dim_off:
        return found
    noise = noise_at(found[0])
    level = params.faint_level if noise is None else max(params.dim_level,
                                                         params.dim_noise_ratio * noise)
    if level >= params.faint_level:
        return found                    # the screen beside it is no quieter
    dim = _faint_waist(seen, on, first_waist, full, lo, start_row,
                       replace(params, faint_level=level), width_ratio)
    if dim[0] <= found[0] or \
            _off(_ratio(dim[1], start_row, width_ratio)) >= off:
        return found
    return dim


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
    frames alone change on seeds 0–7."""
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


def _silhouette_end(counts: np.ndarray, end_rows: int) -> int | None:
    """The first row of the first run of `end_rows` empty rows under the top one, or None."""
    if end_rows <= 0 or counts.size <= end_rows:
        return None
    empty = np.concatenate([[0], np.cumsum(counts[1:] == 0)])
    runs = np.flatnonzero(empty[end_rows:] - empty[:-end_rows] == end_rows)
    return None if runs.size == 0 else int(runs[0]) + 1


def _run_ends(mask: np.ndarray) -> np.ndarray:
    """Per column of `mask` (each with a set pixel), the last row of its first run."""
    first = np.argmax(mask, axis=0)
    rows = np.arange(mask.shape[0])[:, None]
    after = (rows >= first[None, :]) & ~mask
    ends: np.ndarray = np.where(after.any(axis=0), np.argmax(after, axis=0) - 1,
                                mask.shape[0] - 1)
    return ends


def _noise_beside(image: np.ndarray, expect: ExpectFn, columns: tuple[int, int], waist_v: int,
                  params: SilhouetteParams) -> float | None:
    """The median change of the screen beside the crossing `columns` (lo, hi) in the rows
    round image row `waist_v`, or None where neither side is in the image."""
    height, width = image.shape[:2]
    above = params.noise_rows // 3
    v0, v1 = max(waist_v - above, 0), min(waist_v + params.noise_rows - above, height)
    lo, hi = columns
    sides = []
    for u0, u1 in ((lo - params.noise_gap_px - params.noise_side_px, lo - params.noise_gap_px),
                   (hi + params.noise_gap_px, hi + params.noise_gap_px + params.noise_side_px)):
        u0, u1 = max(u0, 0), min(u1, width)
        if u1 - u0 >= 4 and v1 - v0 >= 8:      # else too little of it to measure
            sides.append(change_map(image, expect, v0, v1, u0, u1, params.shift_px).ravel())
    return _median(np.concatenate(sides)) if sides else None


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


_MEAN3 = np.full((1, 3), 1.0 / 3.0, np.float32)


def change_map(image: np.ndarray, expect: ExpectFn, v0: int, v1: int, u0: int, u1: int,
               shift_px: int) -> np.ndarray:
    """|frame − predicted empty| (mean over channels, blurred) in rows v0:v1, columns u0:u1.

    The prediction is placed to within a pixel or two: a pixel is changed only when it differs
    from the prediction at every vertical shift up to `shift_px` (content edges seen at grazing
    angles are then not changes; the finger, which hides the content, is)."""
    region = image[v0:v1, u0:u1].astype(np.float32)
    return _change(region, _expected(expect, image.shape[0], v0, v1, u0, u1, shift_px),
                   shift_px)


def _expected(expect: ExpectFn, height: int, v0: int, v1: int, u0: int, u1: int,
              shift_px: int) -> np.ndarray:
    """The predicted empty screen in rows v0 − shift_px : v1 + shift_px (rows beyond the
    image repeat its edge rows)."""
    top, bottom = max(v0 - shift_px, 0), min(v1 + shift_px, height)
    empty = expect(top, bottom, u0, u1)
    return np.concatenate([np.repeat(empty[:1], shift_px - (v0 - top), axis=0), empty,
                           np.repeat(empty[-1:], shift_px - (bottom - v1), axis=0)])


def _change(region: np.ndarray, empty: np.ndarray, shift_px: int) -> np.ndarray:
    change: np.ndarray | None = None
    for d in range(2 * shift_px + 1):
        diff = cv2.transform(cv2.absdiff(region, empty[d: d + region.shape[0]]), _MEAN3)
        change = diff if change is None else cv2.min(change, diff)
    assert change is not None
    result: np.ndarray = cv2.GaussianBlur(change, (0, 0), 1.0)
    return result


_BLUR_RADIUS = 4     # rows of context GaussianBlur(σ = 1) takes on float images (9 taps)


@dataclass(frozen=True, eq=False)
class _Changes:
    """The change from the prediction in rows v0:v1, columns u0:u1, with what it came from:
    the frame's region and the prediction (`shift_px` rows more either side)."""

    v0: int
    v1: int
    region: np.ndarray      # (v1 − v0, u1 − u0, 3) float32
    empty: np.ndarray       # (v1 − v0 + 2·shift_px, u1 − u0, 3) float32
    change: np.ndarray      # (v1 − v0, u1 − u0) float32

    @staticmethod
    def of(image: np.ndarray, expect: ExpectFn, v0: int, v1: int, u0: int, u1: int,
           shift_px: int, previous: _Changes | None = None) -> _Changes:
        """The changes in rows v0:v1; those of `previous` (rows v0:v, v < v1) are extended
        rather than made again: only the new rows are predicted, and the blur is redone over
        the rows it reaches across the seam, so the result is the same as made at once."""
        height = image.shape[0]
        if previous is None or previous.v0 != v0 or not previous.v1 < v1 <= height:
            region = image[v0:v1, u0:u1].astype(np.float32)
            empty = _expected(expect, height, v0, v1, u0, u1, shift_px)
            return _Changes(v0, v1, region, empty, _change(region, empty, shift_px))
        old, s = previous.v1, shift_px
        # The prediction of rows old:v1 + s (within the image) joins the previous one's real
        # rows v0 − s : old; rows beyond the image repeat its last.
        top = min(old + s, height)
        known = previous.empty[: top - (v0 - s)]
        bottom = min(v1 + s, height)
        fresh = expect(top, bottom, u0, u1) if bottom > top else known[:0]
        empty = np.concatenate([known, fresh])
        empty = np.concatenate([empty, np.repeat(empty[-1:], (v1 + s) - bottom, axis=0)])
        region = np.concatenate([previous.region, image[old:v1, u0:u1].astype(np.float32)])
        # Rows from `redo` on are blurred again, from unblurred changes `2 · radius` rows up.
        redo = max(old - _BLUR_RADIUS, v0)
        first = max(redo - _BLUR_RADIUS, v0)
        piece = _change(region[first - v0:], empty[first - v0:], s)[redo - first:]
        change = np.concatenate([previous.change[: redo - v0], piece])
        return _Changes(v0, v1, region, empty, change)


def _silhouette(seen: _Changes, params: SilhouetteParams) -> tuple[np.ndarray, np.ndarray]:
    """The finger's pixels in the rows of `seen`: changed from the prediction, or in a band of
    content between two of its edges that the frame no longer shows.

    Content of the finger's colour behind it (at grazing angles a horizontal band) leaves no
    change there, but the finger still hides the band's top and bottom edges: rows of the
    prediction two apart differ by `edge_level`, the frame's (within `shift_px` rows) by less
    than `edge_keep` of that. Between two such hidden edges of a column at most `fill_rows`
    apart, the finger covers the content. Thin pieces beside the finger, not joined to it,
    are dropped below its end (`_without_side_pieces`). Changed runs shorter than `speck_px`
    along a row are dropped from the second mask returned."""
    on: np.ndarray = seen.change >= params.change_level
    if params.fill_rows > 0 and seen.region.shape[0] >= 3:
        on = _fill_hidden_bands(on, seen.region, seen.empty, params)
    if params.hole_wall_px > 0:
        on = _fill_holes(on, params.hole_wall_px)
    if params.middle_wall_px > 0:
        on = _fill_middle_holes(on, params.middle_wall_px, params.middle_rows,
                                params.middle_share)
    if params.side_rows > 0:
        on = _without_side_pieces(on, params)
    if params.strip_rows > 0:
        on = _without_strips(on, params)
    return on, _without_specks(on, params.speck_px)


def _runs(row: np.ndarray) -> np.ndarray:
    """(k, 2) the first and last columns of each run of set pixels in a (bool) row."""
    edges = np.flatnonzero(np.diff(np.concatenate([[False], row, [False]]).astype(np.int8)))
    runs: np.ndarray = edges.reshape(-1, 2) - np.array([0, 1])
    return runs


def _without_strips(on: np.ndarray, params: SilhouetteParams) -> np.ndarray:
    """`on` without the rows where it is only a strip that stood beside the finger above.

    A line a few pixels wide (of prediction error, or a band's fill) can run beside the cap and
    on under its end, the only change there for many rows (laptop user 3 on chat-1, seed 9's
    frame 825: 8 px for 18 rows under the cap; the waist was taken at the line's end, 14.2 mm
    low). A cap narrows to its end and a mirror widens from it; neither keeps the same columns
    that long, nor begins beside another run of the finger. Rows of one run of at most
    `strip_px`, within a pixel of the same columns for at least `strip_rows` rows, whose
    columns the row above holds apart from the rest of the finger (an unchanged gap between),
    are cleared. The run may be broken along its length by gaps of up to `strip_gap_px`
    columns: two lines of prediction error side by side (the same point on seeds 29 and 26,
    frames 825 and 823: lines of 3 and 2 px 1 px apart, and of 1 and 6 px 2 px apart, alone for
    11 rows under the cap's end; under them a blob of prediction error beside the tip, and a
    w² line through the cap's rows and the blob's put the tip at the blob's end, 14.0 mm low)."""
    joined = _close_gaps(on, params.strip_gap_px)
    count = joined.sum(axis=1)
    # A row is one run (its gaps closed) when its first and last set columns span its count.
    first = np.argmax(joined, axis=1)
    last = on.shape[1] - 1 - np.argmax(joined[:, ::-1], axis=1)
    single = ((count > 0) & (count <= params.strip_px) & (last - first + 1 == count)).tolist()
    first_u, last_u = first.tolist(), last.tolist()
    kept = on
    n = on.shape[0]
    r = 1
    while r < n:
        if not single[r]:
            r += 1
            continue
        a, b = first_u[r], last_u[r]
        end = r + 1
        while end < n and single[end] and abs(first_u[end] - a) <= 1 and \
                abs(last_u[end] - b) <= 1:
            end += 1
        if end - r >= params.strip_rows:
            above = _runs(joined[r - 1])
            beside = [run for run in above if run[0] <= a + 1 and run[1] >= b - 1]
            if len(above) >= 2 and beside and beside[0][1] - beside[0][0] <= b - a + 2:
                if kept is on:
                    kept = on.copy()
                kept[r:end] = False
        r = end
    return kept


def _close_gaps(on: np.ndarray, gap_px: int) -> np.ndarray:
    """`on` with the unset gaps of at most `gap_px` columns between two set pixels of a row
    set (0: `on` itself)."""
    if gap_px <= 0:
        return on
    closed = on.copy()
    for width in range(1, gap_px + 1):
        # A gap of `width` columns: set on both sides of it.
        both = on[:, : -width - 1] & on[:, width + 1:]
        for k in range(1, width + 1):
            closed[:, k: k + both.shape[1]] |= both
    return closed


def _without_side_pieces(on: np.ndarray, params: SilhouetteParams) -> np.ndarray:
    """`on` without, below the finger's last row, the thin pieces beside it.

    The finger is the changes joined to the region's top row. A touching tip's mirror begins
    at the tip and a hovering one's below it, so a piece not joined to the finger that begins
    more than `side_rows` above its last row is no mirror; on average narrower than
    `side_ratio` of the finger's width it is a line of prediction error along a content edge
    (laptop chat-1, user 9, frame 1249 of seed 4: under a dark cap on white, whose mirror does
    not show, such a line 10 px wide ran on 50 rows below the cap's end, and the tip went down
    with it, 12.4 mm low). Only its rows below the finger's end are dropped; those above it
    count with the cap's rows as before. A wide piece is the cap itself, cut off from the
    finger where the finger's middle matches the content (frame 1192 of seed 2)."""
    count, labels = cv2.connectedComponents(on.view(np.uint8), connectivity=8)
    if count <= 2:
        return on
    finger = np.flatnonzero(np.bincount(labels[0], minlength=count)[1:]) + 1
    if finger.size == 0:
        return on
    _, end = _row_span(labels == finger[0] if finger.size == 1 else np.isin(labels, finger))
    cut = end - params.side_rows
    if end + 1 >= on.shape[0] or cut <= 0:
        return on
    below = np.bincount(labels[end + 1:].ravel(), minlength=count) > 0
    below[0] = False
    full = float(on[: params.top_rows].sum(axis=1).max())
    kept = on
    for piece in np.flatnonzero(below):
        if not (labels[:cut] == piece).any():
            continue                    # begun under the finger's end, or at most `side_rows`
        mask = labels == piece          # above it
        top, bottom = _row_span(mask)
        if np.count_nonzero(mask) < params.side_ratio * full * (bottom - top + 1):
            if kept is on:
                kept = on.copy()
            kept[end + 1:] &= ~mask[end + 1:]
    return kept


def _row_span(mask: np.ndarray) -> tuple[int, int]:
    """The first and last rows of a (bool) mask holding any of it."""
    rows = np.flatnonzero(cv2.reduce(mask.view(np.uint8), 1, cv2.REDUCE_MAX))
    return int(rows[0]), int(rows[-1])


def _fill_holes(on: np.ndarray, wall_px: int) -> np.ndarray:
    """`on` with its holes set: the unchanged pixels enclosed by its runs at least `wall_px`
    long along a row.

    Where the finger's middle matches the content behind it the silhouette has a hole, and its
    width dips there as at a cap (laptop chat-1, user 5: a tip 49–53 mm high). Thinner runs do
    not enclose: band fill makes lines of a few pixels beside a touching tip, which would close
    the notches between its cap and its mirror (measured on seeds 0–3: with every run a wall,
    20 more failures; with walls of 5 px, 2 touches 73 mm off)."""
    holes = _enclosed(on.astype(np.uint8), wall_px)
    if not holes.any():
        return on
    filled: np.ndarray = on | holes.astype(bool)
    return filled


def _fill_middle_holes(on: np.ndarray, wall_px: int, rows: int, share: float) -> np.ndarray:
    """`on` with the holes set that thinner walls (runs of `wall_px`, after breaks of a row in
    them are closed) enclose, where a hole covers `rows` rows of a column in the middle `share`
    of the region's width.

    Where the nail matches the content the finger's side beside it can be 2–4 px and broken
    for a row (laptop chat-1, user 5: tips 49 and 54 mm high on seeds 3 and 4). Thin walls
    anywhere would close the notches beside a touching tip (`_fill_holes`), and the two
    notches join under the tip where its neck is thinner than the walls: that hole crosses the
    middle only over the neck's few rows (measured on seeds 0–3 with walls of 4 px: with 8
    rows one dark finger looked wider and passed for a hover; with 14 no frame changed but the
    one fixed. Walls of 3 px change the same frames, and an odd length keeps the opening from
    shifting the walls by a pixel)."""
    n = on.shape[1]
    half = share * n / 2.0
    a, b = int(n / 2.0 - half), int(np.ceil(n / 2.0 + half)) + 1
    mask = on.astype(np.uint8)
    closed = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 1), np.uint8))
    holes = _enclosed(closed, wall_px)
    if not holes.any():
        return on
    count, labels = cv2.connectedComponents(holes, connectivity=4)
    middle = labels[:, a:b]
    cols = middle.shape[1]
    # Per hole, its pixels in each middle column; a hole is kept by its tallest column.
    per_column = np.bincount((middle * cols + np.arange(cols)).ravel(), minlength=count * cols)
    keep = per_column.reshape(count, cols).max(axis=1) >= rows
    keep[0] = False                     # the label of everything but the holes
    if not keep.any():
        return on
    filled: np.ndarray = on | keep[labels]
    return filled


def _enclosed(mask: np.ndarray, wall_px: int) -> np.ndarray:
    """(uint8 0/1) the pixels enclosed by the runs of `mask` (uint8 0/1) at least `wall_px`
    long along a row (with the shorter runs among them)."""
    # Runs touching the region's sides are measured like the others (not continued beyond it).
    walls = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((1, wall_px), np.uint8),
                             borderType=cv2.BORDER_CONSTANT, borderValue=0)
    # The unchanged pixels the screen beside the region reaches (a frame of them round it,
    # flooded 4-connected) are open; the rest are holes.
    unchanged = cv2.copyMakeBorder(1 - walls, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=1)
    cv2.floodFill(unchanged, None, (0, 0), 0, flags=4)
    holes: np.ndarray = unchanged[1:-1, 1:-1]
    return holes


def _without_specks(mask: np.ndarray, speck_px: int) -> np.ndarray:
    """`mask` without runs shorter than `speck_px` along a row: noise (the prediction's error
    where a faint mirror lifts the change to the level), not the finger."""
    if speck_px <= 1:
        return mask
    opened: np.ndarray = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN,
                                          np.ones((1, speck_px), np.uint8)).astype(bool)
    return opened


def _smooth_widths(mask: np.ndarray) -> np.ndarray:
    """The mask's width per row, a 3-row mean (zeros beyond its first and last rows)."""
    smooth: np.ndarray = np.convolve(mask.sum(axis=1), np.ones(3) / 3.0, mode="same")
    return smooth


def _fill_hidden_bands(on: np.ndarray, region: np.ndarray, empty: np.ndarray,
                       params: SilhouetteParams) -> np.ndarray:
    """`on` with the content between two hidden edges of a column (≤ `fill_rows` apart) set."""
    s, n = params.shift_px, region.shape[0]
    # Rows −1 .. n of the region (the prediction has `shift_px` rows either side).
    pred = empty[s - 1: s + n + 1] if s >= 1 else np.concatenate([empty[:1], empty, empty[-1:]])
    step_pred = _vertical_step(pred)
    # Only columns with two content edges can be filled (most have none): the frame's steps
    # are measured there alone (each column on its own).
    edges = step_pred >= params.edge_level
    cols = np.flatnonzero(np.count_nonzero(edges, axis=0) >= 2)
    if cols.size == 0:
        return on
    picked = region.take(cols, axis=1)     # C order: cv2 copies a strided one slowly
    seen = np.concatenate([picked[:1], picked, picked[-1:]])
    step_seen = cv2.dilate(_vertical_step(seen), np.ones((2 * s + 1, 1), np.uint8))
    hidden = edges[:, cols] & (step_seen <= params.edge_keep * step_pred[:, cols])
    # The frame's rows end with the region (its last row repeated), the prediction's do not:
    # in the last `shift_px` + 1 rows every content edge would look hidden, and a band be
    # filled down to the region's end, which depends on how many rows were taken.
    hidden[max(n - s - 1, 0):] = False
    keep = np.count_nonzero(hidden, axis=0) >= 2
    if not keep.any():
        return on
    cols, hidden = cols[keep], hidden[:, keep]
    # Per pixel, the nearest hidden edge of its column at or above it and at or below it.
    rows = np.arange(n)[:, None]
    above = np.maximum.accumulate(np.where(hidden, rows, -(10 ** 6)), axis=0)
    below = np.minimum.accumulate(np.where(hidden, rows, 10 ** 6)[::-1], axis=0)[::-1]
    gap = below - above
    inside = (gap >= 2) & (gap <= params.fill_rows)   # strictly between two hidden edges
    # ... and the two edge rows themselves.
    next_inside, last_inside = np.zeros_like(inside), np.zeros_like(inside)
    next_inside[:-1], last_inside[1:] = inside[1:], inside[:-1]
    filled = on.copy()
    filled[:, cols] |= inside | (hidden & (next_inside | last_inside))
    return filled


def _vertical_step(rows: np.ndarray) -> np.ndarray:
    """|row r+1 − row r−1| (mean over channels) for the rows between the first and last."""
    step: np.ndarray = cv2.transform(cv2.absdiff(rows[2:], rows[:-2]), _MEAN3)
    return step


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
