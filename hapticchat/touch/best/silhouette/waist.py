"""The first waist where a touching finger could end (`_first_waist`): waists a little too wide
kept aside, necks far too narrow and thin stems under the cap given way to the cap's end."""

from __future__ import annotations

import numpy as np

from hapticchat.touch.best.silhouette.cap import _off, _ratio, _tip_at, _varied, _waists
from hapticchat.touch.best.silhouette.mask import _smooth_widths
from hapticchat.touch.best.silhouette.params import SilhouetteParams, WidthRatio, _Tip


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
