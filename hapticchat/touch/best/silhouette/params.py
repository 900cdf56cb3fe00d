"""The silhouette tip's thresholds (`SilhouetteParams`) and its result (`SilhouetteTip`), and
what its parts hand one another: a waist's tip (`_Tip`) and how wide a touching finger looks
(`WidthRatio`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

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
    faint_narrow_ratio: float = 0.75  # a first waist where the finger looks narrower than
    #                                 this many touching fingers is not carried down to a faint
    #                                 one where it looks narrower still (0: it may be)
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
    band_tip_ratio: float = 1.25    # a tip where the finger looks this many touching fingers
    band_rows: int = 4              # wide, with this many rows under it mostly (this share)
    band_share: float = 0.6         # a hidden band's fill, lies under the band: its narrowest
    band_reach_rows: int = 12       # row this near under the fill, if that is nearer a
    band_shift_ratio: float = 0.2   # touching one's width and this near the tip's column
    #                                 (a share of the finger's width; 0 ratio: not looked for)
    band_wide_ratio: float = 1.4    # and, where it looks at most this many touching fingers
    band_near_ratio: float = 0.15   # wide, at most this share of its width under the tip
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


@dataclass(frozen=True)
class SilhouetteTip:
    """Tip (u, v) in image px (sub-pixel), the finger's width above its cap, the mirror test."""

    tip_u_px: float
    tip_v_px: float
    width_px: float
    mirror_contrast: float | None   # change under the tip ÷ beside it (None: not measurable)
    rows: int
