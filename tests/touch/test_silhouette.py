"""The silhouette tip on drawn scenes: a finger (a bar with a round cap) and its mirror image on
a known screen, the empty view given exactly, numbers asserted."""

from __future__ import annotations

import cv2
import numpy as np

from hapticchat.touch.best.silhouette import (
    SilhouetteParams,
    SilhouetteTip,
    WidthRatio,
    silhouette_tip,
)
from touch.silhouette_scenes import (
    CENTRE,
    HEIGHT,
    LEFT,
    RADIUS,
    RIGHT,
    SKIN,
    START,
    WIDTH,
    as_wide_as_touching,
    exact,
    finger_mask,
    flat_screen,
    scene,
    touching_60px,
    touching_60px_at,
    touching_100px,
)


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
    below it. That little widening does not stop it. With no widening allowed, the tip stays
    at the diamond where the finger looks 1.3 touching fingers wide at the cap's end; where it
    looks a touching one's width there, the faint cap's end is taken, widening or not."""
    screen = near_colour_diamond_screen()
    screen[62:67, LEFT: LEFT + 2] = SKIN
    found = far_tip(screen, SilhouetteParams())
    assert found is not None and abs(found.tip_v_px - (FAR_TIP_ROW + 0.5)) <= 1.5, found

    def too_wide_at_the_end(u: float, v: float, width: float) -> float:
        return 1.5 if v < FAR_TIP_ROW - 25 else 1.3

    strict = SilhouetteParams(faint_widen_ratio=0.0)
    kept = far_tip(screen, strict, too_wide_at_the_end)
    assert kept is not None and kept.tip_v_px < FAR_TIP_ROW - 30, kept
    closed = far_tip(screen, strict)
    assert closed is not None and abs(closed.tip_v_px - (FAR_TIP_ROW + 0.5)) <= 1.5, closed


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
