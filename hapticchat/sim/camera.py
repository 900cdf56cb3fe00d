"""The touch camera's model: a pinhole with radial distortion at any pose in the screen's frame.

World coordinates are the scene's (docs/renderer.md, GEOMETRY): millimetres, screen plane z = 0,
x right, y down from the top border of the displayed area, z toward the user. With pitch, yaw and
roll all zero the camera looks along +y (down the screen), image u grows with x and image v grows
toward the screen (−z), which is the paper's assumption of an optical axis parallel to the screen.
`project` maps world points to distorted pixel coordinates; `pixel_rays` gives the world direction
of the ray through every pixel centre, which the renderer caches because the camera is fixed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

from hapticchat.settings import ScreenSettings

__all__ = ["CameraModel"]


def _rotate(v: np.ndarray, axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rodrigues' rotation of vector `v` about unit `axis`."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    rotated: np.ndarray = v * c + np.cross(axis, v) * s + axis * float(np.dot(axis, v)) * (1.0 - c)
    return rotated


@dataclass(frozen=True)
class CameraModel:
    """Intrinsics (pixels), radial distortion (k1, k2) and pose (mm, degrees) of the webcam.

    Pose angles, applied in this order: `yaw_deg` turns the optical axis toward +x (right);
    `pitch_deg` tilts it toward the screen (−z, positive = looking more into the screen);
    `roll_deg` turns the image clockwise about the axis as seen from behind the camera.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    k1: float = 0.0
    k2: float = 0.0
    width_px: int = 1280
    height_px: int = 720
    position_mm: tuple[float, float, float] = (190.0, -20.0, 35.0)
    pitch_deg: float = 0.0
    yaw_deg: float = 0.0
    roll_deg: float = 0.0

    @classmethod
    def default_for(cls, screen: ScreenSettings, *, width_px: int = 1280, height_px: int = 720,
                    hfov_deg: float = 60.0, e_mm: float | None = None,
                    z_mm: float | None = None, k1: float = 0.0, k2: float = 0.0) -> CameraModel:
        """A webcam clipped centred on the top bezel, axis parallel to the screen.

        `e_mm` (camera above the top border) and `z_mm` (in front of the screen) default to values
        that keep reference 1 (F_v = H/3) inside the image with a margin for the mirror finger.
        """
        f = (width_px / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)
        e = e_mm if e_mm is not None else (20.0 if screen.height_mm >= 250.0 else 15.0)
        if z_mm is None:
            # The contact point at depth H/3 + e must land at most 85 % of the way to the bottom.
            z_mm = min(35.0, 0.85 * (height_px / 2.0) * (screen.height_mm / 3.0 + e) / f)
        return cls(fx=f, fy=f, cx=(width_px - 1) / 2.0, cy=(height_px - 1) / 2.0, k1=k1, k2=k2,
                   width_px=width_px, height_px=height_px,
                   position_mm=(screen.width_mm / 2.0, -e, float(z_mm)))

    # --- pose ------------------------------------------------------------------------------

    @cached_property
    def rotation(self) -> np.ndarray:
        """World → camera rotation (rows: camera x = image right, y = image down, z = axis)."""
        right = np.array([1.0, 0.0, 0.0])
        down = np.array([0.0, 0.0, -1.0])
        forward = np.array([0.0, 1.0, 0.0])
        yaw = math.radians(self.yaw_deg)
        right, forward = _rotate(right, down, yaw), _rotate(forward, down, yaw)
        pitch = -math.radians(self.pitch_deg)
        down, forward = _rotate(down, right, pitch), _rotate(forward, right, pitch)
        roll = math.radians(self.roll_deg)
        right, down = _rotate(right, forward, roll), _rotate(down, forward, roll)
        return np.stack([right, down, forward])

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def distortion(self) -> np.ndarray:
        return np.array([self.k1, self.k2, 0.0, 0.0, 0.0])

    def to_camera(self, points_mm: np.ndarray) -> np.ndarray:
        """World points (N, 3) in camera coordinates (N, 3), z = depth along the axis."""
        p = np.asarray(points_mm, dtype=np.float64).reshape(-1, 3)
        out: np.ndarray = (p - np.asarray(self.position_mm)) @ self.rotation.T
        return out

    def project(self, points_mm: np.ndarray) -> np.ndarray:
        """World points (N, 3) → distorted pixel coordinates (N, 2); NaN behind the camera."""
        pc = self.to_camera(points_mm)
        depth = pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = pc[:, 0] / depth
            y = pc[:, 1] / depth
        r2 = x * x + y * y
        d = 1.0 + self.k1 * r2 + self.k2 * r2 * r2
        uv = np.stack([self.cx + self.fx * x * d, self.cy + self.fy * y * d], axis=1)
        uv[depth <= 1e-6] = np.nan
        return uv

    def project_point(self, x_mm: float, y_mm: float, z_mm: float = 0.0) -> tuple[float, float]:
        uv = self.project(np.array([[x_mm, y_mm, z_mm]]))[0]
        return float(uv[0]), float(uv[1])

    def pixel_rays(self) -> np.ndarray:
        """Unit world directions (H, W, 3) of the rays through every pixel centre."""
        h, w = self.height_px, self.width_px
        vv, uu = np.mgrid[0:h, 0:w].astype(np.float64)
        if self.k1 == 0.0 and self.k2 == 0.0:
            xn = (uu - self.cx) / self.fx
            yn = (vv - self.cy) / self.fy
        else:
            pts = np.stack([uu.ravel(), vv.ravel()], axis=1).reshape(-1, 1, 2)
            crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-9)
            eye = np.eye(3)
            und = cv2.undistortPointsIter(pts, self.matrix, self.distortion, eye, eye, crit)
            xn = und[:, 0, 0].reshape(h, w)
            yn = und[:, 0, 1].reshape(h, w)
        dirs = np.stack([xn, yn, np.ones_like(xn)], axis=-1) @ self.rotation
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        out: np.ndarray = dirs.astype(np.float32)
        return out

    def screen_depth(self, y_mm: float) -> float:
        """The paper's D = y + e: distance along y from the camera to screen row y_mm."""
        return y_mm - self.position_mm[1]
