"""A cap followed on below the silhouette's end by its fainter changes (`_faint_waist`), and by
dimmer ones still where the screen beside it is quiet (`_dim_waist`): a dark cap's underside, lit
only by the screen, changes the view less than the finger's sides."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import cv2
import numpy as np

from hapticchat.touch.best.screen_model import ExpectFn
from hapticchat.touch.best.silhouette.cap import _off, _ratio, _tip_at, _varied, _waists
from hapticchat.touch.best.silhouette.changes import _Changes, _median, change_map
from hapticchat.touch.best.silhouette.mask import _smooth_widths, _without_specks
from hapticchat.touch.best.silhouette.params import SilhouetteParams, WidthRatio, _Tip
from hapticchat.touch.best.silhouette.waist import _first_waist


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
      lost a third). Nor does it count where the finger is wider than `faint_far_ratio`
      touching fingers at the first waist and the faint waist has a line, looking within
      `dim_off` of a touching finger's width: the faint silhouette widened and closed again,
      a cap (a mirror widens on; over seeds 0–39 this moved one tip 20.1 mm nearer and two
      2.4–2.6 mm further).
    Nor is a first waist where the finger already looks narrower than `faint_narrow_ratio`
    touching fingers carried down to a faint waist where it looks narrower still (a touching
    tip lower down would look wider): over seeds 0–36 and the tilts, 48 reports nearer (179 mm
    in all, 3 failures made touches) and 36 further (34 mm, none by more than 2.4 mm); 0.8
    moved 7 more nearer (18 mm) and 18 more further (13 mm); 0.7, on the frames 0.8 moved,
    27 nearer (65 mm) and 26 further (24 mm).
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
    if params.faint_narrow_ratio > 0 and width_ratio is not None and \
            ratio < params.faint_narrow_ratio and \
            _ratio(deeper[1], start_row, width_ratio) < ratio:
        # A touching finger's tip lower down would look wider, not narrower: the faint
        # silhouette under a finger already too narrow is its mirror or prediction error
        # (desktop user 0 on chat-1 at (220, 180) mm, frame 86 of seeds 2, 13 and 24: 13 rows
        # down a faint lobe, 10.9–11.9 → 3.2 mm; laptop user 7 on black at 180 mm down: three
        # failures → 1.9–2.7 mm).
        return found
    if smooth[waist] < params.faint_cap_ratio * full:
        return found
    if wide and deeper[1].fitted and width_ratio is not None and \
            _off(_ratio(deeper[1], start_row, width_ratio)) <= params.dim_off:
        # A finger too wide at its first tip whose faint silhouette widens under it, then
        # closes to a round end with a line where the finger looks a touching one's width:
        # the cap's sides lay over content of its colour; a mirror would widen on under the
        # contact (desktop user 0 on chat-3 at (145, 105) mm, seed 39's frame 260: the strong
        # silhouette a wedge, the tip 43 rows and 20.9 mm high).
        return deeper
    gap = smooth[waist] >= params.faint_gap_ratio * full
    widen = params.faint_widen_ratio * full if wide or gap else 0.0
    if deeper[0] > waist and \
            smooth[waist + 1: deeper[0] + 1].max() > smooth[waist] + widen:
        return found                # (a faint waist at the first one's row: `_inside_faint_cap`)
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
