"""Fingers in one camera image for `method: best`: border segments, colour model, tip.

The room seen above the screen's bottom border is static, so the fingers are found there by
difference with the empty capture (`calib/black.png`) in a thin band just above the border line
(fitted at any roll), not by the paper's red-channel steps: every run of changed columns at
least `min_width_px` wide is one finger (up to two, the widest). Each finger's colour model is
taken from its own pixels in that band (so it adapts per user and per frame): the mean
chromaticity and brightness. Below the border a pixel is finger when its chromaticity is within
`chroma_tol` (L1) of the model and its brightness within [`dark_ratio`, `bright_ratio`] of the
model's (the mirror finger in the glass is darker); the finger ends at the first `gap_rows`
consecutive rows with too few finger pixels. The tip is the lowest finger row, refined to a
fraction of a row by the share of finger pixels in the rows around it, and the tip column is
the centroid of the last rows. Everything is vectorised; no per-pixel Python loops.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["BestFinger", "FingerParams", "border_segments", "follow_finger"]


@dataclass(frozen=True)
class FingerParams:
    """Thresholds of the best tracker's finger segmentation."""

    band_rows: tuple[int, int] = (3, 11)   # rows above the border line used for the band
    change_level: float = 18.0             # mean |frame − empty| (0–255) of a finger column
    min_width_px: int = 12
    max_width_px: int = 420
    chroma_tol: float = 0.08
    dark_ratio: float = 0.5
    bright_ratio: float = 1.6
    gap_rows: int = 3
    pad_px: int = 24
    model_rows: int = 4
    step_search_px: int = 120
    step_half_px: int = 4
    min_step: float = 12.0
    weak_step: float = 5.0                 # a weaker step counts only near the predicted row
    weak_window_px: float = 45.0
    weak_red_ratio: float = 1.6
    follow_sigma_px: float = 60.0
    predict_sigma_px: float = 20.0


@dataclass(frozen=True)
class BestFinger:
    """One finger: border crossing columns, tip (u, v) sub-pixel, width near the tip (px)."""

    left_u_px: float
    right_u_px: float
    tip_u_px: float
    tip_v_px: float
    tip_width_px: float
    rows: int
    follow_v_px: float = 0.0
    predicted_v_px: float | None = None
    width_px: float | None = None          # silhouette: the finger's width above its cap
    mirror_contrast: float | None = None   # silhouette: change under the tip ÷ beside it


def border_segments(change: np.ndarray, params: FingerParams) -> list[tuple[int, int]]:
    """(left, right) column runs where the band changed, widest first, at most two."""
    # Hysteresis: a run of columns changed by half the level belongs to a finger when it
    # holds a column changed by the full level (a nail's edges, darker than the finger and the
    # nail, dip between the two on a dark hand).
    strong = change > params.change_level
    on = np.concatenate(([False], change > params.change_level / 2.0, [False]))
    edges = np.flatnonzero(np.diff(on.astype(np.int8)))
    runs = [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)
            if strong[a:b].any()]
    # Merge runs split by a few unchanged columns (a nail highlight matching the room).
    merged: list[tuple[int, int]] = []
    for run in runs:
        if merged and run[0] - merged[-1][1] <= 4:
            merged[-1] = (merged[-1][0], run[1])
        else:
            merged.append(run)
    good = [r for r in merged if params.min_width_px <= r[1] - r[0] + 1 <= params.max_width_px]
    good.sort(key=lambda r: r[0] - r[1])
    return good[:2]


def follow_finger(image: np.ndarray, band: np.ndarray, segment: tuple[int, int],
                  start_row: int, params: FingerParams,
                  predict_v: Callable[[float, float], float] | None = None) -> BestFinger | None:
    """The finger crossing the border at `segment`, followed down from `start_row`."""
    height, width = image.shape[:2]
    left, right = segment
    span = right - left + 1
    core = band[:, span // 4: span - span // 4].reshape(-1, 3).astype(np.float32)
    total = core.sum(axis=1)
    ok = total > 30.0
    if ok.sum() < 8:
        return None
    core, total = core[ok], total[ok]
    chroma = (core / total[:, None]).mean(axis=0)
    bright = float(total.mean())
    lo, hi = max(left - params.pad_px, 0), min(right + params.pad_px + 1, width)
    if start_row >= height - 2:
        return None
    region = image[start_row:, lo:hi].astype(np.float32)
    s = region.sum(axis=2)
    # The finger just below the border is lit by the screen: its colour, when it is finger
    # by the band's model, refines the model (the screen light on the finger).
    below = region[: params.model_rows, left - lo + span // 4: right - lo + 1 - span // 4]
    below = below.reshape(-1, 3)
    below_s = below.sum(axis=1)
    near = (np.abs(below - chroma * below_s[:, None]).sum(axis=1) <= 2 * params.chroma_tol
            * below_s) & (below_s > 30.0)
    if near.sum() >= 8:
        chroma = (below[near] / below_s[near, None]).mean(axis=0)
        bright = float(below_s[near].mean())
    dist = np.abs(region - chroma * s[:, :, None]).sum(axis=2)
    mask = (dist <= params.chroma_tol * s) & (s >= params.dark_ratio * bright) \
        & (s <= params.bright_ratio * bright)
    counts, centres = _corridor_counts(mask, left - lo, right - lo, params)
    need = max(3, int(0.12 * span))
    good = counts >= need
    # The finger ends at the first run of `gap_rows` rows without enough finger pixels.
    bad = ~good
    if params.gap_rows > 1 and bad.size >= params.gap_rows:
        window = np.convolve(bad.astype(np.int16), np.ones(params.gap_rows, np.int16), "valid")
        runs = np.flatnonzero(window == params.gap_rows)
        stop = int(runs[0]) if runs.size else bad.size
    else:
        stop = int(np.argmax(bad)) if bad.any() else bad.size
    if stop < 2 or not good[:stop].any():
        return None
    tip = int(np.flatnonzero(good[:stop])[-1])
    # Sub-row tip: the finger fills the tip row and part of the next ones.
    ref = float(np.median(counts[max(tip - 6, 0): tip + 1]))
    frac = float(np.clip(counts[tip + 1: tip + 3].sum() / max(ref, 1.0), 0.0, 2.0)) \
        if ref > 0 else 0.0
    tip_v = start_row + tip + 0.5 + 0.5 * frac
    # The finger's centre line (row centres of the corridor, fitted robustly over the rows
    # above the taper); the last rows alone mix in colour-alike content.
    fit_rows = np.flatnonzero(good[: max(int(0.75 * tip), 1) + 1])
    slope, inter = 0.0, float(centres[tip])
    if fit_rows.size >= 6:
        slope, inter = np.polyfit(fit_rows, centres[fit_rows], 1)
        resid = np.abs(centres[fit_rows] - (slope * fit_rows + inter))
        keep = resid <= max(2.0, 2.0 * float(np.median(resid)))
        if keep.sum() >= 4:
            slope, inter = np.polyfit(fit_rows[keep], centres[fit_rows][keep], 1)
    follow_v = start_row + tip + 1.0
    predicted = None if predict_v is None else \
        predict_v(lo + float(slope * tip + inter), float(span)) - start_row
    stepped = _tip_by_step(region, float(slope), float(inter), tip, span, params, predicted)
    tip_v = follow_v - start_row if stepped is None else stepped
    tip_u = lo + float(slope * tip_v + inter)
    tip_v += start_row
    upper = counts[max(tip - 40, 0): max(tip - 10, 1)]
    tip_width = float(np.median(upper)) if upper.size else float(ref)
    return BestFinger(float(left), float(right), tip_u, float(tip_v), tip_width, tip + 1,
                      follow_v, None if predicted is None else predicted + start_row)


def _tip_by_step(region: np.ndarray, slope: float, inter: float, tip: int, span: int,
                 params: FingerParams, predicted: float | None) -> float | None:
    """The tip row (sub-pixel, region rows): the strongest colour step along the centre line.

    The finger's lower outline meets the mirror finger or the content at a colour step; the
    nail and the content make steps too, so candidates are weighted by their distance to the
    row where the finger's width says a touching tip lies (`predicted`) and to the colour
    follower's end.
    """
    rows = min(region.shape[0], tip + params.step_search_px)
    if rows < 2 * params.step_half_px + 2:
        return None
    half_w = max(2, span // 8)
    v = np.arange(rows)
    u = np.rint(slope * v + inter).astype(np.int64)[:, None] + np.arange(-half_w, half_w + 1)
    u = np.clip(u, 0, region.shape[1] - 1)
    profile = region[v[:, None], u].mean(axis=1)
    h = params.step_half_px
    cs = np.vstack([np.zeros((1, 3)), np.cumsum(profile, axis=0)])
    c = np.arange(h, rows - h)
    step = np.linalg.norm((cs[c] - cs[c - h]) - (cs[c + h] - cs[c]), axis=1) / h
    peak = step >= params.min_step
    local = np.ones_like(peak)
    for k in (1, 2, 3):
        local[k:] &= step[k:] >= step[:-k]
        local[:-k] &= step[:-k] >= step[k:]
    if predicted is not None:
        # A finger lit only by the screen darkens towards its tip, so its junction with the
        # mirror can be a soft step; one that soft is trusted only near the width's row, when
        # no clear step lies there, and when the rows just above it are skin (red well above
        # blue; the grey mirror or room below a finger that already ended is not).
        near = np.abs(c - predicted) <= params.weak_window_px
        if not (peak & local & near).any():
            above = cs[np.maximum(c - h, 0)] - cs[np.maximum(c - 3 * h, 0)]
            skin = (c >= 3 * h) & (above[:, 2] >= params.weak_red_ratio * above[:, 0])
            peak |= (step >= params.weak_step) & near & skin
    cand = np.flatnonzero(peak & local)
    if cand.size == 0:
        return None
    rows_c = c[cand].astype(np.float64)
    score = step[cand] * np.exp(-0.5 * ((rows_c - (tip + 1)) / params.follow_sigma_px) ** 2)
    if predicted is not None:
        score = score * np.exp(-0.5 * ((rows_c - predicted) / params.predict_sigma_px) ** 2)
    best = int(cand[int(np.argmax(score))])
    k = best
    if 0 < k < step.size - 1:
        a, b, cc = step[k - 1], step[k], step[k + 1]
        denom = a - 2 * b + cc
        frac = 0.5 * (a - cc) / denom if abs(denom) > 1e-9 else 0.0
        return float(c[k]) + float(np.clip(frac, -0.5, 0.5))
    return float(c[k])



def _corridor_counts(mask: np.ndarray, left: int, right: int,
                     params: FingerParams) -> tuple[np.ndarray, np.ndarray]:
    """Finger pixels per row inside a corridor that starts at the border crossing and can only
    narrow (by the finger's own extent, ±2 px): colour-alike content beside the finger, or the
    wider mirror finger after the tip, is not counted (the paper's continuity, as a corridor).

    Vectorised: each row's extent inside the starting corridor, a running max/min of those
    extents (rows with fewer than 3 finger pixels do not narrow it), counts by prefix sums.
    """
    rows, cols = mask.shape
    inside = mask[:, left: right + 1]
    any_px = inside.sum(axis=1) >= 3
    first = np.argmax(inside, axis=1) + left
    last = right - np.argmax(inside[:, ::-1], axis=1)
    lo_step = np.where(any_px, first - 2, left)
    hi_step = np.where(any_px, last + 3, right + 1)
    # The corridor of row r is narrowed by rows before r.
    lo = np.maximum.accumulate(np.concatenate(([left], lo_step[:-1])))
    hi = np.minimum.accumulate(np.concatenate(([right + 1], hi_step[:-1])))
    hi = np.maximum(hi, lo)
    prefix = np.zeros((rows, cols + 1), np.int32)
    np.cumsum(mask, axis=1, out=prefix[:, 1:])
    r = np.arange(rows)
    counts = prefix[r, hi] - prefix[r, lo]
    centres = (np.clip(first, lo, np.maximum(hi - 1, lo)) +
               np.clip(last, lo, np.maximum(hi - 1, lo))) / 2.0
    return counts.astype(np.int32), centres.astype(np.float64)
