"""A cap lost in content of its colour, on drawn change maps: under a hidden band it covers, and
back under a gap below its waist; numbers asserted."""

from __future__ import annotations

import cv2
import numpy as np

from hapticchat.touch.best.silhouette import SilhouetteParams, WidthRatio
from hapticchat.touch.best.silhouette.changes import _Changes
from hapticchat.touch.best.silhouette.hidden import _cap_after_gap, _under_hidden_band
from hapticchat.touch.best.silhouette.mask import _silhouette, _without_specks
from hapticchat.touch.best.silhouette.params import _Tip
from hapticchat.touch.best.silhouette.waist import _first_waist
from touch.silhouette_scenes import draw_mirror, touching_60px, touching_100px


def finger_back_under_a_gap(gap_rows: int, lower_cap: bool) -> np.ndarray:
    """A silhouette drawn directly (220 × 80): a finger 60 px wide whose round cap (radius 30)
    seems to end at row 80, as if hidden from there on, `gap_rows` rows with a 10 px stub,
    then the finger back at its width down to row 160 and its round cap ending at row 190
    (or cut off flat there, `lower_cap` False)."""
    on = np.zeros((220, 80), bool)
    cap = np.zeros(on.shape, np.uint8)
    cv2.circle(cap, (39, 50), 30, 1, -1)
    on[:50, 10:70] = True
    on[50:81] |= cap[50:81] > 0
    back = 81 + gap_rows
    on[81:back, 35:45] = True
    lower = np.zeros(on.shape, np.uint8)
    cv2.circle(lower, (39, 160), 30, 1, -1)
    on[back:160, 10:70] = True
    if lower_cap:
        on[160:191] |= lower[160:191] > 0
    else:
        on[160:191, 10:70] = True
    return on


def test_a_finger_back_under_a_gap_below_its_waist_ends_at_its_own_cap() -> None:
    """Where the finger's middle matches content of its colour for many rows (desktop user 0
    on chat-3), its first waist has a line, but the finger comes back under it at its full
    width and ends in a round cap as wide as a touching finger: that cap is the tip. Not
    under a gap of a few rows, nor where the lower piece ends without a cap's line, nor where
    it looks far narrower than a touching finger."""
    params = SilhouetteParams()

    def tip_of(on: np.ndarray, width_ratio: WidthRatio = touching_60px) -> tuple[int, _Tip]:
        counts = on.sum(axis=1).astype(np.float64)
        found = _first_waist(on, counts, _without_specks(on, params.speck_px), 60.0, 0, 0,
                             params, width_ratio)
        assert found is not None and found[1].fitted and found[1].v < 85.0, found
        return _cap_after_gap(on, counts, found, 0, 0, 215, params, 60.0, width_ratio)

    waist, tip = tip_of(finger_back_under_a_gap(30, True))
    assert tip.fitted and abs(tip.v - 190.5) <= 2.0 and waist >= 185, (waist, tip)
    for on, width_ratio in ((finger_back_under_a_gap(6, True), touching_60px),
                            (finger_back_under_a_gap(30, False), touching_60px),
                            (finger_back_under_a_gap(30, True), touching_100px)):
        assert tip_of(on, width_ratio)[1].v < 85.0


def test_a_finger_back_under_a_neck_below_a_waist_without_a_line_ends_at_its_own_cap() -> None:
    """A waist without a w² line at row 50 where a piece of change beside the finger narrows
    away (laptop user 5 on chat-1): the border crossing is 100 px wide, the finger 60, the
    neck under the waist 30 px for 6 rows, then the finger back at its width down to its
    round cap ending at row 190, as wide as a touching finger: that cap is the tip. The neck
    is measured against the crossing: with a crossing as wide as the finger (60 px) it is no
    gap. Kept also: a neck of 3 rows, or with `return_neck_rows` 0."""
    def neck(rows: int) -> np.ndarray:
        on = np.zeros((220, 80), bool)
        on[:50, 10:70] = True
        on[50: 50 + rows, 25:55] = True
        on[50 + rows: 160, 10:70] = True
        cap = np.zeros(on.shape, np.uint8)
        cv2.circle(cap, (39, 160), 30, 1, -1)
        on[160:191] |= cap[160:191] > 0
        return on

    def tip_of(on: np.ndarray, crossing: float, neck_rows: int = 5) -> _Tip:
        first = (50, _Tip(39.5, 50.5, 60.0, False))
        return _cap_after_gap(on, on.sum(axis=1).astype(np.float64), first, 0, 0, 215,
                              SilhouetteParams(return_neck_rows=neck_rows), crossing,
                              touching_60px)[1]

    found = tip_of(neck(6), 100.0)
    assert found.fitted and abs(found.v - 190.5) <= 2.0, found
    for kept in (tip_of(neck(6), 60.0), tip_of(neck(3), 100.0),
                 tip_of(neck(6), 100.0, neck_rows=0)):
        assert kept.v == 50.5, kept


def cap_hidden_in_a_band(shift_px: int = 0, band: tuple[int, int] = (94, 103)) -> _Changes:
    """Changes drawn directly (200 × 80), with the frame and prediction of a band: a finger 60
    px wide changing the view strongly down to row 80, its round cap ending at row 110 and its
    mirror from row 111. A band of the finger's colour in the prediction (rows `band`, 94–102)
    hides the cap's lower half: the change fades into it from the sides (to the row above
    it), nothing changes in the band, and the cap's last rows (from the band's end to 110)
    show again, `shift_px` to the right. The frame keeps neither of the band's edges in the
    14 columns under the cap's middle."""
    top, end = band
    change = np.zeros((200, 80), np.float32)
    change[:80, 10:70] = 50.0
    faded = np.zeros(change.shape, np.uint8)
    cv2.ellipse(faded, (39, 80), (30, top - 81), 0, 0, 180, 1, -1)
    change[80:top][faded[80:top] > 0] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39 + shift_px, 80), 30, 1, -1)
    change[end:111][cap[end:111] > 0] = 40.0
    draw_mirror(change, 111, 141)
    rows, cols = change.shape
    empty = np.full((rows + 4, cols, 3), 40.0, np.float32)   # prediction rows −2 .. rows + 1
    empty[top + 2: end + 2] = 120.0
    region = empty[2: rows + 2].copy()
    region[top - 6: end + 6, 33:47] = 120.0
    return _Changes(0, rows, region, empty, change)


def tips(seen: _Changes, width_ratio: WidthRatio) -> tuple[tuple[int, _Tip] | None,
                                                            tuple[int, _Tip] | None]:
    """The silhouette's first waist on `seen` (a finger 60 px wide), and what
    `_under_hidden_band` makes of it (both None where there is no waist)."""
    params = SilhouetteParams()
    on, clean = _silhouette(seen, params)
    counts = on.sum(axis=1).astype(np.float64)
    found = _first_waist(on, counts, clean, 60.0, 0, 0, params, width_ratio)
    if found is None:
        return None, None
    return found, _under_hidden_band(seen, on, clean, found, 60.0, 0, 0, params, width_ratio)


def test_a_cap_hidden_in_a_band_is_found_under_the_band_it_covers() -> None:
    """On `cap_hidden_in_a_band`, the silhouette's waist is where the change fades, at the
    band's top, where the finger looks 1.5 touching fingers wide. The band's fill runs on
    under it: the finger covers the band's lower edge, and the cap's end under the band is
    the tip. It stays at the waist where the finger looks about as wide as a touching one
    there, where the frame shows the band's edges (no fill), and where the cap's last rows lie
    a third of the finger's width aside."""
    def too_wide_high(u: float, v: float, width: float) -> float:
        return 1.5 if v < 100 else 1.2

    found, under = tips(cap_hidden_in_a_band(), too_wide_high)
    assert found is not None and found[1].v < 100, found
    assert under is not None and abs(under[1].v - 110.5) <= 1.5, under
    assert abs(under[1].u - 39.5) <= 1.5 and under[1].width == found[1].width, under

    found, under = tips(cap_hidden_in_a_band(), lambda u, v, width: 1.2)
    assert found is not None and under == found
    edges_shown = cap_hidden_in_a_band()
    edges_shown.region[:] = edges_shown.empty[2:-2]
    found, under = tips(edges_shown, too_wide_high)
    assert found is not None and found[1].v < 100 and under == found
    found, under = tips(cap_hidden_in_a_band(shift_px=20), too_wide_high)
    assert found is not None and found[1].v < 100 and under == found


def test_a_finger_a_little_too_wide_over_a_hidden_band_is_moved_only_a_little() -> None:
    """Where the finger looks 1.3 touching fingers wide at the waist (laptop users 2 and 3 on
    chat-1 at (122.5, 150) mm, 8–14 mm high), its tip is only a little high: the cap's end
    8.7 rows (0.15 of its width) under the waist, below a narrow band (rows 101–106), is the
    tip. Under a wider band (rows 94–102) the cap's end lies 15 rows under the waist: the
    tip stays there (the band lay across a right tip's contact, desktop chat-3 and chat-4),
    though it is taken for a finger looking 1.5 touching fingers wide."""
    def tip_of(band: tuple[int, int], ratio: float) -> tuple[_Tip, _Tip]:
        def width_ratio(u: float, v: float, width: float) -> float:
            return ratio if v < band[1] else 1.1

        found, under = tips(cap_hidden_in_a_band(band=band), width_ratio)
        assert found is not None and under is not None and found[1].v < band[0] + 2, found
        return found[1], under[1]

    found, under = tip_of((101, 107), 1.3)
    assert abs(under.v - 110.5) <= 1.5 and under.v - found.v <= 0.15 * 60.0, (found, under)
    found, under = tip_of((94, 103), 1.3)
    assert under == found
    found, under = tip_of((94, 103), 1.5)
    assert abs(under.v - 110.5) <= 1.5 and under.v - found.v > 0.15 * 60.0, (found, under)


def test_a_waist_in_the_last_rows_of_a_hidden_band_is_looked_for_under_it() -> None:
    """On `cap_hidden_in_a_band`, a waist taken in the band's last fill rows (row 102, its
    change nil, the finger's width there the fill's), the cap's end showing under it: the
    rows down to the waist are fill, so the cap's end under the band is the tip. Where the
    frame shows the band's edges (no fill) it stays at that waist."""
    params = SilhouetteParams()

    def too_wide_high(u: float, v: float, width: float) -> float:
        return 1.5 if v < 103 else 1.2

    def under_band(seen: _Changes) -> tuple[int, _Tip]:
        on, clean = _silhouette(seen, params)
        tip = _Tip(39.5, 102.5, 60.0, False)
        return _under_hidden_band(seen, on, clean, (102, tip), 60.0, 0, 0, params,
                                  too_wide_high)

    waist, tip = under_band(cap_hidden_in_a_band())
    assert abs(tip.v - 110.5) <= 1.5 and abs(tip.u - 39.5) <= 1.5 and tip.width == 60.0, tip
    assert waist > 103, waist
    edges_shown = cap_hidden_in_a_band()
    edges_shown.region[:] = edges_shown.empty[2:-2]
    assert under_band(edges_shown) == (102, _Tip(39.5, 102.5, 60.0, False))
