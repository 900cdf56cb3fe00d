"""The silhouette's mask on drawn scenes: the change map, holes filled, thin pieces and strips
dropped, the change grown chunk by chunk, and the median every part uses; numbers asserted."""

from __future__ import annotations

import numpy as np

from hapticchat.touch.best.silhouette import SilhouetteParams, change_map
from hapticchat.touch.best.silhouette.changes import _Changes, _median
from hapticchat.touch.best.silhouette.mask import (
    _fill_holes,
    _fill_middle_holes,
    _silhouette,
    _without_side_pieces,
    _without_strips,
)
from touch.silhouette_scenes import (
    HEIGHT,
    LEFT,
    RIGHT,
    SKIN,
    START,
    WIDTH,
    exact,
    flat_screen,
    scene,
)


def test_a_middle_hole_opened_by_a_one_row_break_in_its_thin_side_is_filled() -> None:
    """A silhouette drawn directly: a hole over rows 20–49 whose left side, 3 px, breaks
    for a row. The break is closed: the hole is filled. Without that closing (the holes of
    any shape, with walls as thin) it stays open."""
    on = np.zeros((80, 60), bool)
    on[:70] = True
    on[20:50, 3:44] = False
    on[35, :3] = False
    filled = _fill_middle_holes(on, 3, 14, 0.3)
    assert filled[20:50, 3:44].all()
    assert not _fill_holes(on, 3)[20:50, 3:44].any()


def test_notches_joined_under_a_narrow_neck_are_not_a_middle_hole() -> None:
    """Beside a touching tip the notches between its cap and its mirror, closed at their
    outer ends by thin lines (band fill), join under the tip where its neck is narrower than
    the walls: that hole crosses the middle over a few rows only and stays open."""
    on = np.zeros((80, 60), bool)
    on[:30] = True                        # the finger
    on[40:] = True                        # the mirror
    for row in range(30, 40):             # cap and mirror meet in a neck 2 px wide at row 35
        half = 2 + 3 * abs(row - 35)
        on[row, 30 - half // 2: 30 + half // 2] = True
    on[30:40, :5] = on[30:40, -5:] = True  # the lines closing the notches
    filled = _fill_middle_holes(on, 3, 14, 0.3)
    assert not filled[30:40, 10:20].any() and not filled[30:40, 40:50].any()
    # It is the rows it covers in the middle that keep it open.
    assert _fill_middle_holes(on, 3, 2, 0.3)[30:40, 10:20].all()


def test_a_content_edge_misplaced_by_two_rows_is_no_change() -> None:
    screen = flat_screen((30, 30, 30))
    screen[100:] = (220, 220, 220)
    seen = flat_screen((30, 30, 30))
    seen[102:] = (220, 220, 220)                     # the prediction is two rows off
    seen[150:160, 50:60] = SKIN                      # a finger pixel block is a change
    change = change_map(seen, exact(screen), 20, 200, 0, WIDTH, shift_px=2)
    assert float(change[95 - 20: 108 - 20].max()) < 3.0
    assert float(change[155 - 20, 55]) > 50.0


def test_a_band_edge_shown_at_the_region_end_is_not_hidden() -> None:
    """A band of other content (rows 100–119) behind the finger, which covers its top edge
    and ends at row 110, showing the band's lower edge. Rows taken down to 119 or down to 199
    give the same silhouette in their common rows: the band's lower edge, at the end of the
    shorter region, is not taken as hidden (the frame's rows end there, the prediction's do
    not), so the band under the finger's end is not filled."""
    screen = flat_screen((40, 40, 40))
    screen[100:120] = (200, 60, 60)
    image = screen.copy()
    image[:111, LEFT: RIGHT + 1] = SKIN
    params = SilhouetteParams()
    short, _ = _silhouette(_Changes.of(image, exact(screen), START, 120, LEFT, RIGHT + 1,
                                       params.shift_px), params)
    long, _ = _silhouette(_Changes.of(image, exact(screen), START, 200, LEFT, RIGHT + 1,
                                      params.shift_px), params)
    assert not long[112 - START: 120 - START].any()     # the finger's last row blurs into 111
    assert np.array_equal(short, long[: short.shape[0]])


def test_only_thin_pieces_begun_beside_the_finger_are_dropped_and_only_below_its_end() -> None:
    """A silhouette drawn directly. Only the line begun 19 rows above the finger's end, 3 px
    wide (under a tenth of the finger), loses its rows below that end; the 10 px piece (it
    could be a cap cut off from the finger), the line begun within `side_rows` of the end and
    the mirror stay."""
    on = np.zeros((120, 70), bool)
    on[:40, 10:50] = True               # the finger, 40 px wide, ...
    on[40:50, 20:40] = True             # ... its cap ending at row 49
    on[53:90, 15:38] = True             # its mirror, from 3 rows under it
    on[30:100, 2:5] = True              # a line 3 px wide beside it, from row 30
    on[30:70, 52:62] = True             # a piece 10 px wide beside it, from row 30
    on[42:80, 66:69] = True             # a line from row 42, 7 rows above the finger's end
    kept = _without_side_pieces(on, SilhouetteParams())
    dropped = on & ~kept
    assert dropped[50:100, 2:5].all() and not dropped[:, 5:].any()
    assert not dropped[:50].any()


def test_the_median_is_numpys_to_the_bit() -> None:
    rng = np.random.default_rng(5)
    for size in (1, 2, 3, 10, 11, 257, 1000):
        for values in (rng.random(size, np.float32) * 50, rng.integers(0, 90, size),
                       rng.random((size, 3)), np.full(size, 7.25, np.float32)):
            assert _median(values) == float(np.median(values)), (size, values.dtype)


def test_only_strips_that_stood_apart_beside_the_finger_are_cleared() -> None:
    """A silhouette drawn directly: a finger 40 px wide, its cap ending at row 49. Cleared: the
    rows under the cap where an 8 px strip that ran beside it (a gap between) is all there is.
    Kept: a stem as long under the cap's middle (no gap beside it in the row above), a strip
    beside it only 6 rows long, and a mirror widening from the tip."""
    on = np.zeros((120, 90), bool)
    on[:40, 10:70] = True               # the finger, with the strip's columns (62..69) ...
    on[40:50, 20:40] = True             # ... its cap ending at row 49, ...
    on[40:75, 62:70] = True             # ... and the strip beside it, alone from row 50
    strip = _without_strips(on, SilhouetteParams())
    assert not strip[50:75].any() and np.array_equal(strip[:50], on[:50])
    stem = on.copy()
    stem[40:75, 62:70] = False
    stem[50:70, 27:33] = True           # under the cap's middle, joined to it
    assert np.array_equal(_without_strips(stem, SilhouetteParams()), stem)
    short = on.copy()
    short[56:75, 62:70] = False         # alone for 6 rows only
    assert np.array_equal(_without_strips(short, SilhouetteParams()), short)
    mirror = stem.copy()
    mirror[50:70, 27:33] = False
    for k in range(20):                 # widening a px a side every second row
        mirror[50 + k, 29 - k // 2: 31 + k // 2] = True
    assert np.array_equal(_without_strips(mirror, SilhouetteParams()), mirror)


def test_a_strip_broken_along_its_length_is_a_strip_too() -> None:
    """As above, the strip beside the cap two lines of prediction error side by side, 1 or 2
    px apart: its rows alone under the cap are cleared. Taken as one run only (`strip_gap_px`
    0), or with the lines 3 px apart, they stay."""
    for gap_px in (1, 2, 3):
        on = np.zeros((120, 90), bool)
        on[:40, 10:70] = True           # the finger, with the strip's columns (62..69) ...
        on[40:50, 20:40] = True         # ... its cap ending at row 49, ...
        on[40:75, 62:65] = True         # ... and the two lines beside it, alone from row 50
        on[40:75, 65 + gap_px: 70] = True
        strip = _without_strips(on, SilhouetteParams())
        if gap_px <= 2:
            assert not strip[50:75].any() and np.array_equal(strip[:50], on[:50]), gap_px
        else:
            assert np.array_equal(strip, on), gap_px
        assert np.array_equal(_without_strips(on, SilhouetteParams(strip_gap_px=0)), on)


def test_changes_extended_chunk_by_chunk_are_those_made_at_once() -> None:
    # The tip search takes rows in growing chunks; each extends the last (only the new rows are
    # predicted, the blur redone across the seam). A textured screen seen with noise makes
    # every row's change differ, so any misplaced or misblurred row shows.
    rng = np.random.default_rng(3)
    screen = rng.integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8)
    frame = np.clip(scene(screen, 150).astype(np.int16) + rng.integers(-20, 21, screen.shape),
                    0, 255).astype(np.uint8)
    for start, steps in ((START, (40, 80, 160)), (0, (1, 2, 5, HEIGHT)), (200, (30, 99, 100))):
        seen = None
        for rows in steps:
            v1 = min(start + rows, HEIGHT)
            seen = _Changes.of(frame, exact(screen), start, v1, LEFT, RIGHT + 1, 2, seen)
            once = _Changes.of(frame, exact(screen), start, v1, LEFT, RIGHT + 1, 2)
            assert np.array_equal(seen.change, once.change), (start, rows)
            assert np.array_equal(seen.empty, once.empty) and np.array_equal(seen.region,
                                                                            once.region)
