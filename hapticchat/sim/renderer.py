"""The synthetic touch camera: one frame of what the webcam on the monitor sees, with its truth.

`Renderer(scene)` traces the static scene once (environment.py). `render(displayed, finger, rng)`
then (1) samples the displayed image through the cached ray → screen lookup with mip weights,
(2) applies the LCD's grazing-angle loss, (3) ray-casts the finger and hand (hand.py) inside their
screen-space box and their mirror image through z = 0, shading both (shading.py), (4) blends the
mirror finger into the glossy screen with its Fresnel weight (strongest where the content is dark,
since emission swamps it elsewhere), composites the real finger over everything and (5) passes
the linear image through the sensor (sensor.py). Truth is exact: the touch point, the projection
of the point under the tip, the bottom border's row at the touch column and the finger's mask.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import cv2
import numpy as np

from hapticchat.sim.environment import MIP_LEVELS, build_static, srgb_to_linear
from hapticchat.sim.hand import Box, HandModel, build_hand, primitive_bounds, raycast
from hapticchat.sim.scene import Finger, SceneSpec
from hapticchat.sim.sensor import Sensor
from hapticchat.sim.shading import ScreenLight, shade
from hapticchat.sim.touchset import TouchPoint

__all__ = ["ImagePoint", "Render", "RenderTruth", "Renderer", "ScreenPointMm"]

_SRGB_TO_LIN = srgb_to_linear(np.arange(256)).reshape(1, 256)


@dataclass(frozen=True)
class ImagePoint:
    u_px: float
    v_px: float


@dataclass(frozen=True)
class ScreenPointMm:
    x_mm: float
    y_mm: float


@dataclass(frozen=True, eq=False)
class RenderTruth:
    """Ground truth of one frame (touch fields are None when nothing touches).

    `tip_uv` is the image projection of the point under the tip on the glass (also for hovers);
    `border_v` the row where the bottom border (y = H) projects at the finger's x (at the screen's
    midline when there is no finger); `finger_mask` the pixels of the real finger, hand or stylus.
    """

    touch_px: TouchPoint | None
    touch_mm: ScreenPointMm | None
    tip_uv: ImagePoint | None
    border_v: float
    finger_mask: np.ndarray
    hover_mm: float | None = None


@dataclass(frozen=True, eq=False)
class Render:
    image: np.ndarray  # (H, W, 3) uint8 BGR, as the webcam delivers it
    truth: RenderTruth
    linear: np.ndarray | None = field(default=None, repr=False)


class Renderer:
    """Renders frames of one fixed scene (screen, camera, room, sensor)."""

    def __init__(self, scene: SceneSpec) -> None:
        self.scene = scene
        cam = scene.camera
        self.rays = cam.pixel_rays()
        self.static = build_static(scene, self.rays)
        self.origin = np.asarray(cam.position_mm, dtype=np.float64)
        self.sensor = Sensor(scene.sensor)
        st = self.static
        lcd = scene.lcd
        cos_v = st.cos_view
        self._gain = (lcd.peak * (lcd.min_gain + (1 - lcd.min_gain) * cos_v ** lcd.gain_power)
                      * (1 - st.fresnel) * st.display_cover).astype(np.float32)
        self._desat = (lcd.desaturation * (1 - cos_v)).astype(np.float32)
        self._glow = (lcd.black_glow * (1 - cos_v) * st.display_cover).astype(np.float32)
        # Glossy weight of the mirror finger: full on the glass, a third on the bezel.
        self._mirror_w = (st.fresnel * (st.display_cover + 0.35 * st.bezel_cover)).astype(
            np.float32)
        self._lum = np.array([0.0722, 0.7152, 0.2126], np.float32)
        # Rows where each mip level has weight: only those are sampled.
        self._mip_rows = []
        for k in range(MIP_LEVELS):
            rows = np.nonzero(st.mip_weight[..., k].max(axis=1) > 0)[0]
            self._mip_rows.append((int(rows.min()), int(rows.max()) + 1) if rows.size else (0, 0))
        self._cache: dict[int, tuple[np.ndarray, ScreenLight]] = {}

    # --- public --------------------------------------------------------------------------

    def render(self, displayed_bgr: np.ndarray, finger: Finger | None,
               rng: np.random.Generator, *, motion_blur_px: float | None = None,
               motion_angle_deg: float | None = None, keep_linear: bool = False) -> Render:
        """One camera frame while the screen shows `displayed_bgr` (any size, stretched).

        `motion_blur_px`/`motion_angle_deg` override the sensor's motion blur for this frame
        (image-space streak length and direction, 0° = along +u).
        """
        s = self.scene.screen
        if displayed_bgr.dtype != np.uint8:
            raise TypeError(f"displayed image must be 8-bit BGR, got {displayed_bgr.dtype}")
        if displayed_bgr.ndim == 2:
            disp = cv2.cvtColor(displayed_bgr, cv2.COLOR_GRAY2BGR)
        else:
            disp = np.ascontiguousarray(displayed_bgr[..., :3])
        if disp.shape[:2] != (s.height_px, s.width_px):
            disp = cv2.resize(disp, (s.width_px, s.height_px), interpolation=cv2.INTER_AREA)
        linear = self.static.background.copy()
        emitted, light = self._content(disp)
        linear[self.static.row0:] += emitted
        mask = np.zeros(linear.shape[:2], bool)
        if finger is not None:
            model = build_hand(finger)
            self._add_mirror(linear, finger, model, light)
            self._add_finger(linear, mask, finger, model, light)
        image = self.sensor.capture(linear, rng, motion_blur_px, motion_angle_deg)
        return Render(image, self.truth_for(finger, mask), linear if keep_linear else None)

    def truth_for(self, finger: Finger | None, mask: np.ndarray | None = None) -> RenderTruth:
        s = self.scene.screen
        cam = self.scene.camera
        if mask is None:
            mask = np.zeros((cam.height_px, cam.width_px), bool)
        if finger is None:
            _, v_b = cam.project_point(s.width_mm / 2, s.height_mm)
            return RenderTruth(None, None, None, v_b, mask)
        _, v_b = cam.project_point(finger.x_mm, s.height_mm)
        u, v = cam.project_point(finger.x_mm, finger.y_mm)
        tip = ImagePoint(u, v)
        if not finger.touching:
            return RenderTruth(None, None, tip, v_b, mask, finger.hover_mm)
        px = TouchPoint(finger.x_mm / s.mm_per_px_x, finger.y_mm / s.mm_per_px_y)
        return RenderTruth(px, ScreenPointMm(finger.x_mm, finger.y_mm), tip, v_b, mask)

    # --- stages ------------------------------------------------------------------------

    def _content(self, disp: np.ndarray) -> tuple[np.ndarray, ScreenLight]:
        """Emission band and screen light of a displayed image, cached for repeated content."""
        # Touchsets show the same few backgrounds thousands of times; a CRC of every byte
        # (a few ms) also tells apart live frames that differ by a small moving dot.
        key = hash((disp.shape, zlib.crc32(disp.data)))
        hit = self._cache.get(key)
        if hit is None:
            hit = (self._emission(disp), self._screen_light(disp))
            if len(self._cache) >= 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = hit
        return hit

    def _emission(self, disp: np.ndarray) -> np.ndarray:
        st = self.static
        level = disp
        emitted = np.zeros((*st.mip_weight.shape[:2], 3), np.float32)
        for k in range(MIP_LEVELS):
            if k:
                level = cv2.pyrDown(level)
            r0, r1 = self._mip_rows[k]
            if r1 <= r0:
                continue
            sampled = cv2.remap(level, st.map_x[k][r0:r1], st.map_y[k][r0:r1],
                                cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            emitted[r0:r1] += cv2.LUT(sampled, _SRGB_TO_LIN) * st.mip_weight[r0:r1, :, k:k + 1]
        lum = emitted @ self._lum
        emitted += (lum[..., None] - emitted) * self._desat
        emitted *= self._gain
        emitted += self._glow
        return emitted

    def _screen_light(self, disp: np.ndarray) -> ScreenLight:
        s = self.scene.screen
        h = max(4, round(64 * s.height_px / s.width_px))
        small = cv2.resize(disp, (64, h), interpolation=cv2.INTER_AREA)
        return ScreenLight.from_displayed(cv2.LUT(small, _SRGB_TO_LIN), s.width_mm,
                                          self.scene.screen_light * self.scene.lcd.peak)

    def _box(self, corners_mm: np.ndarray, row_min: int = 0) -> Box | None:
        cam = self.scene.camera
        uv = cam.project(corners_mm)
        if np.isnan(uv).any():
            u0, v0, u1, v1 = 0, row_min, cam.width_px, cam.height_px
        else:
            u0 = int(np.floor(uv[:, 0].min())) - 2
            u1 = int(np.ceil(uv[:, 0].max())) + 3
            v0 = int(np.floor(uv[:, 1].min())) - 2
            v1 = int(np.ceil(uv[:, 1].max())) + 3
        u0, u1 = max(u0, 0), min(u1, cam.width_px)
        v0, v1 = max(v0, row_min), min(v1, cam.height_px)
        if u1 <= u0 or v1 <= v0:
            return None
        return u0, v0, u1, v1

    def _cast(self, model: HandModel, box: Box) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        u0, v0, u1, v1 = box
        grid = self.rays[v0:v1, u0:u1]
        boxes: list[Box | None] = []
        for prim in model.primitives:
            b = self._box(primitive_bounds(prim), v0)
            if b is not None:
                bu0, bv0, bu1, bv1 = max(b[0], u0), max(b[1], v0), min(b[2], u1), min(b[3], v1)
                b = (bu0 - u0, bv0 - v0, bu1 - u0, bv1 - v0) if bu1 > bu0 and bv1 > bv0 else None
            boxes.append(b)
        rays = grid.reshape(-1, 3)
        hit = raycast(model, self.origin, grid, boxes)
        sel = np.nonzero(np.isfinite(hit.t))[0]
        p = self.origin + rays[sel].astype(np.float64) * hit.t[sel, None]
        return sel, p, hit.normal[sel], rays[sel].astype(np.float64), hit.material[sel]

    def _layer(self, box: Box, sel: np.ndarray, colour: np.ndarray,
               blur_px: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        u0, v0, u1, v1 = box
        h, w = v1 - v0, u1 - u0
        hard = np.zeros(h * w, np.float32)
        hard[sel] = 1.0
        premult = np.zeros((h * w, 3), np.float32)
        premult[sel] = colour
        hard2 = hard.reshape(h, w)
        # Premultiplied softening: antialiased silhouettes without dark fringes.
        alpha = cv2.GaussianBlur(hard2, (0, 0), blur_px)
        pm: np.ndarray = cv2.GaussianBlur(premult.reshape(h, w, 3), (0, 0), blur_px)
        return hard2 > 0, alpha[..., None], pm

    def _add_finger(self, linear: np.ndarray, mask: np.ndarray, finger: Finger,
                    model: HandModel, light: ScreenLight) -> None:
        box = self._box(model.bounds())
        if box is None:
            return
        sel, p, n, d, mat = self._cast(model, box)
        if sel.size == 0:
            return
        colour = shade(self.scene, finger, model, p, n, -d, mat, light)
        hard, alpha, pm = self._layer(box, sel, colour, 0.5)
        u0, v0, u1, v1 = box
        region = linear[v0:v1, u0:u1]
        region *= 1 - alpha
        region += pm
        mask[v0:v1, u0:u1] = hard

    def _add_mirror(self, linear: np.ndarray, finger: Finger, model: HandModel,
                    light: ScreenLight) -> None:
        st = self.static
        mirror = model.mirrored()
        box = self._box(mirror.bounds(), st.row0)
        if box is None:
            return
        sel, p, n, d, mat = self._cast(mirror, box)
        if sel.size == 0:
            return
        flip = np.array([1.0, 1.0, -1.0])
        # Shade the real surface point the mirror ray sees, from the reflected direction.
        colour = shade(self.scene, finger, model, p * flip, n * flip, -d * flip, mat, light)
        _, alpha, pm = self._layer(box, sel, colour, 1.1)
        u0, v0, u1, v1 = box
        r0, r1 = v0 - st.row0, v1 - st.row0
        weight = self._mirror_w[r0:r1, u0:u1]
        refl = st.reflection[r0:r1, u0:u1]
        region = linear[v0:v1, u0:u1]
        region += weight * (pm - alpha * refl)
