"""A tiny pinhole scene drawn with numpy for the tracker's unit tests (docs/geometry.md)."""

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


def write_touchset(directory: object, cam: Pinhole, touches: list[tuple[float, float]],
                   empty: int = 2) -> None:
    """A touchset/1 folder of this scene: triangle, the paper's two references, test frames."""
    from pathlib import Path

    from hapticchat.settings import ScreenSettings
    from hapticchat.sim.touchset import CameraSize, TouchPoint, TouchsetWriter

    screen = ScreenSettings(width_mm=cam.width_mm, height_mm=cam.height_mm)
    writer = TouchsetWriter(Path(str(directory)), screen=screen,
                            camera=CameraSize(cam.image_w, cam.image_h),
                            source={"kind": "rendered", "generator": "tests/touch/scene.py"})
    displayed = np.full((screen.height_px, screen.width_px, 3), 255, np.uint8)
    writer.add_pattern("triangle", displayed, triangle_capture(cam))

    def shot(x_px: float, y_px: float) -> np.ndarray:
        x_mm, y_mm = x_px * screen.mm_per_px_x, y_px * screen.mm_per_px_y
        width = 14.0 * cam.f_px / (y_mm + cam.e_mm)
        return finger_image(cam, cam.u(x_mm, y_mm), round(cam.v(y_mm)), width)

    h = screen.height_px
    for x_px, y_px in ((640.0, h / 3), (640.0 + 101.0, 22 * h / 30)):
        writer.add_reference(x_px, y_px, shot(x_px, y_px))
    for x_px, y_px in touches:
        writer.add_frame(shot(x_px, y_px), TouchPoint(x_px, y_px),
                         group={"background": "black", "user": "0"})
    for _ in range(empty):
        writer.add_frame(finger_image(cam, 640.0, 0.0, 0.0), None,
                         group={"background": "black", "user": "0"})
    writer.close()
