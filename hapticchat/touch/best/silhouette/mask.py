"""The finger's silhouette from the change map (`_silhouette`): its changed pixels, the bands of
content of its colour it hides and the holes its middle leaves filled in; thin pieces, strips and
specks that are no finger dropped; and its widths row by row."""

from __future__ import annotations

import cv2
import numpy as np

from hapticchat.touch.best.silhouette.changes import _Changes, _vertical_step
from hapticchat.touch.best.silhouette.params import SilhouetteParams


def _silhouette(seen: _Changes, params: SilhouetteParams) -> tuple[np.ndarray, np.ndarray]:
    """The finger's pixels in the rows of `seen`: changed from the prediction, or in a band of
    content between two of its edges that the frame no longer shows.

    Content of the finger's colour behind it (at grazing angles a horizontal band) leaves no
    change there, but the finger still hides the band's top and bottom edges: rows of the
    prediction two apart differ by `edge_level`, the frame's (within `shift_px` rows) by less
    than `edge_keep` of that. Between two such hidden edges of a column at most `fill_rows`
    apart, the finger covers the content. Thin pieces beside the finger, not joined to it,
    are dropped below its end (`_without_side_pieces`). Changed runs shorter than `speck_px`
    along a row are dropped from the second mask returned."""
    on: np.ndarray = seen.change >= params.change_level
    if params.fill_rows > 0 and seen.region.shape[0] >= 3:
        on = _fill_hidden_bands(on, seen.region, seen.empty, params)
    if params.hole_wall_px > 0:
        on = _fill_holes(on, params.hole_wall_px)
    if params.middle_wall_px > 0:
        on = _fill_middle_holes(on, params.middle_wall_px, params.middle_rows,
                                params.middle_share)
    if params.side_rows > 0:
        on = _without_side_pieces(on, params)
    if params.strip_rows > 0:
        on = _without_strips(on, params)
    return on, _without_specks(on, params.speck_px)


def _runs(row: np.ndarray) -> np.ndarray:
    """(k, 2) the first and last columns of each run of set pixels in a (bool) row."""
    edges = np.flatnonzero(np.diff(np.concatenate([[False], row, [False]]).astype(np.int8)))
    runs: np.ndarray = edges.reshape(-1, 2) - np.array([0, 1])
    return runs


def _without_strips(on: np.ndarray, params: SilhouetteParams) -> np.ndarray:
    """`on` without the rows where it is only a strip that stood beside the finger above.

    A line a few pixels wide (of prediction error, or a band's fill) can run beside the cap and
    on under its end, the only change there for many rows (laptop user 3 on chat-1, seed 9's
    frame 825: 8 px for 18 rows under the cap; the waist was taken at the line's end, 14.2 mm
    low). A cap narrows to its end and a mirror widens from it; neither keeps the same columns
    that long, nor begins beside another run of the finger. Rows of one run of at most
    `strip_px`, within a pixel of the same columns for at least `strip_rows` rows, whose
    columns the row above holds apart from the rest of the finger (an unchanged gap between),
    are cleared. The run may be broken along its length by gaps of up to `strip_gap_px`
    columns: two lines of prediction error side by side (the same point on seeds 29 and 26,
    frames 825 and 823: lines of 3 and 2 px 1 px apart, and of 1 and 6 px 2 px apart, alone for
    11 rows under the cap's end; under them a blob of prediction error beside the tip, and a
    w² line through the cap's rows and the blob's put the tip at the blob's end, 14.0 mm low)."""
    joined = _close_gaps(on, params.strip_gap_px)
    count = joined.sum(axis=1)
    # A row is one run (its gaps closed) when its first and last set columns span its count.
    first = np.argmax(joined, axis=1)
    last = on.shape[1] - 1 - np.argmax(joined[:, ::-1], axis=1)
    single = ((count > 0) & (count <= params.strip_px) & (last - first + 1 == count)).tolist()
    first_u, last_u = first.tolist(), last.tolist()
    kept = on
    n = on.shape[0]
    r = 1
    while r < n:
        if not single[r]:
            r += 1
            continue
        a, b = first_u[r], last_u[r]
        end = r + 1
        while end < n and single[end] and abs(first_u[end] - a) <= 1 and \
                abs(last_u[end] - b) <= 1:
            end += 1
        if end - r >= params.strip_rows:
            above = _runs(joined[r - 1])
            beside = [run for run in above if run[0] <= a + 1 and run[1] >= b - 1]
            if len(above) >= 2 and beside and beside[0][1] - beside[0][0] <= b - a + 2:
                if kept is on:
                    kept = on.copy()
                kept[r:end] = False
        r = end
    return kept


def _close_gaps(on: np.ndarray, gap_px: int) -> np.ndarray:
    """`on` with the unset gaps of at most `gap_px` columns between two set pixels of a row
    set (0: `on` itself)."""
    if gap_px <= 0:
        return on
    closed = on.copy()
    for width in range(1, gap_px + 1):
        # A gap of `width` columns: set on both sides of it.
        both = on[:, : -width - 1] & on[:, width + 1:]
        for k in range(1, width + 1):
            closed[:, k: k + both.shape[1]] |= both
    return closed


def _without_side_pieces(on: np.ndarray, params: SilhouetteParams) -> np.ndarray:
    """`on` without, below the finger's last row, the thin pieces beside it.

    The finger is the changes joined to the region's top row. A touching tip's mirror begins
    at the tip and a hovering one's below it, so a piece not joined to the finger that begins
    more than `side_rows` above its last row is no mirror; on average narrower than
    `side_ratio` of the finger's width it is a line of prediction error along a content edge
    (laptop chat-1, user 9, frame 1249 of seed 4: under a dark cap on white, whose mirror does
    not show, such a line 10 px wide ran on 50 rows below the cap's end, and the tip went down
    with it, 12.4 mm low). Only its rows below the finger's end are dropped; those above it
    count with the cap's rows as before. A wide piece is the cap itself, cut off from the
    finger where the finger's middle matches the content (frame 1192 of seed 2)."""
    count, labels = cv2.connectedComponents(on.view(np.uint8), connectivity=8)
    if count <= 2:
        return on
    finger = np.flatnonzero(np.bincount(labels[0], minlength=count)[1:]) + 1
    if finger.size == 0:
        return on
    _, end = _row_span(labels == finger[0] if finger.size == 1 else np.isin(labels, finger))
    cut = end - params.side_rows
    if end + 1 >= on.shape[0] or cut <= 0:
        return on
    below = np.bincount(labels[end + 1:].ravel(), minlength=count) > 0
    below[0] = False
    full = float(on[: params.top_rows].sum(axis=1).max())
    kept = on
    for piece in np.flatnonzero(below):
        if not (labels[:cut] == piece).any():
            continue                    # begun under the finger's end, or at most `side_rows`
        mask = labels == piece          # above it
        top, bottom = _row_span(mask)
        if np.count_nonzero(mask) < params.side_ratio * full * (bottom - top + 1):
            if kept is on:
                kept = on.copy()
            kept[end + 1:] &= ~mask[end + 1:]
    return kept


def _row_span(mask: np.ndarray) -> tuple[int, int]:
    """The first and last rows of a (bool) mask holding any of it."""
    rows = np.flatnonzero(cv2.reduce(mask.view(np.uint8), 1, cv2.REDUCE_MAX))
    return int(rows[0]), int(rows[-1])


def _fill_holes(on: np.ndarray, wall_px: int) -> np.ndarray:
    """`on` with its holes set: the unchanged pixels enclosed by its runs at least `wall_px`
    long along a row.

    Where the finger's middle matches the content behind it the silhouette has a hole, and its
    width dips there as at a cap (laptop chat-1, user 5: a tip 49–53 mm high). Thinner runs do
    not enclose: band fill makes lines of a few pixels beside a touching tip, which would close
    the notches between its cap and its mirror (measured on seeds 0–3: with every run a wall,
    20 more failures; with walls of 5 px, 2 touches 73 mm off)."""
    holes = _enclosed(on.astype(np.uint8), wall_px)
    if not holes.any():
        return on
    filled: np.ndarray = on | holes.astype(bool)
    return filled


def _fill_middle_holes(on: np.ndarray, wall_px: int, rows: int, share: float) -> np.ndarray:
    """`on` with the holes set that thinner walls (runs of `wall_px`, after breaks of a row in
    them are closed) enclose, where a hole covers `rows` rows of a column in the middle `share`
    of the region's width.

    Where the nail matches the content the finger's side beside it can be 2–4 px and broken
    for a row (laptop chat-1, user 5: tips 49 and 54 mm high on seeds 3 and 4). Thin walls
    anywhere would close the notches beside a touching tip (`_fill_holes`), and the two
    notches join under the tip where its neck is thinner than the walls: that hole crosses the
    middle only over the neck's few rows (measured on seeds 0–3 with walls of 4 px: with 8
    rows one dark finger looked wider and passed for a hover; with 14 no frame changed but the
    one fixed. Walls of 3 px change the same frames, and an odd length keeps the opening from
    shifting the walls by a pixel)."""
    n = on.shape[1]
    half = share * n / 2.0
    a, b = int(n / 2.0 - half), int(np.ceil(n / 2.0 + half)) + 1
    mask = on.astype(np.uint8)
    closed = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 1), np.uint8))
    holes = _enclosed(closed, wall_px)
    if not holes.any():
        return on
    count, labels = cv2.connectedComponents(holes, connectivity=4)
    middle = labels[:, a:b]
    cols = middle.shape[1]
    # Per hole, its pixels in each middle column; a hole is kept by its tallest column.
    per_column = np.bincount((middle * cols + np.arange(cols)).ravel(), minlength=count * cols)
    keep = per_column.reshape(count, cols).max(axis=1) >= rows
    keep[0] = False                     # the label of everything but the holes
    if not keep.any():
        return on
    filled: np.ndarray = on | keep[labels]
    return filled


def _enclosed(mask: np.ndarray, wall_px: int) -> np.ndarray:
    """(uint8 0/1) the pixels enclosed by the runs of `mask` (uint8 0/1) at least `wall_px`
    long along a row (with the shorter runs among them)."""
    # Runs touching the region's sides are measured like the others (not continued beyond it).
    walls = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((1, wall_px), np.uint8),
                             borderType=cv2.BORDER_CONSTANT, borderValue=0)
    # The unchanged pixels the screen beside the region reaches (a frame of them round it,
    # flooded 4-connected) are open; the rest are holes.
    unchanged = cv2.copyMakeBorder(1 - walls, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=1)
    cv2.floodFill(unchanged, None, (0, 0), 0, flags=4)
    holes: np.ndarray = unchanged[1:-1, 1:-1]
    return holes


def _without_specks(mask: np.ndarray, speck_px: int) -> np.ndarray:
    """`mask` without runs shorter than `speck_px` along a row: noise (the prediction's error
    where a faint mirror lifts the change to the level), not the finger."""
    if speck_px <= 1:
        return mask
    opened: np.ndarray = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN,
                                          np.ones((1, speck_px), np.uint8)).astype(bool)
    return opened


def _smooth_widths(mask: np.ndarray) -> np.ndarray:
    """The mask's width per row, a 3-row mean (zeros beyond its first and last rows)."""
    smooth: np.ndarray = np.convolve(mask.sum(axis=1), np.ones(3) / 3.0, mode="same")
    return smooth


def _fill_hidden_bands(on: np.ndarray, region: np.ndarray, empty: np.ndarray,
                       params: SilhouetteParams) -> np.ndarray:
    """`on` with the content between two hidden edges of a column (≤ `fill_rows` apart) set."""
    s, n = params.shift_px, region.shape[0]
    # Rows −1 .. n of the region (the prediction has `shift_px` rows either side).
    pred = empty[s - 1: s + n + 1] if s >= 1 else np.concatenate([empty[:1], empty, empty[-1:]])
    step_pred = _vertical_step(pred)
    # Only columns with two content edges can be filled (most have none): the frame's steps
    # are measured there alone (each column on its own).
    edges = step_pred >= params.edge_level
    cols = np.flatnonzero(np.count_nonzero(edges, axis=0) >= 2)
    if cols.size == 0:
        return on
    picked = region.take(cols, axis=1)     # C order: cv2 copies a strided one slowly
    seen = np.concatenate([picked[:1], picked, picked[-1:]])
    step_seen = cv2.dilate(_vertical_step(seen), np.ones((2 * s + 1, 1), np.uint8))
    hidden = edges[:, cols] & (step_seen <= params.edge_keep * step_pred[:, cols])
    # The frame's rows end with the region (its last row repeated), the prediction's do not:
    # in the last `shift_px` + 1 rows every content edge would look hidden, and a band be
    # filled down to the region's end, which depends on how many rows were taken.
    hidden[max(n - s - 1, 0):] = False
    keep = np.count_nonzero(hidden, axis=0) >= 2
    if not keep.any():
        return on
    cols, hidden = cols[keep], hidden[:, keep]
    # Per pixel, the nearest hidden edge of its column at or above it and at or below it.
    rows = np.arange(n)[:, None]
    above = np.maximum.accumulate(np.where(hidden, rows, -(10 ** 6)), axis=0)
    below = np.minimum.accumulate(np.where(hidden, rows, 10 ** 6)[::-1], axis=0)[::-1]
    gap = below - above
    inside = (gap >= 2) & (gap <= params.fill_rows)   # strictly between two hidden edges
    # ... and the two edge rows themselves.
    next_inside, last_inside = np.zeros_like(inside), np.zeros_like(inside)
    next_inside[:-1], last_inside[1:] = inside[1:], inside[:-1]
    filled = on.copy()
    filled[:, cols] |= inside | (hidden & (next_inside | last_inside))
    return filled


def _silhouette_end(counts: np.ndarray, end_rows: int) -> int | None:
    """The first row of the first run of `end_rows` empty rows under the top one, or None."""
    if end_rows <= 0 or counts.size <= end_rows:
        return None
    empty = np.concatenate([[0], np.cumsum(counts[1:] == 0)])
    runs = np.flatnonzero(empty[end_rows:] - empty[:-end_rows] == end_rows)
    return None if runs.size == 0 else int(runs[0]) + 1


def _run_ends(mask: np.ndarray) -> np.ndarray:
    """Per column of `mask` (each with a set pixel), the last row of its first run."""
    first = np.argmax(mask, axis=0)
    rows = np.arange(mask.shape[0])[:, None]
    after = (rows >= first[None, :]) & ~mask
    ends: np.ndarray = np.where(after.any(axis=0), np.argmax(after, axis=0) - 1,
                                mask.shape[0] - 1)
    return ends
