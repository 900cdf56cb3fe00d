"""The webcam's sensor and encoder: optics blur, exposure, noise, gamma, MJPEG.

Input is linear light (H, W, 3) float32 in B, G, R; output is the 8-bit BGR frame a UVC webcam
delivers. Defocus and motion blur act on light before it reaches the sensor; noise is added to the
encoded signal with a shot-noise term; JPEG compression at the camera's quality closes the chain
(webcams stream MJPEG at 1280×720). Full-frame steps use OpenCV's vectorised kernels (one core).
"""

from __future__ import annotations

import math
from typing import Any

import cv2
import numpy as np

from hapticchat.sim.scene import SensorSpec

__all__ = ["Sensor"]

# OpenCV's type stubs lack some overloads used here (randn's scalars, pow).
# Per-channel scalars are NOT broadcast by OpenCV (a float means (v, 0, 0, 0)): use numpy.
_cv: Any = cv2

class Sensor:
    def __init__(self, spec: SensorSpec) -> None:
        self.spec = spec
        gain = np.asarray(spec.white_balance_bgr, np.float64) * spec.exposure
        self._gain = gain.astype(np.float32)
        self._motion = self._motion_kernel(spec.motion_blur_px, spec.motion_angle_deg)
        self._pool: np.ndarray | None = None

    def _noise(self, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
        """Unit-σ Gaussian noise (scaled to 8-bit σ): a window of a fixed pool at an offset
        drawn from `rng`, drawing a fresh full frame of normals costs more than the rest."""
        h, w = shape[0], shape[1] * shape[2]
        if self._pool is None or self._pool.shape[0] < 2 * h:
            pool = np.empty((2 * h, 2 * w), np.float32)
            cv2.setRNGSeed(1234567)
            _cv.randn(pool, 0.0, self.spec.noise_sigma / 255.0)
            self._pool = pool
        dy = int(rng.integers(0, h))
        dx = int(rng.integers(0, w // shape[2])) * shape[2]
        out: np.ndarray = self._pool[dy:dy + h, dx:dx + w].reshape(shape).copy()
        return out

    @staticmethod
    def _motion_kernel(length_px: float, angle_deg: float) -> np.ndarray | None:
        if length_px < 1.0:
            return None
        size = math.ceil(length_px) | 1
        k = np.zeros((size, size), np.float32)
        c = size // 2
        dx, dy = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
        for s in np.linspace(-length_px / 2, length_px / 2, 4 * size):
            k[round(c + s * dy), round(c + s * dx)] += 1.0
        out: np.ndarray = k / k.sum()
        return out

    def capture(self, linear: np.ndarray, rng: np.random.Generator,
                motion_blur_px: float | None = None,
                motion_angle_deg: float | None = None) -> np.ndarray:
        """The 8-bit BGR frame for linear light `linear`; noise is drawn from `rng`."""
        spec = self.spec
        img = linear
        if spec.defocus_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), spec.defocus_px)
        if motion_blur_px is None and motion_angle_deg is None:
            kernel = self._motion
        else:
            kernel = self._motion_kernel(
                spec.motion_blur_px if motion_blur_px is None else motion_blur_px,
                spec.motion_angle_deg if motion_angle_deg is None else motion_angle_deg)
        if kernel is not None:
            img = cv2.filter2D(img, -1, kernel)
        img = img * self._gain
        np.clip(img, 1e-5, 1.0, out=img)  # no zeros: pow(0) takes a slow path
        enc: np.ndarray = _cv.pow(img, 1.0 / spec.gamma)
        if spec.noise_sigma > 0:
            # Read noise plus a shot-noise share growing with the signal.
            noise = self._noise(enc.shape, rng)
            sigma: np.ndarray = _cv.sqrt(enc)
            sigma *= 0.8
            sigma += 0.6
            noise *= sigma
            enc += noise
            np.maximum(enc, 0.0, out=enc)
        out = _cv.convertScaleAbs(enc, alpha=255.0)
        if spec.jpeg_quality is not None:
            ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, spec.jpeg_quality])
            if ok:
                out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
        result: np.ndarray = out
        return result
