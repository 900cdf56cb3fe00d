"""A tiny pinhole scene drawn with numpy, for the tracker's unit tests (GEOMETRY.md's model)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SKIN_BGR = (90, 130, 205)


@dataclass(frozen=True)
class Pinhole:
    f_px: float = 1108.0
    cx_px: float = 640.0
    cy_px: float = 360.0
    zc_mm: float = 35.0
    e_mm: float = 20.0
    width_mm: float = 380.0
    height_mm: float = 300.0
    image_w: int = 1280
    image_h: int = 720

    def u(self, x_mm: float, y_mm: float) -> float:
        return self.cx_px + self.f_px * (x_mm - self.width_mm / 2) / (y_mm + self.e_mm)

    def v(self, y_mm: float, z_mm: float = 0.0) -> float:
        return self.cy_px + self.f_px * (self.zc_mm - z_mm) / (y_mm + self.e_mm)

    @property
    def border_v(self) -> float:
        return self.v(self.height_mm)

    def screen_coords(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x_mm, y_mm, on_screen) of every image pixel's ray hitting the plane z = 0."""
        v, u = np.mgrid[0:self.image_h, 0:self.image_w].astype(np.float64)
        below = v > self.cy_px + 1e-6
        depth = np.where(below, self.f_px * self.zc_mm / np.maximum(v - self.cy_px, 1e-6), 1e9)
        y = depth - self.e_mm
        x = self.width_mm / 2 + (u - self.cx_px) * depth / self.f_px
        on = below & (y >= 0) & (y <= self.height_mm) & (x >= 0) & (x <= self.width_mm)
        return x, y, on


def triangle_capture(cam: Pinhole, room: int = 90) -> np.ndarray:
    x, y, on = cam.screen_coords()
    w, h = cam.width_mm, cam.height_mm
    # Inside the triangle (0,0)-(W,0)-(W/2,H): |x − W/2| ≤ (W/2)·(1 − y/H).
    inside = np.abs(x - w / 2) <= (w / 2) * (1 - y / h)
    image = np.full((cam.image_h, cam.image_w, 3), room, np.uint8)
    image[on] = 255
    image[on & inside] = 0
    return image


def finger_image(cam: Pinhole, u_px: float, tip_v_px: float, width_px: float,
                 screen_bgr: tuple[int, int, int] = (0, 0, 0), room: int = 90,
                 mirror_px: int = 0) -> np.ndarray:
    """A black screen (or `screen_bgr`) and a vertical finger strip from above down to the tip."""
    _, _, on = cam.screen_coords()
    image = np.full((cam.image_h, cam.image_w, 3), room, np.uint8)
    image[on] = screen_bgr
    cols = np.arange(cam.image_w)
    inside = np.abs(cols - u_px) <= width_px / 2
    top = int(cam.border_v) - 80
    image[top: round(tip_v_px) + 1, inside] = SKIN_BGR
    if mirror_px:
        dim = tuple(int(c * 0.8) for c in SKIN_BGR)
        wide = np.abs(cols - u_px) <= width_px
        start = round(tip_v_px) + 1
        image[start: start + mirror_px, wide] = dim
    return image
