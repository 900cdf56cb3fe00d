"""The screen's bottom border from the capture of the `triangle` pattern (§3.2.1).

The pattern is a white screen with a black triangle whose corners are the top-left and top-right
corners and the midpoint of the bottom edge. The camera looks down along the screen, so the
triangle shows as two long edges meeting at the bottom-middle corner, which lies on the border
row. We find line segments (Canny edges, `cv2.HoughLinesP`), keep the longest segment of each
inclination (left edge rising to the right, right edge falling), fit a line through every edge
segment collinear with it, intersect the two lines, and take the horizontal line through the
intersection as the bottom border. The angle between the two edges' bisector and the image's
vertical is a camera-roll hint (0 under the paper's assumption).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.errors import CalibrationError

__all__ = ["Border", "detect_border"]

# Inclination window of a triangle edge, in degrees from the image's horizontal. The edges are
# flat (≈10° with the default camera) because the camera looks along the screen; the border line
# itself (horizontal; up to 4° with a rolled camera) and near-vertical clutter fall outside.
_MIN_INCLINATION_DEG = 4.0
_MAX_INCLINATION_DEG = 70.0
_COLLINEAR_PX = 2.0


@dataclass(frozen=True)
class Border:
    """The bottom border row `v_px`, the triangle's apex column and the roll hint."""

    v_px: float
    apex_u_px: float
    roll_deg: float
    left_edge: tuple[float, float, float, float]
    right_edge: tuple[float, float, float, float]


def detect_border(image: np.ndarray, *, min_length_px: float = 40.0) -> Border:
    """The bottom border in a capture of the triangle pattern; `CalibrationError` if not found."""
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    grey = cv2.GaussianBlur(grey, (5, 5), 0)
    edges = cv2.Canny(grey, 50, 150)
    found = cv2.HoughLinesP(edges, 1, np.pi / 360, threshold=40,
                            minLineLength=min_length_px, maxLineGap=8)
    if found is None:
        raise CalibrationError(
            "triangle capture: no straight edges found; show the triangle pattern full-screen "
            "with the room lit and the camera on the top bezel, then capture again")
    segments = found.reshape(-1, 4).astype(np.float64)
    dx = segments[:, 2] - segments[:, 0]
    dy = segments[:, 3] - segments[:, 1]
    # Orient every segment left to right so the sign of dy says which edge it can be.
    flip = dx < 0
    dx[flip], dy[flip] = -dx[flip], -dy[flip]
    length = np.hypot(dx, dy)
    angle = np.degrees(np.arctan2(dy, dx))
    steep = (np.abs(angle) >= _MIN_INCLINATION_DEG) & (np.abs(angle) <= _MAX_INCLINATION_DEG)
    # Image v grows downward: the left edge falls to the left (dy < 0 going right).
    left = _edge_line(segments, length, steep & (angle < 0))
    right = _edge_line(segments, length, steep & (angle > 0))
    if left is not None:
        left = _subpixel(grey, left, segments[steep & (angle < 0)])
    if right is not None:
        right = _subpixel(grey, right, segments[steep & (angle > 0)])
    if left is None or right is None:
        missing = "left" if left is None else "right"
        raise CalibrationError(
            f"triangle capture: the triangle's {missing} edge is not visible; centre the camera "
            "on the top bezel so it sees the bottom-middle corner, then capture again")
    u, v = _intersect(left, right)
    if not (0 <= u < image.shape[1] and 0 <= v < image.shape[0]):
        raise CalibrationError(
            f"triangle capture: the triangle's edges meet outside the image (u={u:.0f}, "
            f"v={v:.0f}); tilt the camera so the bottom border is in view, then capture again")
    # Both edges pointed away from the apex (downward); under the paper's assumption their
    # bisector is the image's vertical.
    bisector = _downward(left[2:]) + _downward(right[2:])
    roll_deg = math.degrees(math.atan2(bisector[0], bisector[1]))
    lx1, ly1, lx2, ly2 = (float(x) for x in _best(segments, length, steep & (angle < 0)))
    rx1, ry1, rx2, ry2 = (float(x) for x in _best(segments, length, steep & (angle > 0)))
    return Border(v_px=float(v), apex_u_px=float(u), roll_deg=roll_deg,
                  left_edge=(lx1, ly1, lx2, ly2), right_edge=(rx1, ry1, rx2, ry2))


def _downward(vec: np.ndarray) -> np.ndarray:
    unit = np.asarray(vec, dtype=np.float64) / float(np.hypot(vec[0], vec[1]))
    result: np.ndarray = unit if unit[1] > 0 else -unit
    return result


def _best(segments: np.ndarray, length: np.ndarray, keep: np.ndarray) -> np.ndarray:
    index = np.flatnonzero(keep)
    best: np.ndarray = segments[index[np.argmax(length[index])]]
    return best


def _edge_line(segments: np.ndarray, length: np.ndarray,
               keep: np.ndarray) -> np.ndarray | None:
    """(x0, y0, vx, vy): a line fitted to the longest segment and the segments collinear with it."""
    if not keep.any():
        return None
    x1, y1, x2, y2 = _best(segments, length, keep)
    direction = np.array([x2 - x1, y2 - y1]) / math.hypot(x2 - x1, y2 - y1)
    normal = np.array([-direction[1], direction[0]])
    ends = segments[keep].reshape(-1, 2)
    distance = np.abs((ends - np.array([x1, y1])) @ normal).reshape(-1, 2).max(axis=1)
    chosen = segments[keep][distance <= _COLLINEAR_PX].reshape(-1, 2).astype(np.float32)
    vx, vy, x0, y0 = cv2.fitLine(chosen, cv2.DIST_L2, 0, 0.01, 0.01).ravel()
    return np.array([x0, y0, vx, vy], dtype=np.float64)


def _subpixel(grey: np.ndarray, line: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """The line refitted through sub-pixel edge positions (Canny's pixels sit half a pixel off).

    Along every column the line spans, the steepest vertical grey step within ±4 rows of the line
    is located to a fraction of a pixel (parabola through the step and its neighbours).
    """
    x0, y0, vx, vy = line
    if abs(vx) < 0.5:                       # steep line: keep Hough's fit
        return line
    ends = segments.reshape(-1, 2)
    lo, hi = int(max(ends[:, 0].min(), 0)), int(min(ends[:, 0].max(), grey.shape[1] - 1))
    u = np.arange(lo, hi + 1)
    centre = np.rint(y0 + (u - x0) * vy / vx).astype(np.int64)
    offsets = np.arange(-4, 5)
    rows = centre[:, None] + offsets[None, :]
    ok = (rows[:, 0] >= 0) & (rows[:, -1] < grey.shape[0])
    if ok.sum() < 10:
        return line
    u, rows = u[ok], rows[ok]
    profile = grey[rows, u[:, None]].astype(np.float64)
    step = np.abs(np.diff(profile, axis=1))           # step k lies between rows k and k + 1
    k = np.clip(np.argmax(step, axis=1), 1, step.shape[1] - 2)
    idx = np.arange(k.size)
    a, b, c = step[idx, k - 1], step[idx, k], step[idx, k + 1]
    denom = a - 2 * b + c
    # Divided only where the parabola is curved (np.where would divide everywhere, warning
    # about the zeros it then discards).
    frac = np.divide(0.5 * (a - c), denom, out=np.zeros_like(denom),
                     where=np.abs(denom) > 1e-9)
    v = rows[idx, k] + 0.5 + np.clip(frac, -0.5, 0.5)
    strong = b > 0.5 * np.median(b)
    if strong.sum() < 10:
        return line
    slope, intercept = np.polyfit(u[strong], v[strong], 1)
    residual = np.abs(v - (slope * u + intercept))
    keep = strong & (residual <= 1.0)
    if keep.sum() >= 10:
        slope, intercept = np.polyfit(u[keep], v[keep], 1)
    norm = float(np.hypot(1.0, slope))
    return np.array([float(u[0]), slope * u[0] + intercept, 1.0 / norm, slope / norm])


def _intersect(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    # Solve a0 + s·a_dir = b0 + t·b_dir.
    matrix = np.array([[a[2], -b[2]], [a[3], -b[3]]])
    if abs(np.linalg.det(matrix)) < 1e-9:
        raise CalibrationError(
            "triangle capture: the two triangle edges are parallel; show the triangle pattern "
            "(corners top-left, top-right, bottom-middle) and capture again")
    s, _ = np.linalg.solve(matrix, np.array([b[0] - a[0], b[1] - a[1]]))
    return float(a[0] + s * a[2]), float(a[1] + s * a[3])
