"""The best tracker's calibration: border line at any roll, empty band, projective map.

`calibrate_best` takes the capture of the triangle pattern (for the paper's border estimate),
the captures of the white and black screens without a finger (`calib/white.png`,
`calib/black.png`), and every reference touch (up to 9). The bottom border is the line where the
white-minus-black difference first rises, fitted at sub-pixel precision per column and robustly
(any camera roll). The band of the black capture just above it is the empty room the fingers are
compared with. The fingertip's image point maps to the screen plane by a homography fitted to the
references (a plane seen by a pinhole camera is a homography, at any pitch, roll or yaw; with
fewer than 4 references it fails), refitted without references whose residual exceeds 3 mm.
The finger's width in mm near the tip (via the same map) of the references gives the touch
width; a hovering finger looks farther away than it is, hence wider in mm.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.settings import ScreenSettings
from hapticchat.touch.best.finger import BestFinger, FingerParams, border_segments, follow_finger
from hapticchat.touch.best.screen_model import (
    BlackFn,
    ContentPyramid,
    ExpectFn,
    ScreenModel,
    fit_screen_model,
)
from hapticchat.touch.best.silhouette import SilhouetteParams, WidthRatio, silhouette_tip
from hapticchat.touch.border import detect_border
from hapticchat.touch.calibration import ReferenceCapture

__all__ = ["BestCalibration", "SilhouetteCalibration", "calibrate_best", "finger_width_mm",
           "fit_border_line", "locate_fingers", "tip_predictor", "to_screen_mm", "width_mm_at"]


@dataclass(frozen=True)
class BestCalibration:
    """Border line v = a + b·u, the empty band above it, the image→screen-mm homography."""

    screen: ScreenSettings
    camera_width_px: int
    camera_height_px: int
    border_a_px: float
    border_b: float
    band_rows: np.ndarray       # (rows, width) int row indices of the band, per column
    empty_band: np.ndarray      # (rows, width, 3) uint8: the black capture's band
    homography: np.ndarray      # 3×3, image (u, v, 1) → screen (x_mm, y_mm, 1)
    touch_width_mm: float
    references_used: int
    residual_mm: float
    silhouette: SilhouetteCalibration | None = None   # with red/green/blue captures


@dataclass(frozen=True, eq=False)
class SilhouetteCalibration:
    """The screen model and the map of tips found by their silhouette (displayed image known)."""

    model: ScreenModel
    homography: np.ndarray
    touch_width_mm: float
    references_used: int
    residual_mm: float


def fit_border_line(white: np.ndarray, black: np.ndarray, guess_v_px: float) -> tuple[float, float]:
    """(a, b) of the border v = a + b·u: the top edge of the lit screen, sub-pixel, robust."""
    diff = np.abs(white.astype(np.int16) - black.astype(np.int16)).sum(axis=2).astype(np.float32)
    height, width = diff.shape
    centre = round(guess_v_px)
    lo, hi = max(centre - 40, 1), min(centre + 41, height - 1)
    step = np.diff(diff[lo:hi], axis=0)                  # step k lies between rows lo+k, lo+k+1
    k = np.clip(np.argmax(step, axis=0), 1, step.shape[0] - 2)
    cols = np.arange(width)
    a, b, c = step[k - 1, cols], step[k, cols], step[k + 1, cols]
    denom = a - 2 * b + c
    frac = np.where(np.abs(denom) > 1e-6, 0.5 * (a - c) / denom, 0.0)
    v = lo + k + 0.5 + np.clip(frac, -0.5, 0.5)
    strong = b > 0.5 * np.median(b)
    if strong.sum() < width // 4:
        raise CalibrationError("white/black captures: the screen's top edge is not visible; "
                               "show the white and black screens full-screen and capture again")
    u = cols[strong].astype(np.float64)
    vv = v[strong].astype(np.float64)
    keep = np.ones(u.size, bool)
    for _ in range(3):
        slope, inter = np.polyfit(u[keep], vv[keep], 1)
        keep = np.abs(vv - (slope * u + inter)) <= 1.0
    return float(inter), float(slope)


def _band(a: float, b: float, width: int, params: FingerParams) -> np.ndarray:
    u = np.arange(width)
    base = np.floor(a + b * u).astype(np.int64)
    offsets = np.arange(params.band_rows[0], params.band_rows[1])
    result: np.ndarray = base[None, :] - offsets[:, None]
    return result


def _band_pixels(image: np.ndarray, band_rows: np.ndarray) -> np.ndarray:
    """(rows, width, 3): per column the pixels of `image` at its band rows (all inside it)."""
    # A nearest-pixel remap at whole coordinates: exact, an eighth of the time of numpy's
    # fancy indexing.
    columns = np.broadcast_to(np.arange(image.shape[1], dtype=np.float32), band_rows.shape)
    band: np.ndarray = cv2.remap(image, columns, band_rows.astype(np.float32),
                                 cv2.INTER_NEAREST)
    return band


def locate_fingers(image: np.ndarray, band_rows: np.ndarray, empty_band: np.ndarray,
                   border_a: float, border_b: float, params: FingerParams,
                   predict_v: Callable[[float, float], float] | None = None,
                   expect: ExpectFn | None = None,
                   silhouette: SilhouetteParams | None = None,
                   width_ratio: WidthRatio | None = None,
                   black: BlackFn | None = None) -> list[BestFinger]:
    """Up to two fingers crossing the border of `image` (BGR): by colour, or by silhouette
    when `expect` (the screen model's view of the empty screen) is given; `black` is the
    black screen's light that `expect` includes (`silhouette_tip`)."""
    silhouette = silhouette or SilhouetteParams()
    width = image.shape[1]
    rows = band_rows.shape[0]
    band = _band_pixels(image, band_rows)
    # Per column the mean |band − empty| over its rows and channels (integer sums: exact).
    diff = cv2.absdiff(band, empty_band).reshape(rows, width * 3)
    sums = cv2.reduce(diff, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S).reshape(width, 3).sum(axis=1)
    change = sums / (3.0 * rows)
    fingers = []
    for left, right in border_segments(change, params):
        start = int(np.ceil(border_a + border_b * max(left, right) if border_b > 0
                            else border_a + border_b * min(left, right))) + 2
        if expect is not None:
            touch_row = None if predict_v is None else predict_v(
                (left + right) / 2.0, float(right - left + 1))
            tip = silhouette_tip(image, expect, left, right, start, silhouette, width_ratio,
                                 touch_row, black)
            finger = None if tip is None else BestFinger(
                float(left), float(right), tip.tip_u_px, tip.tip_v_px, tip.width_px, tip.rows,
                tip.tip_v_px, width_px=tip.width_px, mirror_contrast=tip.mirror_contrast)
        else:
            finger = follow_finger(image, band[:, left: right + 1], (left, right), start,
                                   params, predict_v)
        if finger is not None:
            fingers.append(finger)
    return fingers


def to_screen_mm(homography: np.ndarray, u: float, v: float) -> tuple[float, float]:
    p = homography @ np.array([u, v, 1.0])
    return float(p[0] / p[2]), float(p[1] / p[2])


def finger_width_mm(homography: np.ndarray, finger: BestFinger) -> float:
    """The finger's width near the tip, in mm on the screen plane at the tip's depth."""
    across = finger.width_px if finger.width_px is not None else (
        finger.right_u_px - finger.left_u_px + 1.0)
    return width_mm_at(homography, finger.tip_u_px, finger.tip_v_px, across)


def width_mm_at(homography: np.ndarray, u: float, v: float, width_px: float) -> float:
    """The width in mm on the screen plane of `width_px` image columns centred on (u, v)."""
    x1, _ = to_screen_mm(homography, u - width_px / 2.0, v)
    x2, _ = to_screen_mm(homography, u + width_px / 2.0, v)
    return abs(x2 - x1)


def tip_predictor(homography: np.ndarray, touch_width_mm: float, border_v_px: float,
                  height_px: int) -> Callable[[float, float], float]:
    """(u, border width px) → the image row where a touching finger that wide has its tip."""
    rows = np.arange(int(border_v_px) + 1, height_px, dtype=np.float64)

    def predict(u: float, width_px: float) -> float:
        pts = np.stack([np.stack([np.full_like(rows, u - width_px / 2), rows], axis=1),
                        np.stack([np.full_like(rows, u + width_px / 2), rows], axis=1)])
        mapped = cv2.perspectiveTransform(pts.reshape(1, -1, 2), homography)[0]
        mapped = mapped.reshape(2, -1, 2)
        widths = np.abs(mapped[1, :, 0] - mapped[0, :, 0])
        return float(rows[int(np.argmin(np.abs(widths - touch_width_mm)))])

    return predict


def calibrate_best(triangle: np.ndarray, white: np.ndarray, black: np.ndarray,
                   references: Sequence[ReferenceCapture], screen: ScreenSettings,
                   params: FingerParams | None = None,
                   colours: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                   reference_displayed: Sequence[np.ndarray | None] | None = None,
                   silhouette_params: SilhouetteParams | None = None,
                   ) -> BestCalibration:
    """Calibrate from the triangle, white and black captures and every reference (≥ 4).

    `colours`, the captures of the red, green and blue screens, add the screen model and the
    silhouette method's own map (its tips are found differently, so the references are
    located again with it); `reference_displayed` is what the screen showed for each
    reference (None: black, the touchset's default)."""
    params = params or FingerParams()
    guess = detect_border(triangle).v_px
    a, b = fit_border_line(white, black, guess)
    width = int(black.shape[1])
    rows = _band(a, b, width, params)
    if rows.min() < 0:
        raise CalibrationError("the screen's bottom border is too close to the image top; "
                               "tilt the camera down a little and calibrate again")
    empty = _band_pixels(black, rows)
    height = int(black.shape[0])

    def by_colour(ref: ReferenceCapture, _: int) -> BestFinger | None:
        found = locate_fingers(ref.image, rows, empty, a, b, params)
        # A finger that runs off the image bottom has no visible tip: not a reference.
        found = [f for f in found if f.follow_v_px < height - 3]
        return found[0] if found else None

    homography, widths, used, residual = _fit_references(references, screen, by_colour)
    silhouette = None
    if colours is not None:
        shown = list(reference_displayed) if reference_displayed is not None else [None] * len(
            references)
        if len(shown) != len(references):
            raise ValueError("reference_displayed needs one entry per reference")
        black_screen = np.zeros((screen.height_px, screen.width_px, 3), np.uint8)
        model = fit_screen_model(black, *colours, homography, screen, a + min(0.0, b * (width - 1)))
        # References usually share one displayed image: its mip levels are made once.
        pyramids: dict[int, ContentPyramid] = {}

        def by_silhouette(ref: ReferenceCapture, k: int) -> BestFinger | None:
            displayed = shown[k]
            if displayed is None:
                displayed = black_screen
            content = pyramids.setdefault(id(displayed), ContentPyramid(displayed))
            found = locate_fingers(ref.image, rows, empty, a, b, params,
                                   expect=model.expect(content),
                                   silhouette=silhouette_params)
            return found[0] if found else None

        s_h, s_widths, s_used, s_residual = _fit_references(references, screen, by_silhouette)
        silhouette = SilhouetteCalibration(model, s_h, float(np.median(s_widths)), s_used,
                                           s_residual)
    return BestCalibration(
        screen=screen, camera_width_px=width, camera_height_px=height,
        border_a_px=a, border_b=b, band_rows=rows, empty_band=empty, homography=homography,
        touch_width_mm=float(np.median(widths)), references_used=used,
        residual_mm=residual, silhouette=silhouette,
    )


def _fit_references(references: Sequence[ReferenceCapture], screen: ScreenSettings,
                    locate: Callable[[ReferenceCapture, int], BestFinger | None],
                    ) -> tuple[np.ndarray, list[float], int, float]:
    """(homography, finger widths in mm, references used, median residual mm) of the
    references' tips as `locate` finds them."""
    image_pts, screen_pts, fingers = [], [], []
    for k, ref in enumerate(references):
        finger = locate(ref, k)
        if finger is None:
            continue            # outside the camera's view: the others still fit the map
        fingers.append(finger)
        image_pts.append((finger.tip_u_px, finger.tip_v_px))
        screen_pts.append((ref.x_px * screen.mm_per_px_x, ref.y_px * screen.mm_per_px_y))
    if len(image_pts) < 4:
        raise CalibrationError(
            f"the best tracker needs at least 4 visible reference touches, got "
            f"{len(image_pts)}: touch points inside the camera's view (or tilt it), capture again")
    src = np.array(image_pts, np.float64)
    dst = np.array(screen_pts, np.float64)
    # Robust: RANSAC (2 mm) when there are spare references, then a least-squares refit on
    # the references within 3 mm.
    if len(src) >= 6:
        found_h, _ = cv2.findHomography(src, dst, cv2.RANSAC, 2.0)
    else:
        found_h, _ = cv2.findHomography(src, dst, 0)
    if found_h is None:
        raise CalibrationError("reference touches are degenerate (collinear?); touch points "
                               "spread over the visible triangle and calibrate again")
    homography: np.ndarray = found_h
    mapped = cv2.perspectiveTransform(src[None], homography)[0]
    residual = np.hypot(*(mapped - dst).T)
    keep = residual <= 3.0
    if keep.sum() >= 4:
        refit, _ = cv2.findHomography(src[keep], dst[keep], 0)
        if refit is not None:
            homography = refit
            mapped = cv2.perspectiveTransform(src[None], homography)[0]
            residual = np.hypot(*(mapped - dst).T)
    kept = [f for f, k in zip(fingers, keep, strict=True) if k] or fingers
    widths = [finger_width_mm(homography, f) for f in kept]
    return homography, widths, int(keep.sum()), float(np.median(residual))
