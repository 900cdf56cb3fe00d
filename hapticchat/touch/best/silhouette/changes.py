"""The change of a frame from the predicted empty screen (`change_map`), and `_Changes`, which
keeps the frame's region and the prediction it came from and grows chunk by chunk."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.touch.best.screen_model import ExpectFn


def _median(values: np.ndarray) -> float:
    """`np.median` of `values` (at least one, none NaN): the same value, at half to two thirds
    of its cost on the few hundred values of a region (its checks dominate there)."""
    flat = values.ravel()
    k = flat.size // 2
    if flat.size % 2:
        return float(np.partition(flat, k)[k])
    # np.median's own mean of the two middle values, for the same rounding.
    return float(np.mean(np.partition(flat, (k - 1, k))[k - 1: k + 1]))


_MEAN3 = np.full((1, 3), 1.0 / 3.0, np.float32)


def change_map(image: np.ndarray, expect: ExpectFn, v0: int, v1: int, u0: int, u1: int,
               shift_px: int) -> np.ndarray:
    """|frame − predicted empty| (mean over channels, blurred) in rows v0:v1, columns u0:u1.

    The prediction is placed to within a pixel or two: a pixel is changed only when it differs
    from the prediction at every vertical shift up to `shift_px` (content edges seen at grazing
    angles are then not changes; the finger, which hides the content, is)."""
    region = image[v0:v1, u0:u1].astype(np.float32)
    return _change(region, _expected(expect, image.shape[0], v0, v1, u0, u1, shift_px),
                   shift_px)


def _expected(expect: ExpectFn, height: int, v0: int, v1: int, u0: int, u1: int,
              shift_px: int) -> np.ndarray:
    """The predicted empty screen in rows v0 − shift_px : v1 + shift_px (rows beyond the
    image repeat its edge rows)."""
    top, bottom = max(v0 - shift_px, 0), min(v1 + shift_px, height)
    empty = expect(top, bottom, u0, u1)
    return np.concatenate([np.repeat(empty[:1], shift_px - (v0 - top), axis=0), empty,
                           np.repeat(empty[-1:], shift_px - (bottom - v1), axis=0)])


def _change(region: np.ndarray, empty: np.ndarray, shift_px: int) -> np.ndarray:
    change: np.ndarray | None = None
    for d in range(2 * shift_px + 1):
        diff = cv2.transform(cv2.absdiff(region, empty[d: d + region.shape[0]]), _MEAN3)
        change = diff if change is None else cv2.min(change, diff)
    assert change is not None
    result: np.ndarray = cv2.GaussianBlur(change, (0, 0), 1.0)
    return result


def _vertical_step(rows: np.ndarray) -> np.ndarray:
    """|row r+1 − row r−1| (mean over channels) for the rows between the first and last."""
    step: np.ndarray = cv2.transform(cv2.absdiff(rows[2:], rows[:-2]), _MEAN3)
    return step


_BLUR_RADIUS = 4     # rows of context GaussianBlur(σ = 1) takes on float images (9 taps)


@dataclass(frozen=True, eq=False)
class _Changes:
    """The change from the prediction in rows v0:v1, columns u0:u1, with what it came from:
    the frame's region and the prediction (`shift_px` rows more either side)."""

    v0: int
    v1: int
    region: np.ndarray      # (v1 − v0, u1 − u0, 3) float32
    empty: np.ndarray       # (v1 − v0 + 2·shift_px, u1 − u0, 3) float32
    change: np.ndarray      # (v1 − v0, u1 − u0) float32

    @staticmethod
    def of(image: np.ndarray, expect: ExpectFn, v0: int, v1: int, u0: int, u1: int,
           shift_px: int, previous: _Changes | None = None) -> _Changes:
        """The changes in rows v0:v1; those of `previous` (rows v0:v, v < v1) are extended
        rather than made again: only the new rows are predicted, and the blur is redone over
        the rows it reaches across the seam, so the result is the same as made at once."""
        height = image.shape[0]
        if previous is None or previous.v0 != v0 or not previous.v1 < v1 <= height:
            region = image[v0:v1, u0:u1].astype(np.float32)
            empty = _expected(expect, height, v0, v1, u0, u1, shift_px)
            return _Changes(v0, v1, region, empty, _change(region, empty, shift_px))
        old, s = previous.v1, shift_px
        # The prediction of rows old:v1 + s (within the image) joins the previous one's real
        # rows v0 − s : old; rows beyond the image repeat its last.
        top = min(old + s, height)
        known = previous.empty[: top - (v0 - s)]
        bottom = min(v1 + s, height)
        fresh = expect(top, bottom, u0, u1) if bottom > top else known[:0]
        empty = np.concatenate([known, fresh])
        empty = np.concatenate([empty, np.repeat(empty[-1:], (v1 + s) - bottom, axis=0)])
        region = np.concatenate([previous.region, image[old:v1, u0:u1].astype(np.float32)])
        # Rows from `redo` on are blurred again, from unblurred changes `2 · radius` rows up.
        redo = max(old - _BLUR_RADIUS, v0)
        first = max(redo - _BLUR_RADIUS, v0)
        piece = _change(region[first - v0:], empty[first - v0:], s)[redo - first:]
        change = np.concatenate([previous.change[: redo - v0], piece])
        return _Changes(v0, v1, region, empty, change)
