"""The finger in one camera image, given the border row (§3.3): edges, pixels, tip, length.

Only the rows the method needs are touched: a thin band around the border row (full width) to
find the finger's edges, then the rows below the border between those edges. Steps, as in the
paper:
1. (§3.3.1) erode, dilate and smooth; on the border row average the red channel in groups of
   `coarse_group_px` points, take the two adjacent-group differences of largest magnitude as the
   initial edges, refine each in the `refine_window_px`-point interval around it with groups of
   `fine_group_px`; reject widths below `min_finger_width_px` (this also rejects the case of
   both initial edges lying on one edge that straddles a group boundary). Our additions, for
   empty scenes: an initial edge weaker than `min_edge_step` red levels, or a width above
   `max_finger_width_px` (the dark screen seen edge to edge), is no finger.
2. (§3.3.2) the colour standard is the mean colour of the central half of the finger on the
   border; a pixel between the edges qualifies when its R, G, B and hue are within the
   thresholds of the standard (hue on OpenCV's 0–179 circle).
3. (§3.3.3) continuity: the first `colour_only_rows` rows below the border use the colour test
   alone; from then on a row counts only when more than `continuity_ratio` of the pixels between
   its leftmost and rightmost qualified pixels lie directly below qualified pixels of the row
   above, else that row ends the finger. Shape: a row wider than `shape_max_growth` times the row
   above ends the finger (mirror finger, background of finger colour). A row with no qualified
   pixel always ends it.
4. The touch point is the midpoint of the lowest counted row; `l` is its distance to the border.
   Our addition: fewer than `min_finger_rows` counted rows is no finger (background that matches
   the colour standard for a row or three below the border).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.settings import TrackerSettings

__all__ = ["FingerObservation", "find_finger", "finger_edges"]

_KERNEL = np.ones((3, 3), np.uint8)
_BAND_PX = 2  # rows above and below the border row that the morphology needs
_PROBE_ROWS = 12


@dataclass(frozen=True)
class FingerObservation:
    """The finger in image pixels: tip (u, v), length `l` below the border, border-row edges.

    `rows` is the number of counted rows below the border, `fill` the share of qualified pixels
    within their spans (the tracker's confidence), `stopped_by` what ended the finger.
    """

    tip_u_px: float
    tip_v_px: float
    length_px: float
    left_u_px: float
    right_u_px: float
    rows: int
    fill: float
    stopped_by: str


def _clean(region: np.ndarray) -> np.ndarray:
    """§3.3.1's pre-processing: erode, dilate, smooth (3×3)."""
    region = cv2.dilate(cv2.erode(region, _KERNEL), _KERNEL)
    return cv2.blur(region, (3, 3))


def _largest_steps(values: np.ndarray, group: int, count: int) -> list[tuple[int, float]]:
    """(i, |step|) of the `count` largest |mean(group i+1) − mean(group i)|, largest first."""
    n = values.size // group
    means = values[: n * group].reshape(n, group).mean(axis=1)
    magnitude = np.abs(np.diff(means))
    order = np.argsort(-magnitude, kind="stable")[:count]
    return [(int(i), float(magnitude[i])) for i in order]


def finger_edges(red_row: np.ndarray, settings: TrackerSettings) -> tuple[int, int] | None:
    """The finger's left and right edge columns on the border row's red channel (§3.3.1)."""
    row = red_row.astype(np.float32)
    coarse = settings.coarse_group_px
    if row.size < 3 * coarse:
        return None
    steps = _largest_steps(row, coarse, 2)
    if steps[-1][1] < settings.min_edge_step:
        return None
    refined = []
    for index, _ in steps:
        boundary = (index + 1) * coarse          # between coarse groups index and index + 1
        half = settings.refine_window_px // 2
        lo = max(boundary - half, 0)
        window = row[lo: min(boundary + half, row.size)]
        if window.size < 2 * settings.fine_group_px:
            refined.append(boundary)
            continue
        ((fine, _),) = _largest_steps(window, settings.fine_group_px, 1)
        refined.append(lo + (fine + 1) * settings.fine_group_px)
    left, right = sorted(refined)
    if not settings.min_finger_width_px <= right - left <= settings.max_finger_width_px:
        return None
    return left, right


def _hue_distance(hue: np.ndarray, standard: float) -> np.ndarray:
    delta = np.abs(hue.astype(np.int16) - np.int16(round(standard)))
    result: np.ndarray = np.minimum(delta, 180 - delta)
    return result


def find_finger(image: np.ndarray, border_v_px: float,
                settings: TrackerSettings) -> FingerObservation | None:
    """The finger below the border row of `image` (BGR), or None when there is none."""
    height = image.shape[0]
    border = round(border_v_px)
    if not 0 <= border < height - 1:
        return None
    top = max(border - _BAND_PX, 0)
    band = _clean(image[top: min(border + _BAND_PX + 1, height)])
    border_row = band[border - top]
    edges = finger_edges(border_row[:, 2], settings)
    if edges is None:
        return None
    left, right = edges
    span = right - left
    centre = border_row[left + span // 4: left + (3 * span) // 4].astype(np.float32)
    standard_bgr = centre.mean(axis=0)
    standard_hue = float(cv2.cvtColor(standard_bgr.reshape(1, 1, 3).astype(np.uint8),
                                      cv2.COLOR_BGR2HSV)[0, 0, 0])

    standard = standard_bgr.round().astype(np.int16)

    def follow_to(stop_row: int) -> FingerObservation | None:
        # Rows border+1 .. stop_row-1 between the edges, with one row of context above and
        # below for the morphology, so a short pass gives exactly the rows a full one would.
        block = _clean(image[border: min(stop_row + 1, height), left: right])
        region = block[1: stop_row - border]
        if region.shape[0] == 0:
            return None
        hue = cv2.cvtColor(region, cv2.COLOR_BGR2HSV)[:, :, 0]
        diff = np.abs(region.astype(np.int16) - standard)
        mask = ((diff[:, :, 2] <= settings.red_threshold)
                & (diff[:, :, 1] <= settings.green_threshold)
                & (diff[:, :, 0] <= settings.blue_threshold)
                & (_hue_distance(hue, standard_hue) <= settings.hue_threshold))
        return _follow(mask, border, border_v_px, left, right, settings)

    # Most non-fingers end within a few rows: look at a short strip first (speed only). It is
    # longer than min_finger_rows, so a finger reaching its end is never rejected by it.
    probe_rows = max(_PROBE_ROWS, settings.min_finger_rows + 1)
    probe_end = border + 1 + probe_rows
    if probe_end < height:
        probe = follow_to(probe_end)
        if probe is None or probe.rows < probe_rows:
            return probe
    return follow_to(height)


def _follow(mask: np.ndarray, border: int, border_v_px: float, left: int, right: int,
            settings: TrackerSettings) -> FingerObservation | None:
    """Apply continuity and shape row by row (vectorised) and locate the tip."""
    rows, cols = mask.shape
    present: np.ndarray = np.asarray(mask.any(axis=1))
    first = np.argmax(mask, axis=1)
    last = cols - 1 - np.argmax(mask[:, ::-1], axis=1)
    width = np.where(present, last - first + 1, 0)
    ends: np.ndarray = np.logical_not(present)
    stopped = np.zeros(rows, dtype=np.int8)  # 1 = empty row, 2 = continuity, 3 = shape
    stopped[ends] = 1
    if settings.continuity_filter and rows > 1:
        # Qualified pixels of the row above, counted over this row's span with prefix sums.
        prefix = np.zeros((rows, cols + 1), np.int32)
        np.cumsum(mask, axis=1, out=prefix[:, 1:])
        r = np.arange(1, rows)
        above = prefix[r - 1, last[1:] + 1] - prefix[r - 1, first[1:]]
        ratio = np.where(present[1:], above / np.maximum(width[1:], 1), 0.0)
        broken = np.zeros(rows, dtype=bool)
        broken[1:] = ratio <= settings.continuity_ratio
        broken[: settings.colour_only_rows] = False
        stopped[broken & ~ends] = 2
        ends |= broken
    if settings.shape_filter and rows > 1:
        grown = np.zeros(rows, dtype=bool)
        grown[1:] = (width[1:] > settings.shape_max_growth * width[:-1]) & present[:-1]
        stopped[grown & ~ends] = 3
        ends |= grown
    stop = int(np.argmax(ends)) if ends.any() else rows
    if stop < settings.min_finger_rows:
        return None
    tip = stop - 1
    tip_v = border + 1 + tip
    tip_u = left + (first[tip] + last[tip]) / 2.0
    counted = mask[:stop]
    fill = float(counted.sum() / max(int(width[:stop].sum()), 1))
    reason = ("image bottom", "no finger colour", "continuity", "shape")[int(stopped[stop])] \
        if stop < rows else "image bottom"
    return FingerObservation(
        tip_u_px=float(tip_u), tip_v_px=float(tip_v), length_px=float(tip_v - border_v_px),
        left_u_px=float(left), right_u_px=float(right), rows=stop, fill=fill, stopped_by=reason,
    )
