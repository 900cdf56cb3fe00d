"""What the touch camera sees of the screen with no finger, for any displayed image.

The application knows what the screen shows (the remote video), so the camera's view of the
empty screen can be predicted and every finger pixel found as a change from it, also where the
content has the finger's colour. The model is the projector–camera one: in linear light a camera
pixel is `black + M · content`, where `content` is the displayed colour (decoded from sRGB) at
the screen point the pixel sees and `M` is a per-pixel 3×3 matrix measured from captures of the
red, green and blue screens minus the black one (it holds the LCD's loss and colour shift at
grazing angles and the camera's white balance). The screen point comes from the calibration's
image→screen homography; one camera row spans many screen rows at grazing angles, so the content
is sampled from the mip level (8-bit, as a display scaler makes it) that matches the pixel's
footprint. Camera values are decoded with a 2.2 gamma (the sRGB-like curve of webcams).
Predictions are made for one region at a time; a `ContentPyramid` keeps a displayed image's
levels so the same image is prepared once.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.settings import ScreenSettings

__all__ = ["BlackFn", "ContentPyramid", "ExpectFn", "ScreenModel", "fit_screen_model"]

# (v0, v1, u0, u1) -> the expected camera view of the empty screen there (BGR float32).
ExpectFn = Callable[[int, int, int, int], np.ndarray]
# (v0, v1, u0, u1) -> the black screen's light there (BGR float32, linear 0–1).
BlackFn = Callable[[int, int, int, int], np.ndarray]

GAMMA = 2.2
MIP_LEVELS = 7
_DECODE = ((np.arange(256, dtype=np.float32) / 255.0) ** GAMMA).astype(np.float32)


@dataclass(frozen=True, eq=False)
class ScreenModel:
    """Per camera pixel from `row0` down: where it samples each mip level of the displayed
    image, the footprint level, the black screen and the colour matrix (linear light)."""

    row0: int
    map_x: tuple[np.ndarray, ...]   # per mip level k: (rows, width) float32 sample column
    map_y: tuple[np.ndarray, ...]   # per mip level k: sample row
    level: np.ndarray               # (rows, width) float32: mip level of the footprint
    weight: tuple[np.ndarray, ...]  # per mip level k: (rows, width, 3) float32 hat weight
    #                                 1 − |level − k| (≥ 0), one per channel
    black: tuple[np.ndarray, ...]   # per camera channel B, G, R: (rows, width) float32
    gain: tuple[tuple[np.ndarray, ...], ...]   # gain[c][j]: camera channel j per unit of
    #                                            content channel c, (rows, width) float32

    def expect(self, displayed: np.ndarray | ContentPyramid) -> ExpectFn:
        """`predict` for one displayed image (BGR uint8, screen pixels), by region."""
        content = displayed if isinstance(displayed, ContentPyramid) else ContentPyramid(
            displayed)

        def expect(v0: int, v1: int, u0: int, u1: int) -> np.ndarray:
            return self.predict(content, v0, v1, u0, u1)

        return expect

    def black_light(self, v0: int, v1: int, u0: int, u1: int) -> np.ndarray:
        """The black screen's light (BGR float32, linear 0–1) in rows v0:v1, columns u0:u1:
        the panel's glow and the room's reflection in the glass, which every prediction adds
        to the content's light (rows above the model: none)."""
        out = np.zeros((v1 - v0, u1 - u0, 3), np.float32)
        r0, r1 = max(v0, self.row0) - self.row0, max(v1, self.row0) - self.row0
        if r1 > r0 and u1 > u0:
            out[v1 - v0 - (r1 - r0):] = cv2.merge([plane[r0:r1, u0:u1] for plane in self.black])
        return out

    def predict(self, content: ContentPyramid, v0: int, v1: int, u0: int,
                u1: int) -> np.ndarray:
        """The expected camera image (BGR float32, 0–255) in rows v0:v1, columns u0:u1.

        Each pixel samples the displayed image's mip levels around its footprint (8-bit
        levels, decoded to linear light after sampling); each level is sampled only on the
        rows that use it, so a small region costs little whatever the screen's size."""
        r0, r1 = max(v0, self.row0) - self.row0, max(v1, self.row0) - self.row0
        if r1 <= r0 or u1 <= u0:
            return np.zeros((v1 - v0, u1 - u0, 3), np.float32)
        level = self.level[r0:r1, u0:u1]
        # In-place products into one 3-channel image: per pixel the sums are the same,
        # without temporaries.
        linear = np.zeros((r1 - r0, u1 - u0, 3), np.float32)
        # The footprint level varies along the rows: level k weighs 1 − |level − k| (a hat).
        row_lo, row_hi = level.min(axis=1), level.max(axis=1)
        for k in range(int(np.floor(row_lo.min())), min(int(row_hi.max()) + 1, MIP_LEVELS - 1) + 1):
            rows = np.flatnonzero((row_lo < k + 1) & (row_hi > k - 1))
            if rows.size == 0:
                continue
            ra, rb = int(rows[0]), int(rows[-1]) + 1
            sampled = cv2.remap(content.level(k), self.map_x[k][r0 + ra: r0 + rb, u0:u1],
                                self.map_y[k][r0 + ra: r0 + rb, u0:u1], cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
            cv2.accumulateProduct(cv2.LUT(sampled, _DECODE),
                                  self.weight[k][r0 + ra: r0 + rb, u0:u1], linear[ra:rb])
        # One copy into planes (cv2.split costs three times as much on these small blocks).
        content_planes = np.ascontiguousarray(linear.transpose(2, 0, 1))
        planes = []
        for j in range(3):
            camera = self.black[j][r0:r1, u0:u1].copy()
            for c in range(3):
                cv2.accumulateProduct(self.gain[c][j][r0:r1, u0:u1], content_planes[c], camera)
            planes.append(camera)
        block = cv2.merge(planes)
        np.clip(block, 1e-6, 1.0, out=block)
        block = cv2.pow(block, 1.0 / GAMMA)
        np.multiply(block, np.float32(255.0), out=block)
        if r1 - r0 == v1 - v0:
            return block
        out = np.zeros((v1 - v0, u1 - u0, 3), np.float32)    # rows above the model: none
        out[v1 - v0 - (r1 - r0):] = block
        return out


class ContentPyramid:
    """A displayed image (BGR uint8, screen pixels) and its 8-bit mip levels, made on demand
    and kept: the same image is prepared once however many regions are predicted."""

    def __init__(self, image: np.ndarray) -> None:
        self.image = np.ascontiguousarray(image[..., :3])
        self._levels = [self.image]

    def level(self, k: int) -> np.ndarray:
        while len(self._levels) <= k:
            self._levels.append(cv2.pyrDown(self._levels[-1]))
        return self._levels[k]


def _decode(image: np.ndarray) -> np.ndarray:
    result: np.ndarray = cv2.LUT(image, _DECODE).astype(np.float32)
    return result


def fit_screen_model(black: np.ndarray, red: np.ndarray, green: np.ndarray, blue: np.ndarray,
                     homography: np.ndarray, screen: ScreenSettings,
                     border_v_px: float) -> ScreenModel:
    """The model from captures of the black, red, green and blue screens (no finger) and the
    image→screen-mm homography; rows from just above the bottom border down are modelled."""
    for name, image in (("red", red), ("green", green), ("blue", blue)):
        if image.shape != black.shape:
            raise CalibrationError(f"the {name} capture is {image.shape[1]}×{image.shape[0]} "
                                   f"but the black one {black.shape[1]}×{black.shape[0]}")
    height, width = black.shape[:2]
    row0 = int(np.clip(np.floor(border_v_px) - 2, 0, height - 1))
    u, v = np.meshgrid(np.arange(width, dtype=np.float64),
                       np.arange(row0, height, dtype=np.float64))
    p = np.stack([u, v, np.ones_like(u)], axis=-1) @ homography.T
    with np.errstate(divide="ignore", invalid="ignore"):
        sx = p[..., 0] / p[..., 2] / screen.mm_per_px_x
        sy = p[..., 1] / p[..., 2] / screen.mm_per_px_y
    sx = np.nan_to_num(sx, nan=-1e4, posinf=1e4, neginf=-1e4)
    sy = np.nan_to_num(sy, nan=-1e4, posinf=1e4, neginf=-1e4)
    # Footprint of a camera pixel on the screen: the larger of its steps across and down.
    step = np.maximum(np.abs(np.gradient(sy, axis=0)), np.abs(np.gradient(sx, axis=1)))
    level = np.clip(np.log2(np.maximum(step, 1.0)), 0.0, MIP_LEVELS - 1.001)
    lin_black = _decode(black[row0:])
    blue_gain, green_gain, red_gain = (_decode(c[row0:]) - lin_black for c in (blue, green, red))
    # Samples are clamped to the displayed area (the bezel shows its edge); level k of the
    # pyramid has pixel centres at (x + 0.5) / 2^k − 0.5.
    sx = np.clip(sx, 0.0, screen.width_px - 1.0)
    sy = np.clip(sy, 0.0, screen.height_px - 1.0)
    maps_x = tuple(((sx + 0.5) / 2 ** k - 0.5).astype(np.float32) for k in range(MIP_LEVELS))
    maps_y = tuple(((sy + 0.5) / 2 ** k - 0.5).astype(np.float32) for k in range(MIP_LEVELS))

    def planes(image: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(np.ascontiguousarray(image[..., j]) for j in range(3))

    level32 = level.astype(np.float32)
    weights = []
    for k in range(MIP_LEVELS):
        hat = np.maximum(1.0 - np.abs(level32 - np.float32(k)), np.float32(0.0))
        weights.append(cv2.merge([hat, hat, hat]))
    return ScreenModel(row0=row0, map_x=maps_x, map_y=maps_y, level=level32,
                       weight=tuple(weights),
                       black=planes(lin_black),
                       gain=tuple(planes(g) for g in (blue_gain, green_gain, red_gain)))
