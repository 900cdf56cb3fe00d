"""The silhouette tip on drawn scenes: a finger (a bar with a round cap) and its mirror image on
a known screen, the empty view given exactly, numbers asserted."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from hapticchat.touch.best.silhouette import (
    SilhouetteParams,
    SilhouetteTip,
    WidthRatio,
    _cap_after_gap,
    _Changes,
    _dim_waist,
    _faint_waist,
    _fill_holes,
    _fill_middle_holes,
    _first_waist,
    _median,
    _refine,
    _silhouette,
    _Tip,
    _under_hidden_band,
    _without_side_pieces,
    _without_specks,
    _without_strips,
    change_map,
    silhouette_tip,
)

HEIGHT, WIDTH = 300, 200
START, LEFT, RIGHT, CENTRE = 10, 70, 129, 99.5   # the finger crosses the border at 70..129
RADIUS = 30
SKIN = (120, 150, 200)                           # BGR


def finger_mask(tip_row: int) -> np.ndarray:
    """The finger crossing the border at LEFT..RIGHT: a bar with a round cap ending at
    `tip_row` (255 inside)."""
    finger = np.zeros((HEIGHT, WIDTH), np.uint8)
    cv2.rectangle(finger, (LEFT, 0), (RIGHT, tip_row - RADIUS), 255, -1)
    cv2.circle(finger, (int(CENTRE), tip_row - RADIUS), RADIUS, 255, -1)
    return finger


def scene(screen: np.ndarray, tip_row: int, *, gap_rows: int = 0,
          mirror_share: float = 0.3) -> np.ndarray:
    """`screen` with a finger whose cap ends at `tip_row` and its mirror image `gap_rows`
    below it (a hover), which adds `mirror_share` of the finger's light to the screen."""
    finger = finger_mask(tip_row)
    mirror = np.zeros_like(finger)
    flipped = finger[: tip_row + 1][::-1]
    top = tip_row + 1 + gap_rows
    rows = min(flipped.shape[0], HEIGHT - top)
    mirror[top: top + rows] = flipped[:rows]
    image = screen.astype(np.float32)
    image[mirror > 0] += mirror_share * np.array(SKIN, np.float32)
    image[finger > 0] = SKIN
    return np.clip(image, 0, 255).astype(np.uint8)


def flat_screen(bgr: tuple[int, int, int]) -> np.ndarray:
    screen = np.empty((HEIGHT, WIDTH, 3), np.uint8)
    screen[:] = bgr
    return screen


def exact(screen: np.ndarray):  # type: ignore[no-untyped-def]
    return lambda v0, v1, u0, u1: screen[v0:v1, u0:u1].astype(np.float32)


def touching_60px(u: float, v: float, width: float) -> float:
    """A touching finger looks 60 px wide everywhere."""
    return width / 60.0


def touching_100px(u: float, v: float, width: float) -> float:
    """A touching finger looks 100 px wide everywhere."""
    return width / 100.0


def touching_55px(u: float, v: float, width: float) -> float:
    """A touching finger looks 55 px wide everywhere."""
    return width / 55.0


def touching_70px(u: float, v: float, width: float) -> float:
    """A touching finger looks 70 px wide everywhere."""
    return width / 70.0


def as_wide_as_touching(u: float, v: float, width: float) -> float:
    """The finger looks as wide as a touching one, whatever its width."""
    return 1.0


def test_the_tip_of_a_touching_finger_within_a_row_and_its_mirror_seen() -> None:
    screen = flat_screen((40, 40, 40))
    for tip_row in (80, 130, 200):
        found = silhouette_tip(scene(screen, tip_row), exact(screen), LEFT, RIGHT, START,
                               SilhouetteParams())
        assert found is not None
        assert abs(found.tip_v_px - (tip_row + 0.5)) <= 1.5, (tip_row, found)
        assert abs(found.tip_u_px - CENTRE) <= 1.0
        assert abs(found.width_px - (RIGHT - LEFT + 1)) <= 2.0
        assert found.mirror_contrast is not None and found.mirror_contrast > 3.0


def test_a_hovering_finger_leaves_unchanged_screen_under_its_tip() -> None:
    screen = flat_screen((40, 40, 40))
    found = silhouette_tip(scene(screen, 120, gap_rows=40), exact(screen), LEFT, RIGHT, START,
                           SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - 120.5) <= 1.5
    assert found.mirror_contrast is not None and found.mirror_contrast < 1.0


def test_a_mirror_seen_only_through_a_thin_dark_stripe_is_a_touch() -> None:
    """A white screen hides the mirror (its light adds nothing there) but for a dark stripe
    3 px wide under the tip, where it shows as a stem joined to the cap (5 px with the blur).
    The change under the tip is measured over the stem: a touch (the stem's top is the tip by
    step 39, the finger looking as wide as a touching one there). Hovering 20 rows over the
    same screen, the stem begins under a gap, and the finger is no touch."""
    screen = flat_screen((255, 255, 255))
    screen[:, 98:101] = (40, 40, 40)
    for gap_rows, touching in ((0, True), (20, False)):
        found = silhouette_tip(scene(screen, 120, gap_rows=gap_rows), exact(screen), LEFT,
                               RIGHT, START, SilhouetteParams(), touching_60px)
        assert found is not None and abs(found.tip_v_px - 120.5) <= 1.5, found
        assert found.mirror_contrast is not None, found
        assert (found.mirror_contrast >= 1.0) == touching, (gap_rows, found)


def test_content_of_the_finger_colour_behind_it_does_not_end_it() -> None:
    """A band of the screen behind the finger has the finger's colour: there the finger is no
    change at all, but the width drops abruptly, not as a round cap, so the tip lies below."""
    screen = flat_screen((40, 40, 40))
    screen[60:72] = SKIN
    found = silhouette_tip(scene(screen, 160), exact(screen), LEFT, RIGHT, START,
                           SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - 160.5) <= 1.5, found


def test_content_of_the_finger_colour_shaped_like_its_cap_is_filled_by_its_hidden_edges() -> None:
    """Behind the finger the screen shows a diamond of the finger's colour (a patch of skin in
    the video), widest at row 60: the finger's change narrows to nothing there and widens
    again, like a cap meeting its mirror. But the finger hides the diamond's top and bottom
    edges, which the prediction has and the frame does not: the diamond is filled and the tip
    is found below it. Without the fill the diamond is taken for the tip."""
    screen = flat_screen((40, 40, 40))
    diamond = np.array([[CENTRE, 35], [CENTRE + 45, 60], [CENTRE, 85], [CENTRE - 45, 60]],
                       np.int32)
    cv2.fillPoly(screen, [diamond], SKIN)
    tip_row = 170
    image = scene(screen, tip_row)
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 1.5, found
    unfilled = silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                              SilhouetteParams(fill_rows=0))
    assert unfilled is not None and unfilled.tip_v_px < 85, unfilled


HOLE_TIP_ROW = 200


def tips_with_and_without(screen: np.ndarray, image: np.ndarray, without: SilhouetteParams,
                          width_ratio: WidthRatio | None = None,
                          ) -> tuple[SilhouetteTip | None, SilhouetteTip | None]:
    """The tips of the finger crossing the border in `image` (over `screen`, predicted
    exactly): with the default parameters and with `without`."""
    return (silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                           width_ratio),
            silhouette_tip(image, exact(screen), LEFT, RIGHT, START, without, width_ratio))


def tips_with_hole(hole: list[list[float]], without: SilhouetteParams,
                   ) -> tuple[SilhouetteTip | None, SilhouetteTip | None]:
    """The tips of a finger ending at `HOLE_TIP_ROW` over a dark screen, with the polygon
    `hole` of the screen's shade in it: with the default parameters and with `without`."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, HOLE_TIP_ROW)
    cv2.fillPoly(image, [np.array(hole, np.int32)], (40, 40, 40))
    return tips_with_and_without(screen, image, without)


def test_a_hole_in_the_finger_where_it_matches_the_screen_is_no_cap() -> None:
    """The finger's middle has the screen's shade over rows 60–104 (a triangle widening down
    to 38 of its 60 px, then a straight end): no change there, so the width narrows like a
    cap and widens again. The finger's sides, 11 px or more, enclose that hole: it is filled
    and the tip is found at the cap's end. Without the filling, the hole is taken for the
    tip."""
    found, unfilled = tips_with_hole(
        [[CENTRE, 60], [CENTRE + 19, 100], [CENTRE + 19, 104], [CENTRE - 19, 104],
         [CENTRE - 19, 100]], SilhouetteParams(hole_wall_px=0, middle_wall_px=0))
    assert found is not None and abs(found.tip_v_px - (HOLE_TIP_ROW + 0.5)) <= 1.5, found
    assert unfilled is not None and unfilled.tip_v_px < 110, unfilled


def test_a_hole_across_the_finger_middle_with_a_thin_side_is_no_cap() -> None:
    """The same kind of hole, but reaching to 3 px from the finger's left edge (the nail
    matching the content): too thin a side for the holes of any shape, but the hole covers
    the finger's middle over 40 rows, so it is filled all the same."""
    found, thick_only = tips_with_hole(
        [[CENTRE, 60], [CENTRE + 16, 100], [CENTRE + 16, 104], [LEFT + 3, 104],
         [LEFT + 3, 100]], SilhouetteParams(middle_wall_px=0))
    assert found is not None and abs(found.tip_v_px - (HOLE_TIP_ROW + 0.5)) <= 1.5, found
    assert thick_only is not None and thick_only.tip_v_px < 110, thick_only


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


def test_prediction_errors_beside_the_tip_do_not_pull_its_column() -> None:
    """A streak the prediction misses (content it places badly) runs at the crossing's left
    edge through the tip's rows: the tip column is the cap's own centre all the same."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 160)
    image[158:190, LEFT: LEFT + 3] = (90, 90, 90)
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - 160.5) <= 2.5, found
    # The centroid of the cap's last rows alone lands 2.8 px towards the streak.
    assert abs(found.tip_u_px - CENTRE) <= 1.5, found


def test_a_narrow_stripe_of_the_finger_colour_behind_it_does_not_narrow_it() -> None:
    """A vertical stripe of the finger's colour (5 px) behind the finger beside the tip column:
    the finger's width runs across that gap."""
    screen = flat_screen((40, 40, 40))
    screen[:, int(CENTRE) + 10: int(CENTRE) + 15] = SKIN
    image = scene(screen, 160)
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.width_px - (RIGHT - LEFT + 1)) <= 2.0, found
    unbridged = silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                               SilhouetteParams(bridge_px=1))
    assert unbridged is not None and unbridged.width_px < 50, unbridged


def test_specks_under_a_tip_with_a_faint_mirror_do_not_carry_it_down() -> None:
    """A dark finger's mirror barely changes the screen; noise lifts single pixels under the
    tip to the level, thinning out downwards. Those specks are not the finger: the tip is
    where the cap ends, not where the specks do."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 150, mirror_share=0.03)
    for k in range(2, 30, 3):                       # single pixels 4 apart, fewer further down
        image[150 + k, LEFT + 2 + (k % 2) * 2: LEFT + 2 + 4 * ((30 - k) // 2): 4] = 125
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - 150.5) <= 2.0, found
    # With the specks kept (and neither the soft rise nor the cap's first run of rows fitted
    # on its own, which also guard against them) the waist follows them down.
    unguarded = SilhouetteParams(speck_px=1, run_reach_px=-1000.0,
                                 soft_rise_ratio=SilhouetteParams().rise_ratio)
    specks_kept = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, unguarded)
    assert specks_kept is not None and specks_kept.tip_v_px > 160.0, specks_kept


def test_a_finger_that_ends_above_the_border_is_not_on_the_screen() -> None:
    screen = flat_screen((40, 40, 40))
    image = screen.copy()
    image[:START, LEFT: RIGHT + 1] = SKIN           # only its blurred lower edge under it
    image[START: START + 1, LEFT + 15: RIGHT - 15] = SKIN
    assert silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams()) is None


def test_a_content_edge_misplaced_by_two_rows_is_no_change() -> None:
    screen = flat_screen((30, 30, 30))
    screen[100:] = (220, 220, 220)
    seen = flat_screen((30, 30, 30))
    seen[102:] = (220, 220, 220)                     # the prediction is two rows off
    seen[150:160, 50:60] = SKIN                      # a finger pixel block is a change
    change = change_map(seen, exact(screen), 20, 200, 0, WIDTH, shift_px=2)
    assert float(change[95 - 20: 108 - 20].max()) < 3.0
    assert float(change[155 - 20, 55]) > 50.0


def test_an_implausible_waist_is_passed_over() -> None:
    """The caller's `width_ratio` (the finger's width over a touching finger's at that row)
    rules out a waist where the finger looks far too wide; with none left there is no tip."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 150)
    seen: list[tuple[float, float, float]] = []

    def far_too_wide(u: float, v: float, width_px: float) -> float:
        seen.append((u, v, width_px))
        return 3.0

    assert silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                          far_too_wide) is None
    assert seen and abs(seen[0][1] - 150.5) <= 1.5 and abs(seen[0][2] - 60) <= 2
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                           lambda u, v, w: w / 60.0)
    assert found is not None and abs(found.tip_v_px - 150.5) <= 1.5


def test_a_waist_a_little_too_wide_beats_one_far_too_narrow_below_it() -> None:
    """The finger ends at row 120; from row 200 the scene is that of a finger ending at 260, so
    the silhouette has a second waist there. The map says the finger at 120 looks 1.65× a
    touching finger's width (just over `max_width_ratio`) and at 260 0.45×: the tip is the
    waist nearer a touching finger's width. Without the soft limit it is the one at 260."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 120)
    image[200:] = scene(screen, 260)[200:]

    def ratio(u: float, v: float, width_px: float) -> float:
        return 1.65 if v < 200 else 0.45

    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(), ratio)
    assert found is not None and abs(found.tip_v_px - 120.5) <= 1.5, found
    hard = silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                          SilhouetteParams(soft_width_ratio=1.6), ratio)
    assert hard is not None and abs(hard.tip_v_px - 260.5) <= 1.5, hard


def test_changes_after_the_silhouette_has_ended_are_not_its_tip() -> None:
    """The finger ends at row 120 with no mirror in view (the screen under it unchanged); from
    row 200 the scene is that of a finger ending at 260: content the prediction misses. The
    map says the finger at 120 looks far too wide for a touch, so the search goes on below
    it; but the silhouette stopped for `end_rows` rows, so nothing below is taken: no tip.
    With `end_rows` 0 the tip is taken at 260. Where the finger at 120 looks as wide as a
    touching one, it is the tip either way."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 120, mirror_share=0.0)
    image[200:] = scene(screen, 260)[200:]

    def too_wide_above(u: float, v: float, width_px: float) -> float:
        return 3.0 if v < 200 else width_px / 60.0

    assert silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                          too_wide_above) is None
    endless = silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                             SilhouetteParams(end_rows=0), too_wide_above)
    assert endless is not None and abs(endless.tip_v_px - 260.5) <= 1.5, endless
    for params in (SilhouetteParams(), SilhouetteParams(end_rows=0)):
        found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, params,
                               touching_60px)
        assert found is not None and abs(found.tip_v_px - 120.5) <= 1.5, (params, found)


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


def near_border_scene(screen: np.ndarray, tip_row: int, mirror_top: int) -> np.ndarray:
    """A finger whose cap ends at `tip_row`, a few rows under the border row START, and the
    mirror image of its body (not of its dim cap) from `mirror_top` down."""
    finger = finger_mask(tip_row)
    image = screen.astype(np.float32)
    image[mirror_top:, LEFT: RIGHT + 1] += 0.3 * np.array(SKIN, np.float32)
    image[finger > 0] = SKIN
    return np.clip(image, 0, 255).astype(np.uint8)


def test_a_tip_just_under_the_border_whose_mirror_returns_close_below_is_a_touch() -> None:
    """Only the cap's last rows show under the border, then a dim gap, then the mirror: a touch
    at the cap's end (the first row under its last changed rows, so within two rows of the
    drawn end). With the mirror far below (a finger hovering beyond the screen's edge), or
    without the mirror's return looked for, there is no tip."""
    screen = flat_screen((40, 40, 40))
    tip_row = START + 1
    image = near_border_scene(screen, tip_row, tip_row + 14)
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 2.0, found
    assert abs(found.tip_u_px - CENTRE) <= 1.0 and found.mirror_contrast is None
    assert silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                          SilhouetteParams(border_gap_ratio=0.0)) is None
    hovering = near_border_scene(screen, tip_row, tip_row + 80)
    assert silhouette_tip(hovering, exact(screen), LEFT, RIGHT, START,
                          SilhouetteParams()) is None


def test_a_tip_whose_cap_begins_above_the_border_is_found_on_the_whole_width() -> None:
    """The cap ends 6 rows under the border, so the first rows under it are already narrower
    than the finger: the finger's width is taken from its crossing, and the tip is found where
    it is. Measured from the narrowed rows alone (and without the hourglass test, which finds
    the cap meeting its mirror even then), the finger seems to end nowhere."""
    screen = flat_screen((40, 40, 40))
    tip_row = START + 6
    image = scene(screen, tip_row)
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 1.5, found
    assert silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                          SilhouetteParams(cross_full_ratio=0.0, hourglass_ratio=0.4)) is None


def test_a_long_neck_under_a_tip_near_the_border_does_not_carry_it_down() -> None:
    """Under a tip 10 rows from the border a faint mirror leaves a neck 12–20 px wide for 10
    rows, narrowest where the mirror proper begins: the tip is where the cap ends, within
    1.5 rows. Fitted over the neck's rows too, it lands over 5 rows low."""
    screen = flat_screen((40, 40, 40))
    tip_row = START + 10
    finger = finger_mask(tip_row)
    image = screen.astype(np.float32)
    mirror = 0.3 * np.array(SKIN, np.float32)
    for k, half in enumerate((6, 6, 9, 9, 9, 8, 7, 6, 5, 4)):      # the neck, row by row
        image[tip_row + 1 + k, int(CENTRE) - half: int(CENTRE) + half] += mirror
    image[tip_row + 11:, LEFT: RIGHT + 1] += mirror
    image[finger > 0] = SKIN
    seen = np.clip(image, 0, 255).astype(np.uint8)
    found = silhouette_tip(seen, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 1.5, found
    necked = silhouette_tip(seen, exact(screen), LEFT, RIGHT, START,
                            SilhouetteParams(neck_rows=0))
    assert necked is not None and necked.tip_v_px > tip_row + 5.5, necked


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


def test_a_mirror_mostly_hidden_by_bright_content_ends_the_waist_where_it_rises() -> None:
    """Under the tip the mirror shows for 5 rows only, a little wider than the junction (by
    about 0.12 of the finger's width: under the full rise), then a bright band hides it for 10
    rows: the tip is where the cap ends. With the full rise alone (and the cap's first run of
    rows not fitted on its own, which also finds this tip) the waist goes on to the band."""
    screen = flat_screen((40, 40, 40))
    tip_row = 90
    finger = finger_mask(tip_row)
    image = screen.astype(np.float32)
    mirror = 0.3 * np.array(SKIN, np.float32)
    c = int(CENTRE)
    image[tip_row + 1: tip_row + 3, c - 2: c + 2] += mirror      # the junction, 4 px wide
    image[tip_row + 3: tip_row + 8, c - 9: c + 9] += mirror      # the mirror's visible rows
    image[tip_row + 18:, LEFT: RIGHT + 1] += mirror              # below the bright band
    image[finger > 0] = SKIN
    seen = np.clip(image, 0, 255).astype(np.uint8)
    found = silhouette_tip(seen, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 1.5, found
    full_rise_only = SilhouetteParams(soft_rise_ratio=SilhouetteParams().rise_ratio,
                                      run_reach_px=-1000.0)
    carried = silhouette_tip(seen, exact(screen), LEFT, RIGHT, START, full_rise_only)
    assert carried is not None and carried.tip_v_px > tip_row + 5.5, carried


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


def test_prediction_errors_under_the_tip_do_not_pull_its_line_down() -> None:
    """Under the cap's end a narrow neck of prediction error, then a patch 12 px wide for 6 rows
    (a rise under the full one, inside the w² fit's band), then nothing: the tip is where the
    cap's own line ends, within 1.5 rows. With the patch's rows in the line too (and the soft
    rise, which also ends the waist at the neck, off), 6.7 rows low."""
    screen = flat_screen((40, 40, 40))
    tip_row = 120
    finger = finger_mask(tip_row)
    image = screen.astype(np.float32)
    error = np.array((30.0, 30.0, 30.0), np.float32)     # the content mispredicted by 30
    c = int(CENTRE)
    image[tip_row + 1: tip_row + 4, c - 3: c + 3] += error
    image[tip_row + 4: tip_row + 10, c - 2: c + 10] += error
    image[finger > 0] = SKIN
    seen = np.clip(image, 0, 255).astype(np.uint8)
    found = silhouette_tip(seen, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 1.5, found
    one_line = SilhouetteParams(run_reach_px=-1000.0,    # the first run's line never taken
                                soft_rise_ratio=SilhouetteParams().rise_ratio)
    pulled = silhouette_tip(seen, exact(screen), LEFT, RIGHT, START, one_line)
    assert pulled is not None and pulled.tip_v_px > tip_row + 5.5, pulled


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


def dark_cap_with_a_line_beside_it() -> tuple[np.ndarray, np.ndarray]:
    """(screen, frame): a finger whose mirror does not show (a dark finger on light content)
    and a line the prediction misses (a content edge) beginning beside its cap 8 rows above
    its end (row 150), 4 px wide there, running down and across under the tip for 50 rows and
    thinning to 2 px."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 150, mirror_share=0.0)
    for k in range(50):
        left = 70 + 0.5 * k
        width = 4 - 2 * max(k - 10, 0) / 39
        image[142 + k, round(left): round(left + width)] = (90, 90, 90)
    return screen, image


def test_a_thin_line_beside_the_cap_running_on_under_it_does_not_carry_the_tip_down() -> None:
    screen, image = dark_cap_with_a_line_beside_it()
    found, kept = tips_with_and_without(screen, image, SilhouetteParams(side_rows=0))
    assert found is not None and abs(found.tip_v_px - 150.5) <= 2.0, found
    # The line thins out downwards: kept, its lowest rows are the waist.
    assert kept is not None and kept.tip_v_px > 180.0, kept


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


def test_a_strip_beside_the_cap_running_on_under_it_does_not_carry_the_tip_down() -> None:
    """A dark finger (its mirror does not show) whose cap ends at row 150, and a line the
    prediction misses, 8 px wide, along the finger's right edge from row 100 (joined to the
    finger, apart from the cap as it narrows) down to row 172, in the same columns: the tip is
    the cap's end. Kept (`strip_rows` 0), the line's end is taken."""
    screen = flat_screen((40, 40, 40))
    image = scene(screen, 150, mirror_share=0.0)
    image[100:173, 122:130] = (90, 90, 90)
    found, kept = tips_with_and_without(screen, image, SilhouetteParams(strip_rows=0))
    assert found is not None and abs(found.tip_v_px - 150.5) <= 2.0, found
    assert kept is not None and kept.tip_v_px > 165.0, kept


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


RIM_TIP_ROW = 180


def rim_scene(rim: bool) -> tuple[np.ndarray, np.ndarray]:
    """(screen, frame): a finger whose cap ends at `RIM_TIP_ROW`, over a dark screen down to
    row 137 and a disc of it round (CENTRE, 137), the finger's colour elsewhere: the finger
    shows as a round cap ending at row 167. With `rim`, its edge (3–4 px) is 14 darker than the
    skin all the way down, as a light finger's rim is over content of its colour."""
    screen = flat_screen(SKIN)
    screen[:137] = (40, 40, 40)
    disc = np.zeros((HEIGHT, WIDTH), np.uint8)
    cv2.circle(disc, (int(CENTRE), 137), RADIUS, 255, -1)
    screen[disc > 0] = (40, 40, 40)
    image = scene(screen, RIM_TIP_ROW)
    if rim:
        edge = np.zeros((HEIGHT, WIDTH), np.uint8)
        cv2.circle(edge, (int(CENTRE), RIM_TIP_ROW - RADIUS), RADIUS, 255, 6)
        edge[: RIM_TIP_ROW - RADIUS] = 0
        edge[100: RIM_TIP_ROW - RADIUS, LEFT: LEFT + 4] = 255
        edge[100: RIM_TIP_ROW - RADIUS, RIGHT - 3: RIGHT + 1] = 255
        image[(edge > 0) & (finger_mask(RIM_TIP_ROW) > 0)] = (106, 136, 186)
    return screen, image


def touching_60px_at(row: float) -> WidthRatio:
    """A touching finger looks 60 px wide at `row`, narrower above (as the fourth power of the
    row)."""
    def ratio(u: float, v: float, width: float) -> float:
        return width / (60.0 * (v / row) ** 4)
    return ratio


# At `RIM_TIP_ROW`: a tip at row 167 as wide as a touching finger there looks 1.35 of them.
narrowing = touching_60px_at(RIM_TIP_ROW)


def test_a_cap_lost_in_content_of_its_colour_ends_where_its_rim_does() -> None:
    """A light finger over content of its colour (desktop user 0 on chat-1's skin band) shows
    its cap's upper rows only, ending in a round cap at row 167 where it looks 1.35 touching
    fingers wide, and its rim curving in under that to the real tip: the rim's w² line ends
    the cap. Without the rim, without the rim step (`rim_ratio` 0), or where the first tip
    looks as wide as a touching finger, the first tip is kept."""
    screen, image = rim_scene(True)
    found, first = tips_with_and_without(screen, image, SilhouetteParams(rim_ratio=0.0),
                                         narrowing)
    assert found is not None and abs(found.tip_v_px - (RIM_TIP_ROW + 0.5)) <= 1.5, found
    assert abs(found.tip_u_px - CENTRE) <= 1.5, found
    assert first is not None and first.tip_v_px < 170.0, first
    for screen, image, width_ratio in ((*rim_scene(False), narrowing),
                                       (*rim_scene(True), as_wide_as_touching)):
        kept = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                              width_ratio)
        assert kept is not None and kept.tip_v_px < 170.0, kept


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


def test_a_dark_cap_changing_the_screen_faintly_is_followed_to_its_end() -> None:
    # The cap's end, a disc of radius 24 round the tip, differs from the screen by 10 (under
    # the change level of 12, over the faint level of 8), as a dark fingertip's underside
    # does (laptop user 9: 6–11 over the cap's last 20 rows); the finger's sides and its
    # mirror are bright. (A faint tail of only a few rows is not followed: `faint_min`.)
    screen = flat_screen((40, 40, 40))
    tip_row = 150
    image = scene(screen, tip_row)
    disc = np.zeros((HEIGHT, WIDTH), np.uint8)
    cv2.circle(disc, (int(CENTRE), tip_row), 24, 255, -1)
    image[(disc > 0) & (finger_mask(tip_row) > 0)] = (50, 50, 50)
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
    # The faint rows' edge blurs under the faint level a pixel inside the disc: the cap's
    # line ends two rows high.
    assert found is not None and abs(found.tip_v_px - (tip_row + 0.5)) <= 2.5, found
    # Without the faint continuation the silhouette ends where the finger's sides do.
    short = silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                           SilhouetteParams(faint_level=12.0))
    assert short is not None and short.tip_v_px < tip_row - 6, short


def near_colour_diamond_screen() -> np.ndarray:
    """A dark screen with a diamond of nearly the finger's colour (10 brighter: a faint change,
    under the change level) over rows 40–110, widest at row 75."""
    screen = flat_screen((40, 40, 40))
    diamond = np.array([[CENTRE, 40], [CENTRE + 45, 75], [CENTRE, 110], [CENTRE - 45, 75]],
                       np.int32)
    cv2.fillPoly(screen, [diamond], tuple(c + 10 for c in SKIN))
    return screen


FAR_TIP_ROW = 105       # the finger's tip over the diamond screen, inside its lower half


def too_wide_above(u: float, v: float, width: float) -> float:
    """A touching finger would look 1.5× narrower than the finger down to 25 rows over the
    tip."""
    return 1.5 if v < FAR_TIP_ROW - 25 else 1.0


def far_tip(screen: np.ndarray, params: SilhouetteParams,
            width_ratio: WidthRatio = too_wide_above) -> SilhouetteTip | None:
    """The tip of a finger touching at FAR_TIP_ROW over `screen`, found with `params`."""
    return silhouette_tip(scene(screen, FAR_TIP_ROW), exact(screen), LEFT, RIGHT, START, params,
                          width_ratio)


def test_a_finger_too_wide_at_its_waist_is_followed_faintly_further_down() -> None:
    """Behind the finger the diamond of nearly its colour reaches down into its cap. The
    silhouette narrows at the diamond's top like a cap, 45 rows above the tip, where a touching
    finger would look narrower than this one (width ratio 1.5): the faint changes are followed
    past `faint_rows` to the cap's end. Without that reach, or with a finger as wide as a
    touching one there, the tip stays at the diamond."""
    screen = near_colour_diamond_screen()
    found = far_tip(screen, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (FAR_TIP_ROW + 0.5)) <= 1.5, found
    near = far_tip(screen, SilhouetteParams(faint_far_rows=30))
    assert near is not None and near.tip_v_px < FAR_TIP_ROW - 30, near
    as_wide = far_tip(screen, SilhouetteParams(), lambda u, v, width: 1.0)
    assert as_wide is not None and as_wide.tip_v_px < FAR_TIP_ROW - 30, as_wide


def test_a_too_wide_finger_followed_faintly_may_widen_a_little() -> None:
    """As above, with a strip of the finger's very colour 2 px wide at the crossing's edge
    beside the first waist (rows 62–66): there the faint silhouette is a few px narrower than
    below it. That little widening does not stop it; with no widening allowed, the tip stays
    at the diamond."""
    screen = near_colour_diamond_screen()
    screen[62:67, LEFT: LEFT + 2] = SKIN
    found = far_tip(screen, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (FAR_TIP_ROW + 0.5)) <= 1.5, found
    strict = far_tip(screen, SilhouetteParams(faint_widen_ratio=0.0))
    assert strict is not None and strict.tip_v_px < FAR_TIP_ROW - 30, strict


def drawn_finger_change(cap_level: float) -> np.ndarray:
    """A change map drawn directly (200 × 80): a finger 60 px wide changing the view by 50 down
    to row 80, then its round cap, ending at row 110, changing it by `cap_level`."""
    change = np.zeros((200, 80), np.float32)
    change[:80, 10:70] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39, 80), 30, 1, -1)
    cap[:80] = 0
    change[cap > 0] = cap_level
    return change


def draw_mirror(change: np.ndarray, top_row: int, centre_row: int) -> None:
    """Draw into `change` the mirror of the finger of `drawn_finger_change`, changing the view
    by 40 from `top_row` down: a round cap (radius 30) about `centre_row`, the finger's full
    width below it."""
    mirror = np.zeros(change.shape, np.uint8)
    cv2.circle(mirror, (39, centre_row), 30, 1, -1)
    change[top_row:][mirror[top_row:] > 0] = 40.0
    change[centre_row:, 10:70] = 40.0


def changes_of(change: np.ndarray) -> _Changes:
    """`change` as the silhouette's changes of rows 0.. (the frame and prediction unused)."""
    rows, cols = change.shape
    return _Changes(0, rows, np.zeros((rows, cols, 3), np.float32),
                    np.zeros((rows + 4, cols, 3), np.float32), change)


def drawn_first_waist(change: np.ndarray, params: SilhouetteParams,
                      width_ratio: WidthRatio) -> tuple[np.ndarray, _Changes,
                                                        tuple[int, _Tip] | None]:
    """The silhouette of a drawn change map (its finger 60 px wide), the map as the
    silhouette's changes, and the silhouette's first waist."""
    on = change >= params.change_level
    counts = on.sum(axis=1).astype(np.float64)
    found = _first_waist(on, counts, _without_specks(on, params.speck_px), 60.0, 0, 0, params,
                         width_ratio)
    return on, changes_of(change), found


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


def test_a_faint_stem_without_a_line_under_a_fitted_tip_does_not_carry_it_down() -> None:
    """Changes drawn directly: the finger changes the view strongly down to row 108 of its
    round cap (a waist with a w² line, the tip at 110.8), then faintly as a stem 16 px wide down
    to row 134 (prediction error), then the mirror. The faint silhouette's waist at the stem's
    end has no line and a width a quarter of a touching finger's: the fitted tip stands. A
    first waist without a line of its own gives way to it."""
    change = drawn_finger_change(cap_level=50.0)
    change[108:] = 0.0
    change[108:134, 32:48] = 10.0               # over the faint level, under the change level
    change[140:174, 10:70] = 40.0
    params = SilhouetteParams()
    on, seen, found = drawn_first_waist(change, params, touching_60px)
    assert found is not None and found[1].fitted and abs(found[1].v - 110.5) <= 1.5, found
    assert _faint_waist(seen, on, found, 60.0, 0, 0, params, touching_60px) == found
    unfitted = (found[0], replace(found[1], fitted=False))
    stem = _faint_waist(seen, on, unfitted, 60.0, 0, 0, params, touching_60px)
    assert stem[0] > 130, stem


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


def cap_hidden_in_a_band(shift_px: int = 0) -> _Changes:
    """Changes drawn directly (200 × 80), with the frame and prediction of a band: a finger 60
    px wide changing the view strongly down to row 80, its round cap ending at row 110 and its
    mirror from row 111. A band of the finger's colour in the prediction (rows 94–102) hides
    the cap's lower half: the change fades into it from the sides (to row 93), nothing changes
    in the band, and the cap's last rows (103–110) show again, `shift_px` to the right. The
    frame keeps neither of the band's edges in the 14 columns under the cap's middle."""
    change = np.zeros((200, 80), np.float32)
    change[:80, 10:70] = 50.0
    faded = np.zeros(change.shape, np.uint8)
    cv2.ellipse(faded, (39, 80), (30, 13), 0, 0, 180, 1, -1)
    change[80:94][faded[80:94] > 0] = 50.0
    cap = np.zeros(change.shape, np.uint8)
    cv2.circle(cap, (39 + shift_px, 80), 30, 1, -1)
    change[103:111][cap[103:111] > 0] = 40.0
    draw_mirror(change, 111, 141)
    rows, cols = change.shape
    empty = np.full((rows + 4, cols, 3), 40.0, np.float32)   # prediction rows −2 .. rows + 1
    empty[94 + 2: 103 + 2] = 120.0
    region = empty[2: rows + 2].copy()
    region[88:109, 33:47] = 120.0
    return _Changes(0, rows, region, empty, change)


def test_a_cap_hidden_in_a_band_is_found_under_the_band_it_covers() -> None:
    """On `cap_hidden_in_a_band`, the silhouette's waist is where the change fades, at the
    band's top, where the finger looks 1.5 touching fingers wide. The band's fill runs on
    under it: the finger covers the band's lower edge, and the cap's end under the band is
    the tip. It stays at the waist where the finger looks about as wide as a touching one
    there, where the frame shows the band's edges (no fill), and where the cap's last rows lie
    a third of the finger's width aside."""
    params = SilhouetteParams()

    def too_wide_high(u: float, v: float, width: float) -> float:
        return 1.5 if v < 100 else 1.2

    def tips(seen: _Changes, width_ratio: WidthRatio) -> tuple[tuple[int, _Tip] | None,
                                                                tuple[int, _Tip] | None]:
        on, clean = _silhouette(seen, params)
        counts = on.sum(axis=1).astype(np.float64)
        found = _first_waist(on, counts, clean, 60.0, 0, 0, params, width_ratio)
        if found is None:
            return None, None
        return found, _under_hidden_band(seen, on, clean, found, 60.0, 0, 0, params,
                                         width_ratio)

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


def test_the_first_rows_taken_where_a_touch_would_end_do_not_change_the_tip() -> None:
    # The first chunk reaches 40 rows under `touch_row`; a wrong guess, far above or below the
    # tip or ending the chunk inside the cap, costs rows taken again or rows not needed, never
    # a different tip.
    rng = np.random.default_rng(5)
    screen = rng.integers(30, 90, (HEIGHT, WIDTH, 3), dtype=np.uint8)
    for tip_row in (60, 130, 240):
        image = scene(screen, tip_row)
        fixed = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams())
        assert fixed is not None and abs(fixed.tip_v_px - (tip_row + 0.5)) <= 1.5, fixed
        cut = [float(tip_row - 40 + d) for d in range(-6, 3)]      # the chunk ends in the cap
        for touch_row in [float(START), 40.0, float(tip_row), 290.0, *cut]:
            guided = silhouette_tip(image, exact(screen), LEFT, RIGHT, START,
                                    SilhouetteParams(), touch_row=touch_row)
            assert guided == fixed, (tip_row, touch_row, guided, fixed)


def black_light(level: int):  # type: ignore[no-untyped-def]
    """A black screen of `level` (0–255) everywhere, as linear light."""
    light = np.float32((level / 255.0) ** 2.2)
    return lambda v0, v1, u0, u1: np.full((v1 - v0, u1 - u0, 3), light, np.float32)


def cap_over_a_sloping_band() -> tuple[np.ndarray, np.ndarray]:
    """(screen, image): a finger ending at row 140 in front of a band of nearly its colour
    (mean change 7 levels, under the faint level) whose top edge slopes from row 100 at the
    finger's left edge to row 135 at its right: the cap's left part is lost, and its visible
    right part narrows to a rim's end at row 126."""
    screen = flat_screen((40, 40, 40))
    band = (SKIN[0] + 16, SKIN[1] + 4, SKIN[2] + 2)
    for u in range(WIDTH):
        screen[int(100 + 0.6 * (u - LEFT)): 160, u] = band
    return screen, scene(screen, 140)


def test_a_cap_darker_than_the_content_alone_ends_where_that_ends() -> None:
    """The cap over the band is no change the silhouette sees, and its tip was taken 14 rows
    high at the rim's end. But the finger is darker in blue than the band's own light (the
    prediction without the black screen's, 20 levels): no mirror can do that, so the piece
    is the cap, and it ends at row 140 as wide as a touching finger."""
    screen, image = cap_over_a_sloping_band()
    found = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                           touching_60px, black=black_light(20))
    assert found is not None, found
    assert abs(found.tip_v_px - 140.5) <= 1.5 and abs(found.tip_u_px - CENTRE) <= 1.5, found
    assert found.mirror_contrast is not None and found.mirror_contrast > 2.0, found
    for params, black in ((SilhouetteParams(covered_level=0), black_light(20)),
                          (SilhouetteParams(), None)):
        high = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, params,
                              touching_60px, black=black)
        assert high is not None and high.tip_v_px < 130.0, high


def test_a_darker_piece_that_cannot_be_the_cap_leaves_the_tip() -> None:
    """The same scene with a black screen of 60 levels: the finger is no darker than the
    band's own light, nothing is known to cover it. With the black of 20 but touching
    fingers 100 px wide there, the piece's end is too narrow for a touching finger. With the
    piece cut to a line 3 px wide (the rest of the band matching the finger), it is no cap.
    The tip stays at the rim's end each time."""
    screen, image = cap_over_a_sloping_band()
    high = silhouette_tip(image, exact(screen), LEFT, RIGHT, START, SilhouetteParams(),
                          touching_60px)
    assert high is not None and high.tip_v_px < 130.0, high

    line = screen.copy()
    cap = (finger_mask(140) > 0) & (screen != 40).any(axis=2)
    keep = np.zeros_like(cap)
    keep[:, int(CENTRE) - 1: int(CENTRE) + 2] = True
    line[cap & ~keep] = SKIN
    line_image = scene(line, 140)
    for shown, frame, ratio, black in ((screen, image, touching_60px, black_light(60)),
                                       (screen, image, touching_100px, black_light(20)),
                                       (line, line_image, touching_60px, black_light(20))):
        found = silhouette_tip(frame, exact(shown), LEFT, RIGHT, START, SilhouetteParams(),
                               ratio, black=black)
        plain = silhouette_tip(frame, exact(shown), LEFT, RIGHT, START, SilhouetteParams(),
                               ratio)
        assert found == plain, (found, plain)
        assert found is None or found.tip_v_px < 135.0, found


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
