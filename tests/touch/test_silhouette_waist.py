"""The first waist and the cap's w² line on drawn silhouettes and change maps: necks, stems, soft
waists and the rows the line is fitted over; numbers asserted."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hapticchat.touch.best.silhouette import SilhouetteParams, WidthRatio
from hapticchat.touch.best.silhouette.cap import _refine
from hapticchat.touch.best.silhouette.mask import _without_specks
from hapticchat.touch.best.silhouette.params import _Tip
from hapticchat.touch.best.silhouette.waist import _first_waist
from touch.silhouette_scenes import (
    RADIUS,
    as_wide_as_touching,
    draw_mirror,
    drawn_finger_change,
    drawn_first_waist,
    touching_60px,
)


def test_a_neck_under_a_tip_near_the_border_widening_a_px_a_row_does_not_carry_it_down() -> None:
    """Widths drawn directly (desktop seed 4's frame 112): a finger 47 px wide whose cap narrows
    to its tip at row 10, just under the border; under it a faint mirror's neck 15 px wide
    widens a pixel a row to 18 and narrows again to the waist at row 20, where the mirror proper
    begins. The cap's line ends by the neck's first rows. Each row is within a pixel of the
    one before it, so a test against the row before carried the fit down the whole neck, to a
    tip 10 rows low; the fit stops where the neck is 2 px wider than its narrowest."""
    widths = np.array([47, 46, 45, 43, 40, 37, 33, 32, 26, 19, 15, 15, 16, 17, 18, 18, 16, 15,
                       15, 14, 6, 21, 27, 35, 37, 40, 44, 45, 45, 45], np.float64)
    tip = _refine(widths, 20, 47.0, SilhouetteParams())
    assert tip is not None and 9.0 <= tip <= 13.0, tip


def test_a_neck_holding_its_width_under_a_tip_near_the_border_does_not_carry_it_down() -> None:
    """Widths drawn directly (desktop seed 2's frame 126): the crossing makes the finger 45 px
    wide; its cap narrows gradually to 16 px at row 4, 4 rows under the border, where the tip
    is; under it the mirror's neck over bright content holds 14–16 px for 6 rows, then narrows
    to the waist at row 11. The width never rises by more than a pixel, but it stops narrowing:
    the line ends there, within 2.5 rows of the tip. Without that test it runs down the neck
    to a tip 7 rows low. A flat width reached by a drop of 18 px (a band across the cap) is
    no neck: there the fit goes on as before."""
    widths = np.array([28, 26, 24, 19, 16, 15, 16, 16, 15, 14, 9, 7, 7, 10, 12, 13, 7, 0, 0],
                      np.float64)
    params = SilhouetteParams()
    tip = _refine(widths, 11, 45.0, params)
    assert tip is not None and 3.8 <= tip <= 6.3, tip
    unflat = _refine(widths, 11, 45.0, replace(params, neck_flat_rows=0))
    assert unflat is not None and unflat > 10.0, unflat
    banded = np.array([90, 89, 87, 84, 82, 80, 79, 77, 72, 69, 41, 23, 23, 23, 23, 23, 21, 12,
                       25, 31], np.float64)
    assert _refine(banded, 17, 90.0, params) == \
        _refine(banded, 17, 90.0, replace(params, neck_flat_rows=0))


def drawn_rows(widths: np.ndarray) -> np.ndarray:
    """A silhouette 80 px wide whose row v is `widths[v]` px of a finger 60 px wide, centred."""
    on = np.zeros((widths.size, 80), bool)
    for v, w in enumerate(widths.astype(int)):
        on[v, 10 + (60 - w) // 2: 10 + (60 - w) // 2 + w] = True
    return on


def first_waist_of(on: np.ndarray, params: SilhouetteParams,
                   width_ratio: WidthRatio = touching_60px) -> tuple[int, _Tip] | None:
    """`_first_waist` of a drawn silhouette of a finger 60 px wide."""
    counts = on.sum(axis=1).astype(np.float64)
    return _first_waist(on, counts, _without_specks(on, params.speck_px), 60.0, 0, 0, params,
                        width_ratio)


def necked_silhouette(below_px: int) -> np.ndarray:
    """A silhouette drawn row by row: 60 px wide, a round cap ending at row 110 (4 px there),
    then a neck (12 px narrowing to 2 over 24 rows: a rise under the full one), then
    `below_px` wide from row 136 on."""
    widths = np.zeros(200, np.int64)
    widths[:80] = 60
    for v in range(80, 110):
        widths[v] = round(2 * np.sqrt(max(RADIUS ** 2 - (v - 80 + 0.5) ** 2, 0.0)))
    widths[110:112] = 4
    widths[112:136] = np.round(np.linspace(12, 2, 24))
    widths[136:] = below_px
    return drawn_rows(widths)


def necked_waist(on: np.ndarray, params: SilhouetteParams) -> tuple[int, _Tip] | None:
    """`_first_waist` of a drawn silhouette 60 px wide, without w² lines (the fit's band set
    out of reach), where a touching finger looks 60 px wide."""
    return first_waist_of(on, replace(params, fit_lo=0.9, fit_hi=0.95))


def test_a_waist_in_a_neck_far_too_narrow_for_a_touch_gives_way_to_the_soft_one_above() -> None:
    """The neck is prediction error under the tip, and under it a third of the width changes
    (the mirror where the content darkens). The waist at the cap's end is soft and the one at
    the neck's end full; there the rows above are the neck's and the cap's, 12 px wide, a fifth
    of a touching finger: the soft waist above, as wide as one, is the tip. Without that
    (`neck_ratio` 0), the neck's end."""
    on = necked_silhouette(20)
    found = necked_waist(on, SilhouetteParams())
    assert found is not None and found[0] == 110 and not found[1].fitted, found
    low = necked_waist(on, SilhouetteParams(neck_ratio=0.0))
    assert low is not None and low[0] >= 130, low


def test_a_neck_whose_mirror_is_as_wide_as_the_finger_is_the_finger_and_its_end_the_tip() -> None:
    """The neck is the finger's middle, its sides hidden by content of its colour, and under
    its end the mirror is the finger's full width again (desktop user 0 on chat-1 at the image's
    left edge: a neck 0.3 of the width for 45 rows, then the mirror back to 0.85 of it; the soft
    waist above the neck was 43.9 mm high on seed 14). A finger is as wide as its mirror: the
    neck's end, where the finger then looks as wide as a touching one, is the tip. The mirror
    is looked for within `neck_mirror_rows` under the waist: with 0, the soft waist above."""
    on = necked_silhouette(60)
    found = necked_waist(on, SilhouetteParams())
    assert found is not None and found[0] >= 130, found
    held = necked_waist(on, SilhouetteParams(neck_mirror_rows=0))
    assert held is not None and held[0] == 110, held


def lined_neck(mirror_px: int) -> np.ndarray:
    """A silhouette drawn row by row: 60 px wide, narrowing as a round cap to 20 px at row 98
    (a soft waist with a w² line), a neck 20–25 px wide (a third of the width) down to row
    145, its end narrowing to row 150, 10 empty rows, then the mirror widening to `mirror_px`
    by row 185."""
    widths = np.zeros(220, np.int64)
    widths[:70] = 60
    for v in range(70, 98):
        widths[v] = max(round(2 * np.sqrt(max(RADIUS ** 2 - (v - 70 + 0.5) ** 2, 0.0))), 20)
    widths[98:100] = 20
    widths[100:105] = 25
    widths[105:145] = 22
    widths[145:151] = np.round(np.linspace(22, 2, 6))
    widths[161:186] = np.round(np.linspace(10, mirror_px, 25))
    widths[186:] = mirror_px
    return drawn_rows(widths)


def test_a_soft_waist_with_a_line_over_a_neck_as_wide_as_the_finger_middle_gives_way() -> None:
    """The neck under the soft waist is a third of the width, and under its end the mirror
    is the finger's full width again: the neck is the finger's middle, its sides hidden, and
    its end the tip, though the soft waist above has a w² line (desktop frame 75 of seed 25,
    36.0 mm high). Kept at the soft waist: with `lined_neck_share` 0, with the neck asked to
    be half the width, and where the mirror is two thirds of the width (the finger looks
    0.67 touching fingers wide by it, not within `soft_near_lo`..`soft_near_hi`)."""
    wide_mirror = lined_neck(60)
    found = first_waist_of(wide_mirror, SilhouetteParams())
    assert found is not None and found[0] == 151 and abs(found[1].v - 151.5) < 1e-9, found
    for on, params in ((wide_mirror, SilhouetteParams(lined_neck_share=0.0)),
                       (wide_mirror, SilhouetteParams(lined_neck_share=0.5)),
                       (lined_neck(40), SilhouetteParams())):
        kept = first_waist_of(on, params)
        assert kept is not None and kept[0] == 98 and kept[1].fitted, (params, kept)
        assert abs(kept[1].v - 100.1) < 0.1, kept


def test_a_thin_line_across_the_finger_is_not_the_cap_first_run() -> None:
    """Widths drawn directly: a finger 60 px wide dips for three rows (a thin line of content of
    its colour across it) and is full again, then its cap narrows with w² falling linearly to
    the tip at row 42. The dip's rows lie in the w² fit's band and break off from the cap's,
    but wider than the band after them, not narrower: it is no cap's end. The line over all the
    band's rows, the dip's with the cap's, ends nowhere near the waist, so there is none and the
    tip is the waist row's middle (42.5). With the same dip followed by narrower rows (the cap's
    end, prediction errors lower down), the dip's own line ends it."""
    params = SilhouetteParams()
    widths = np.zeros(50)
    widths[:16] = 60.0
    widths[16:19] = (40.0, 32.0, 22.0)
    widths[19:23] = 50.0
    rows = np.arange(23, 42)
    widths[23:42] = np.sqrt(2500.0 / 19.0 * (42 - rows))
    assert _refine(widths, 42, 60.0, params) is None
    ended = widths.copy()
    ended[19:27] = 4.0                  # down to where the cap's rows enter the band
    early = _refine(ended, 42, 60.0, params)
    assert early is not None and early < 23.0, early


def test_a_cap_meeting_its_mirror_wide_is_a_waist() -> None:
    """Changes drawn directly, row by row: a finger 60 px wide whose round cap (radius 30)
    meets its mirror 24 px wide at rows 87–88 (0.43 of the finger in the 3-row mean, above
    `waist_ratio`); the mirror widens back to the finger's width and fades out in a round end
    at row 180 (bright content hiding it). The junction, an hourglass with the full width on
    both sides, is the waist and the tip; without it the mirror's end is taken, 90 rows low."""
    widths = np.full(200, 60.0)
    cap = np.arange(60, 88)
    widths[cap] = 2.0 * np.sqrt(30.0 ** 2 - (cap - 60.0) ** 2)
    widths[87] = 24.0
    widths[88: 88 + 28] = widths[87: 59: -1]
    end = np.arange(150, 181)
    widths[end] = 2.0 * np.sqrt(np.maximum(30.0 ** 2 - (end - 150.0) ** 2, 0.0))
    widths[181:] = 0.0
    change = np.zeros((200, 80), np.float32)
    for row, width in enumerate(widths.tolist()):
        left = round(39.5 - width / 2.0)
        change[row, left: left + round(width)] = 50.0 if row < 88 else 40.0
    params = SilhouetteParams()
    _, _, found = drawn_first_waist(change, params, touching_60px)
    assert found is not None and abs(found[1].v - 88.0) <= 2.0, found
    _, _, narrow_only = drawn_first_waist(change, replace(params, hourglass_ratio=0.4),
                                          touching_60px)
    assert narrow_only is not None and narrow_only[1].v > 170, narrow_only


def stem_change(top_px: float, end_px: float, square: bool = False) -> np.ndarray:
    """A change map drawn directly: the finger of `drawn_finger_change`, its cap ending at row
    110 (or, `square`, the finger its full width down to there), then a stem narrowing from
    `top_px` to `end_px` wide down to row 159 (its mirror seen through a thin gap in bright
    content), and the mirror widening from row 163."""
    change = drawn_finger_change(cap_level=50.0)
    if square:
        change[80:110, 10:70] = 50.0
    for row, width in zip(range(110, 160), np.linspace(top_px, end_px, 50).tolist(),
                          strict=True):
        left = round(39.5 - width / 2.0)
        change[row, left: left + round(width)] = 40.0
    draw_mirror(change, 163, 193)
    return change


def test_a_waist_at_the_end_of_a_thin_stem_under_the_cap_is_the_stem_top() -> None:
    """The width falls under `waist_ratio` at the cap's end and rises by `rise_ratio` only
    where the mirror widens, 53 rows lower: the narrowest row, the waist, is the stem's end.
    A stem narrower than `stem_ratio` (0.1) of the finger is no cap: where the cap's w² line
    ends at its top and the finger looks as wide as a touching one there, the tip is its top,
    within a row of the cap's end. With `stem_rows` 0, a stem 16 to 8 px wide (0.27 to 0.13 of
    the finger), the finger looking wider than `stem_tip_ratio` touching fingers at the top,
    or no round cap above it (no line), the waist stays at the stem's end."""
    params = SilhouetteParams()
    _, _, found = drawn_first_waist(stem_change(5.0, 2.0), params, touching_60px)
    assert found is not None and abs(found[1].v - 110.5) <= 1.5, found
    for change, changed in ((stem_change(5.0, 2.0), replace(params, stem_rows=0)),
                            (stem_change(5.0, 2.0), replace(params, stem_tip_ratio=0.9)),
                            (stem_change(16.0, 8.0), params),
                            (stem_change(5.0, 2.0, square=True), params)):
        _, _, found = drawn_first_waist(change, changed, touching_60px)
        assert found is not None and found[1].v > 150, found


def test_a_soft_waist_whose_line_ends_rows_under_it_is_the_tip() -> None:
    """A silhouette drawn row by row: 60 px wide, then a long cap (half an ellipse 50 rows
    tall, ending at row 110) that meets its mirror at row 107, still 19 px wide; the mirror
    rises by 5 px (a soft rise: bright content hides the rest), fades out to nothing 30 rows
    on, then returns whole. The cap's w² line ends about 3.7 rows under its narrowest row: that
    soft waist with its line is the tip. Allowed only the 2 rows a full waist's line may end
    under it, the soft waist has no line and the fade's end is taken, 20 rows low."""
    widths = np.zeros(240)
    widths[:60] = 60
    for v in range(60, 108):
        widths[v] = round(60.0 * np.sqrt(max(1.0 - ((v - 60 + 0.5) / 50.0) ** 2, 0.0)))
    meet = float(widths[107])
    widths[108:113] = meet + np.array([1, 2, 4, 5, 5])
    widths[113:137] = np.round(np.linspace(meet + 3, 0, 24))
    widths[137:] = 60
    on = drawn_rows(widths)

    def waist_with(params: SilhouetteParams) -> tuple[int, _Tip] | None:
        return first_waist_of(on, params, as_wide_as_touching)

    found = waist_with(SilhouetteParams())
    assert found is not None and found[1].fitted and abs(found[1].v - 110.0) <= 1.5, found
    full_only = waist_with(SilhouetteParams(soft_down_px=SilhouetteParams().refine_down_px))
    assert full_only is not None and full_only[1].v > 125.0, full_only
