"""A cap followed on by its faint and dim changes, on drawn change maps: which faint waist is the
tip and which is passed over; numbers asserted."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from hapticchat.touch.best.silhouette import SilhouetteParams, WidthRatio
from hapticchat.touch.best.silhouette.faint import _dim_waist, _faint_waist
from hapticchat.touch.best.silhouette.params import _Tip
from touch.silhouette_scenes import (
    as_wide_as_touching,
    changes_of,
    draw_mirror,
    drawn_finger_change,
    drawn_first_waist,
    touching_60px,
    touching_60px_at,
    touching_100px,
)


def touching_55px(u: float, v: float, width: float) -> float:
    """A touching finger looks 55 px wide everywhere."""
    return width / 55.0


def touching_70px(u: float, v: float, width: float) -> float:
    """A touching finger looks 70 px wide everywhere."""
    return width / 70.0


def faint_waist_of(change: np.ndarray, found: tuple[int, _Tip],
                   params: SilhouetteParams | None = None,
                   width_ratio: WidthRatio = touching_60px) -> tuple[int, _Tip]:
    """`_faint_waist` on a drawn change map (its finger 60 px wide) from the first waist
    `found`."""
    params = params or SilhouetteParams()
    on = change >= params.change_level
    return _faint_waist(changes_of(change), on, found, 60.0, 0, 0, params, width_ratio)


def test_a_faint_cap_with_a_line_above_an_unfitted_waist_is_the_tip() -> None:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to row 80,
    its round cap (ending at row 110) only faintly, then a patch of prediction error under it
    and the mirror from row 124. The silhouette's own waist is at the patch's end, without a w²
    line, where the finger looks a seventh of a touching one's width: the faint cap above it,
    with its line and a touching finger's width, is the tip. A waist with its own line stays."""
    change = drawn_finger_change(cap_level=10.0)  # over the faint level, under the change level
    change[112:124, 35:44] = 40.0
    change[124:140, 10:70] = 40.0

    for fitted in (False, True):
        found = (123, _Tip(39.5, 123.5, 9.0, fitted))
        waist, tip = faint_waist_of(change, found)
        if fitted:
            assert (waist, tip) == found
        else:
            assert abs(tip.v - 110.5) <= 1.5 and tip.fitted, tip


def faint_stem_change() -> np.ndarray:
    """The finger of `drawn_finger_change` changing the view strongly down to row 108 of its
    round cap, then faintly as a stem 16 px wide down to row 134, then its mirror from row 140."""
    change = drawn_finger_change(cap_level=50.0)
    change[108:] = 0.0
    change[108:134, 32:48] = 10.0               # over the faint level, under the change level
    change[140:174, 10:70] = 40.0
    return change


def test_a_faint_stem_without_a_line_under_a_fitted_tip_does_not_carry_it_down() -> None:
    """Changes drawn directly: the finger changes the view strongly down to row 108 of its
    round cap (a waist with a w² line, the tip at 110.8), then faintly as a stem 16 px wide down
    to row 134 (prediction error), then the mirror. The faint silhouette's waist at the stem's
    end has no line and a width a quarter of a touching finger's: the fitted tip stands. A
    first waist without a line of its own gives way to it."""
    change = faint_stem_change()
    params = SilhouetteParams()
    on, seen, found = drawn_first_waist(change, params, touching_60px)
    assert found is not None and found[1].fitted and abs(found[1].v - 110.5) <= 1.5, found
    assert _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_60px) == found
    unfitted = (found[0], replace(found[1], fitted=False))
    stem = _faint_waist(seen, on, unfitted, 60.0, 0, 0, params, touching_60px)
    assert stem[0] > 130, stem


def narrower_below(u: float, v: float, width: float) -> float:
    """A touching finger 86 px wide at row 110, a px wider every row further down: the drawn
    finger looks 0.7 touching fingers wide at its cap's end and narrower below it."""
    return width / (86.0 + (v - 110.0))


def test_a_finger_too_narrow_at_its_first_waist_is_not_carried_down_to_look_narrower() -> None:
    """The drawing of the faint stem above: a first waist without a line at the cap's end, the
    faint stem under it down to row 134. Where a touching finger would look as wide as this
    one, the stem's end is taken; where the finger already looks 0.7 touching fingers wide at
    its first waist, and narrower still at the stem's end, the first waist stands (a touching
    tip lower down would look wider)."""
    change = faint_stem_change()
    params = SilhouetteParams()
    on, seen, found = drawn_first_waist(change, params, touching_60px)
    assert found is not None
    unfitted = (found[0], replace(found[1], fitted=False))
    assert 0.65 <= narrower_below(unfitted[1].u, unfitted[1].v, unfitted[1].width) <= 0.75
    assert _faint_waist(seen, on, unfitted, 60.0, 0, 0, params, touching_60px)[0] > 130
    assert _faint_waist(seen, on, unfitted, 60.0, 0, 0, params, narrower_below) == unfitted
    always = replace(params, faint_narrow_ratio=0.0)
    assert _faint_waist(seen, on, unfitted, 60.0, 0, 0, always, narrower_below)[0] > 130


def test_a_faint_gap_across_the_cap_is_crossed_though_the_cap_widens_below_it() -> None:
    """Changes drawn directly: a finger 60 px wide, its round cap ending at row 110 and its
    mirror from row 140. Content hides the cap's sides over rows 84–91 and crosses the whole
    cap over rows 92–99, where the finger differs from it faintly in its middle 40 px and not
    at all beside them (content differing from the finger in one channel). The silhouette's
    first waist is that gap, with a w² line above it; the faint silhouette is still two thirds
    of the finger wide there, so the cap below it, a few px wider than the gap, is followed
    to its end. Treated as a true waist (no widening allowed), the tip stays at the gap."""
    change = drawn_finger_change(cap_level=50.0)
    for row in range(84, 92):                     # the cap's sides faint, narrowing to the gap
        sides = np.abs(np.arange(change.shape[1]) - 39.5) >= 30 - (row - 83) * 3
        change[row, sides & (change[row] > 0)] = 10.0
    change[92:100] = 0.0
    change[92:100, 20:60] = 10.0                  # over the faint level, under the change level
    change[140:174, 10:70] = 40.0
    params = SilhouetteParams()

    on, seen, found = drawn_first_waist(change, params, as_wide_as_touching)
    assert found is not None and found[1].fitted and found[1].v < 93, found
    _, tip = _faint_waist(seen, on, found, 60.0, 0, 0, params, as_wide_as_touching)
    assert abs(tip.v - 110.5) <= 1.5, tip
    strict = replace(params, faint_gap_ratio=1.0)
    assert _faint_waist(seen, on, found, 60.0, 0, 0, strict, as_wide_as_touching) == found


def band_across_finger_change(lobe: bool = True) -> np.ndarray:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to a band
    of content across it at rows 60–67, where it differs from the content faintly over 40 px
    (its sides hidden over the rows above); under the band the finger's lower part, 44 px
    wide, changes it strongly again (or, without `lobe`, faintly) and ends in a round cap at
    row 110; 30 empty rows, then the mirror."""
    change = np.zeros((200, 80), np.float32)
    change[:60, 10:70] = 50.0
    for row in range(52, 60):                     # the sides faint, narrowing to the band
        sides = np.abs(np.arange(change.shape[1]) - 39.5) >= 30 - (row - 51) * 3
        change[row, sides & (change[row] > 0)] = 10.0
    change[60:68, 20:60] = 10.0                   # over the faint level, under the change level
    change[68:110, 18:62] = 50.0 if lobe else 10.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39, 88), 22, 1, -1)
    change[88:110][cap[88:110] == 0] = 0.0
    change[140:174, 10:70] = 40.0
    return change


def test_a_band_across_a_finger_wider_than_a_touching_one_is_crossed_to_the_cap() -> None:
    """The band makes the silhouette's first waist, with a w² line above it, where the finger
    looks 1.09 touching fingers wide; the faint silhouette crosses the band at two thirds of
    the width, and the finger comes back strongly under it and ends where the faint silhouette
    does, 50 rows down (beyond `faint_rows`), 0.8 of a touching finger wide there: the cap's
    end is the tip (desktop user 0 on chat-3: the tip 46 rows under the band, 22.6–22.9 mm
    high).
    Without `faint_gap_rows`, with the finger under the band changing the view only faintly,
    or with a finger narrower than a touching one at the band, the tip stays at the band."""
    params = SilhouetteParams()
    on, seen, found = drawn_first_waist(band_across_finger_change(), params, touching_55px)
    assert found is not None and found[1].fitted and found[1].v < 61, found
    _, tip = _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_55px)
    assert abs(tip.v - 110.5) <= 1.5, tip
    off = replace(params, faint_gap_rows=0)
    assert _faint_waist(seen, on, found, 60.0, 0, 0, off, touching_55px) == found

    on, seen, found = drawn_first_waist(band_across_finger_change(lobe=False), params,
                                        touching_55px)
    assert found is not None and found[1].v < 61, found
    assert _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_55px) == found

    on, seen, found = drawn_first_waist(band_across_finger_change(), params, touching_70px)
    assert found is not None and found[1].v < 61, found
    assert _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_70px) == found


def band_over_stem_change(stem_px: int) -> np.ndarray:
    """Changes drawn directly: the finger of `band_across_finger_change`, its lower part 44 px
    wide under the band and its round cap ending at row 110, then a stem of faint change
    (prediction error) `stem_px` wide under the cap, tapering to its end at row 135; 14 empty
    rows, then the mirror."""
    change = band_across_finger_change()
    change[140:174] = 0.0
    for row in range(108, 136):
        half = max(1, round(stem_px / 2 * (136 - row) / 28))
        change[row, 40 - half: 40 + half] = np.maximum(change[row, 40 - half: 40 + half], 10.0)
    change[150:184, 10:70] = 40.0
    return change


def test_the_end_of_a_finger_under_a_band_over_a_faint_stem_is_the_tip() -> None:
    """The band makes the first waist where the finger looks 0.86 touching fingers wide (so
    no band for `_band_across`); the faint silhouette's waist is the end of the stem, 25 rows
    under the finger's own end. With the stem at most a quarter of the width, that end is the
    tip; with a stem 24 px wide (0.4), with `faint_stem_ratio` 0, or with `faint_stem_rows`
    over the stem's length, the tip stays at the band."""
    params = SilhouetteParams()
    on, seen, found = drawn_first_waist(band_over_stem_change(8), params, touching_70px)
    assert found is not None and found[1].fitted and found[1].v < 61, found
    _, tip = _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_70px)
    assert abs(tip.v - 110.5) <= 1.5 and abs(tip.u - 39.5) <= 1.0, tip
    for changed in (replace(params, faint_stem_ratio=0.0), replace(params, faint_stem_rows=30)):
        assert _faint_waist(seen, on, found, 60.0, 0, 0, changed, touching_70px) == found

    on, seen, found = drawn_first_waist(band_over_stem_change(24), params, touching_70px)
    assert found is not None and found[1].v < 61, found
    assert _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_70px) == found


def test_a_faint_cap_meeting_its_mirror_wider_than_the_silhouette_waist_is_followed() -> None:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to row 86,
    its round cap below only faintly (content of nearly its colour), and its mirror, strong
    again, from row 108, where the cap is 26 px wide (0.44 of the finger). The silhouette's
    own waist is where the strong change stops, 20 rows above the tip. The faint silhouette
    meets the mirror at its narrowest, its cap's end, above `waist_ratio` (0.4) but under
    `faint_waist_ratio` (0.5) of the width: that is the tip. Looked for under 0.4 (and not as
    an hourglass, which a cap meeting its mirror this wide also is), the faint silhouette has
    no waist, and the tip stays where the strong change stops."""
    change = drawn_finger_change(cap_level=10.0)  # over the faint level, under the change level
    change[80:87][change[80:87] > 0] = 50.0
    change[108:] = 0.0
    draw_mirror(change, 108, 136)
    params = SilhouetteParams()
    on = change >= params.change_level
    seen = changes_of(change)
    found = (88, _Tip(39.5, 87.0, 60.0, False))
    _, tip = _faint_waist(seen, on, found, 60.0, 0, 0, params, None)
    assert abs(tip.v - 108.0) <= 1.5, tip
    narrow = replace(params, faint_waist_ratio=params.waist_ratio,
                     hourglass_ratio=params.waist_ratio)
    assert _faint_waist(seen, on, found, 60.0, 0, 0, narrow, None) == found


def test_a_cap_under_the_faint_level_is_found_where_the_screen_beside_is_quiet() -> None:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to row 80,
    its round cap (ending at row 110) by 6 levels only (content of nearly its colour), under
    the faint level, and its mirror from row 111. A tip at row 81 without a w² line, where
    the finger looks two thirds of a touching one's width, is doubtful: with the screen beside
    it quiet (noise 1, a level of 4), the cap is followed to its end. Beside a noisier screen
    (noise 3: a level of 9), where no noise is measured, or for a tip with a line or as wide
    as a touching finger, it stays."""
    change = drawn_finger_change(cap_level=6.0)
    change[111:150, 10:70] = 40.0
    params = SilhouetteParams()
    on = change >= params.change_level
    seen = changes_of(change)
    found = (81, _Tip(39.5, 81.5, 40.0, False))

    def dim(found: tuple[int, _Tip], noise: float | None) -> tuple[int, _Tip]:
        return _dim_waist(seen, on, found, found, 60.0, 0, 0, params, touching_60px,
                          lambda waist: noise)

    _, tip = dim(found, 1.0)
    assert abs(tip.v - 110.5) <= 1.5 and tip.fitted, tip
    assert dim(found, 3.0) == found
    assert dim(found, None) == found
    fitted = (81, replace(found[1], fitted=True))
    assert dim(fitted, 1.0) == fitted
    touching_wide = (81, replace(found[1], width=60.0))
    assert dim(touching_wide, 1.0) == touching_wide


def test_a_faint_round_cap_far_under_a_waist_without_a_line_is_the_tip() -> None:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to row 60
    only, then faintly (a very dark finger on black) down to its round cap's end at row 110,
    and its mirror from row 114. A first waist at row 60 without a w² line is no cap's end:
    the faint cap 50 rows under it, beyond the usual 34, with its line and a touching finger's
    width, is the tip; so it is under a first waist with a line where the finger looks half a
    touching finger wide (laptop user 9 on black, seed 27's frame 615: 0.44, 48 rows above,
    16.4 mm high). Not with `faint_line_rows` 0, not under a first waist with its own line
    where the finger looks as wide as a touching one, and not where the faint cap looks 0.6
    touching fingers wide."""
    change = drawn_finger_change(cap_level=10.0)  # over the faint level, under the change level
    change[60:80, 10:70] = 10.0
    change[114:150, 10:70] = 40.0
    unfitted = (60, _Tip(39.5, 60.5, 60.0, False))
    narrow_lined = (60, _Tip(39.5, 60.5, 30.0, True))
    for first in (unfitted, narrow_lined):
        waist, tip = faint_waist_of(change, first)
        assert abs(tip.v - 110.5) <= 1.5 and tip.fitted and waist > 100, (first, waist, tip)

    for found, params, ratio in ((unfitted, SilhouetteParams(faint_line_rows=0), touching_60px),
                                 ((60, replace(unfitted[1], fitted=True)), SilhouetteParams(),
                                  touching_60px),
                                 (unfitted, SilhouetteParams(), touching_100px)):
        assert faint_waist_of(change, found, params, ratio) == found, (params, ratio)


def test_a_faint_cap_end_above_a_narrow_neck_without_a_line_is_the_tip() -> None:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to row 80,
    its cap (half an ellipse 45 rows tall) faintly down to row 120, where it meets its faint
    mirror 29 px wide, too wide for a w² line to end there; under that a neck 20 px wide
    changes the view strongly (rows 140–148), then the mirror's body. A first waist at the
    neck, without a line, where the finger looks a third of a touching one's width, is no tip:
    the faint waist above it, where the finger looks like a touching one, is. Not with
    `faint_above_off` 0, not under a first waist with a line, and not where the neck looks
    like a touching finger."""
    change = np.zeros((220, 80), np.float32)
    change[:80, 10:70] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.ellipse(cap, (39, 80), (30, 45), 0, 0, 360, 1, -1)
    cap[:80] = 0
    cap[121:] = 0
    mirror = np.zeros_like(cap)
    mirror[121:162] = cap[80:121][::-1]          # the cap reflected about row 120.5
    change[(cap | mirror) > 0] = 10.0            # faint: over the faint level, under the change
    change[140:149, 30:50] = 40.0
    change[149:190, 10:70] = 40.0
    neck = (144, _Tip(39.5, 144.5, 20.0, False))
    waist, tip = faint_waist_of(change, neck)
    assert abs(tip.v - 120.5) <= 1.5 and not tip.fitted and waist < 125, (waist, tip)

    for found, params, ratio in ((neck, SilhouetteParams(faint_above_off=0), touching_60px),
                                 ((144, replace(neck[1], fitted=True)), SilhouetteParams(),
                                  touching_60px),
                                 (neck, SilhouetteParams(), as_wide_as_touching)):
        assert faint_waist_of(change, found, params, ratio) == found, (params, ratio)


def test_a_waist_ending_a_stem_inside_a_faint_mirror_gives_way_to_the_cap_above() -> None:
    """Changes drawn directly: a finger 60 px wide and its round cap (ending at row 110) change
    the view strongly; under the cap a stem 4 px wide does too, for 18 rows, inside the faint
    mirror (the cap reflected about row 110.5). The silhouette's own waist, without a w² line,
    is the stem's end, where the faint mirror is nine tenths of the finger's width: the faint
    silhouette's waist above it, with its line at the cap's end, is the tip. Not with
    `faint_mirror_ratio` 0, nor where the faint changes under the cap are only a narrow stripe
    (half the finger's width: no mirror)."""
    change = np.zeros((220, 80), np.float32)
    change[:80, 10:70] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39, 80), 30, 1, -1)
    cap[:80] = 0
    mirror = np.zeros_like(cap)
    mirror[111:141] = cap[81:111][::-1]
    stem = (slice(110, 128), slice(38, 42))
    stem_end = (127, _Tip(39.5, 127.5, 60.0, False))

    def drawn(faint: np.ndarray) -> np.ndarray:
        drawn = change.copy()
        drawn[faint > 0] = 10.0         # over the faint level, under the change level
        drawn[cap > 0] = 50.0
        drawn[stem] = 40.0
        return drawn

    waist, tip = faint_waist_of(drawn(mirror), stem_end)
    assert tip.fitted and abs(tip.v - 110.5) <= 1.5 and waist < 115, (waist, tip)
    unchanged = faint_waist_of(drawn(mirror), stem_end, SilhouetteParams(faint_mirror_ratio=0))
    assert unchanged == stem_end
    stripe = mirror.copy()
    stripe[:, : 25] = 0
    stripe[:, 55:] = 0
    assert faint_waist_of(drawn(stripe), stem_end) == stem_end


def test_a_faint_silhouette_widening_under_a_fitted_cap_end_does_not_carry_it_down() -> None:
    """Changes drawn directly: a finger 60 px wide and its round cap change the view strongly,
    the cap's line ending at row 109.5; faint pixels (its mirror) continue it at 18 px, widen
    by 2 px down to the first waist (row 112), narrow to a faint waist at row 118 (the mirror
    over the content), then widen into the mirror's body. From the first waist down the faint
    silhouette only narrows, but from the cap's end it widens: the first tip stays. Compared
    from the waist alone (`faint_from_tip` off), the faint waist 6 rows lower is taken."""
    change = np.zeros((220, 80), np.float32)
    change[:80, 10:70] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39, 80), 30, 1, -1)
    cap[:80] = 0
    change[cap > 0] = 50.0
    faint = [20, 18, 18, 19, 20, 20, 19, 17, 15, 13, 11, 16, 22, 30, 40, 50]
    for row, width in zip(range(108, 124), faint, strict=True):
        left = 40 - width // 2
        change[row, left: left + width] = np.maximum(change[row, left: left + width], 10.0)
    change[124:150, 10:70] = 10.0
    change[150:, 10:70] = 40.0
    first = (112, _Tip(39.5, 109.5, 60.0, True))
    assert faint_waist_of(change, first) == first
    waist, tip = faint_waist_of(change, first, SilhouetteParams(faint_from_tip=False))
    assert waist > 115 and tip.v > 114.0, (waist, tip)


def test_a_first_tip_whose_line_ends_inside_a_faint_cap_narrowing_to_its_mirror_gives_way() -> None:
    """Changes drawn directly: a finger 60 px wide whose round cap (radius 30, ending at row
    110) changes the view only faintly but in its middle, where the strong change narrows
    faster, to row 103 (a dark cap over content of nearly its colour, its sides lost first).
    The strong silhouette's w² line ends near row 99, inside the faint cap, which narrows row
    by row to its mirror at row 110, 4 rows under the first waist. Where a touching finger
    looks 60 px wide at row 110 (narrower above), the faint cap's end is the tip. Not so
    without the step (`faint_inside_ratio` 0), where the finger looks as wide as a touching one
    everywhere, or where the faint silhouette widens under the first tip (it would be the
    mirror beginning)."""
    change = np.zeros((220, 80), np.float32)
    change[:80, 10:70] = 50.0
    for row in range(80, 110):
        width = 2.0 * np.sqrt(30.0 ** 2 - (row - 80.0) ** 2)
        left = round(39.5 - width / 2.0)
        change[row, left: left + round(width)] = 10.0   # over the faint level only
        strong = width * (1.0 - (row - 80.0) / 25.0)
        if strong >= 2.0:
            left = round(39.5 - strong / 2.0)
            change[row, left: left + round(strong)] = 50.0
    draw_mirror(change, 110, 138)

    touching_at_110 = touching_60px_at(110.0)
    params = SilhouetteParams()
    _, _, first = drawn_first_waist(change, params, touching_at_110)
    assert first is not None and first[1].fitted and first[1].v < 100.0, first
    assert first[0] + params.faint_min >= 109          # the faint waist is too near for the rest
    _, tip = faint_waist_of(change, first, params, touching_at_110)
    assert tip.fitted and abs(tip.v - 110.0) <= 1.5, tip
    assert faint_waist_of(change, first, replace(params, faint_inside_ratio=0.0),
                          touching_at_110) == first
    assert faint_waist_of(change, first, params, as_wide_as_touching) == first
    widened = change.copy()
    widened[101:103, 10:70] = np.maximum(widened[101:103, 10:70], 10.0)
    assert faint_waist_of(widened, first, params, touching_at_110) == first


def bulging_cap_change(closes: bool) -> np.ndarray:
    """Changes drawn directly: a finger 60 px wide changing the view strongly down to row 60,
    then only in a wedge narrowing to row 75 (its sides over content of its colour); faint
    pixels carry it on from 30 px at row 66, widening to its full width at row 95, then round
    to its end at row 120 (`closes`), or on at that width (a mirror)."""
    change = np.zeros((220, 80), np.float32)
    change[:60, 10:70] = 50.0
    for row in range(60, 76):
        width = 60 - 4 * (row - 60)
        change[row, 40 - width // 2: 40 - width // 2 + width] = 50.0
    for row in range(66, 121):
        if row < 95:
            width = 30 + (row - 66) * 30 // 29
        else:
            width = int(2 * np.sqrt(max(25.0 ** 2 - (row - 95) ** 2, 0.0))) if closes else 60
        left = 40 - width // 2
        change[row, left: left + width] = np.maximum(change[row, left: left + width], 10.0)
    if not closes:
        change[121:, 10:70] = 10.0
    return change


def test_a_faint_cap_widening_under_a_too_wide_fitted_tip_to_a_touching_end_is_the_tip() -> None:
    """On `bulging_cap_change`, the strong wedge gives a first tip with a line at row 72 where
    the finger looks 1.25 touching fingers wide (a touching one 48 px). The faint silhouette
    widens under it, which is taken for the mirror beginning, but it closes to a round end
    with a line at row 120, where the finger looks a touching one's width: that end is the
    tip (desktop user 0 on chat-3 at (145, 105) mm, seed 39's frame 260: 20.9 mm high). It
    stays where the faint silhouette does not close, and where the finger looks about a
    touching one's width at the first tip (55 px)."""
    params = SilhouetteParams()

    def touching_48px(u: float, v: float, width: float) -> float:
        return width / 48.0

    def tip_of(closes: bool, width_ratio: WidthRatio) -> tuple[tuple[int, _Tip],
                                                               tuple[int, _Tip]]:
        change = bulging_cap_change(closes)
        _, _, first = drawn_first_waist(change, params, width_ratio)
        assert first is not None and first[1].fitted and first[1].v < 76.0, first
        return first, faint_waist_of(change, first, params, width_ratio)

    _, (waist, tip) = tip_of(True, touching_48px)
    assert tip.fitted and abs(tip.v - 120.5) <= 1.5 and waist > 115, (waist, tip)
    for closes, width_ratio in ((False, touching_48px), (True, touching_55px)):
        first, found = tip_of(closes, width_ratio)
        assert found == first
