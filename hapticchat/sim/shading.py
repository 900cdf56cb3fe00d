"""How the finger is lit: room ambient, a ceiling key light, and the screen's own light.

Skin is shaded with wrapped diffuse (light bleeds past the terminator as in skin), a faint sheen,
joint creases and a blanched pad where the tip presses the glass; the nail (natural or red
polish) is glossier. The screen's light is the displayed image blurred more the farther a
surface point is from the glass (a near point sees a small patch of screen, a far one a large
patch), falling on surfaces that face the screen: white content tints the fingertip, black leaves
it to the room light (the paper's observation).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.sim.environment import srgb_to_linear
from hapticchat.sim.hand import MAT_NAIL, MAT_STYLUS, HandModel
from hapticchat.sim.scene import Finger, SceneSpec, skin_bgr

__all__ = ["ScreenLight", "shade"]

_CELLS_X = 64
_PAD = 16
_SIGMAS_MM = (6.0, 25.0, 80.0, 200.0)
_KEY_DIR = np.array([-0.25, -1.0, 0.75]) / np.linalg.norm([-0.25, -1.0, 0.75])


@dataclass(frozen=True)
class ScreenLight:
    """The displayed image as a light source, at several blur radii (linear light, BGR)."""

    levels: tuple[np.ndarray, ...]
    mm_per_cell: float
    gain: float

    @classmethod
    def from_displayed(cls, displayed_lin_small: np.ndarray, width_mm: float,
                       gain: float) -> ScreenLight:
        w = displayed_lin_small.shape[1]
        mm_per_cell = width_mm / w
        padded = cv2.copyMakeBorder(displayed_lin_small, _PAD, _PAD, _PAD, _PAD,
                                    cv2.BORDER_CONSTANT, value=(0, 0, 0))
        levels = tuple(cv2.GaussianBlur(padded, (0, 0), s / mm_per_cell) for s in _SIGMAS_MM)
        return cls(levels, mm_per_cell, gain)

    def sample(self, p_mm: np.ndarray) -> np.ndarray:
        """Light (N, 3) reaching points (N, 3) from the screen, before the facing factor."""
        n = p_mm.shape[0]
        rows = -(-n // 1024)  # remap wants both map sides below 32767: fold into rows
        mx = np.zeros(rows * 1024, np.float32)
        my = np.zeros(rows * 1024, np.float32)
        mx[:n] = p_mm[:, 0] / self.mm_per_cell - 0.5 + _PAD
        my[:n] = p_mm[:, 1] / self.mm_per_cell - 0.5 + _PAD
        mx, my = mx.reshape(rows, 1024), my.reshape(rows, 1024)
        z = np.maximum(p_mm[:, 2], _SIGMAS_MM[0])
        level = np.interp(np.log(z), np.log(_SIGMAS_MM), np.arange(len(_SIGMAS_MM)))
        out = np.zeros((p_mm.shape[0], 3), np.float32)
        for k, img in enumerate(self.levels):
            wk = np.clip(1.0 - np.abs(level - k), 0.0, 1.0).astype(np.float32)
            if not wk.any():
                continue
            s = cv2.remap(img, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            out += s.reshape(-1, 3)[:n] * wk[:, None]
        falloff = 1.0 / (1.0 + (p_mm[:, 2] / 260.0) ** 2)
        return out * (self.gain * falloff)[:, None].astype(np.float32)


def shade(scene: SceneSpec, finger: Finger, model: HandModel, p: np.ndarray, n: np.ndarray,
          view: np.ndarray, material: np.ndarray, light: ScreenLight) -> np.ndarray:
    """Linear BGR radiance (N, 3) of surface points `p` with normals `n`, seen along `view`."""
    skin = srgb_to_linear(skin_bgr(finger.skin)).astype(np.float64)
    albedo = np.broadcast_to(skin, p.shape).copy()
    if model.nail:
        natural = 0.55 * skin + 0.45 * srgb_to_linear((200, 210, 236))
        polish = srgb_to_linear((40, 22, 178))
        nail = polish if finger.nail == "red" else natural
        albedo[material == MAT_NAIL] = nail
        # Joint creases on the back of the finger: thin darker bands.
        for j in model.joints:
            d = np.abs((p - j) @ model.tip_axis)
            back = np.clip((n @ model.dorsal), 0, 1)
            albedo *= (1.0 - 0.22 * np.exp(-(d / 1.6) ** 2) * back)[:, None]
        if finger.touching:
            # The pressed pad blanches: paler and less red near the contact.
            contact = np.array([finger.x_mm, finger.y_mm, 0.0])
            k = np.exp(-(np.linalg.norm(p - contact, axis=1) / 5.0) ** 2) * 0.35
            pale = skin * 0.6 + srgb_to_linear((170, 200, 235)) * 0.4
            albedo += (pale - albedo) * k[:, None]
    if finger.stylus is not None:
        albedo[material == MAT_STYLUS] = srgb_to_linear(finger.stylus.colour_bgr)
    room = srgb_to_linear(scene.room_bgr).astype(np.float64)
    amb = scene.ambient
    sky = amb * room * (0.55 + 0.45 * np.clip(-n[:, 1], -1, 1))[:, None]
    # Light bounced off the desk and the user's clothes onto surfaces facing down or the user.
    bounce = amb * 0.35 * room * np.clip(0.5 + 0.5 * n[:, 1] + 0.3 * n[:, 2], 0, 1)[:, None]
    wrap = 0.35
    ndl = n @ _KEY_DIR
    key = amb * 1.1 * room * np.clip((ndl + wrap) / (1 + wrap), 0, 1)[:, None]
    facing = np.clip((-n[:, 2] + 0.3) / 1.3, 0, 1)
    screen = light.sample(p).astype(np.float64) * facing[:, None]
    # Occlusion toward the glass: surfaces very close to it see less of the room.
    occl = (0.55 + 0.45 * np.clip(p[:, 2] / 12.0, 0, 1))[:, None]
    radiance = albedo * ((sky + bounce) * occl + key + screen)
    half = _KEY_DIR + view
    half /= np.linalg.norm(half, axis=1, keepdims=True)
    ndh = np.clip(np.einsum("ij,ij->i", n, half), 0, 1)
    spec_k = np.full(p.shape[0], 0.03)
    spec_e = np.full(p.shape[0], 18.0)
    glossy = (material == MAT_NAIL) | (material == MAT_STYLUS)
    spec_k[glossy] = 0.35 if finger.nail == "red" else 0.18
    spec_e[glossy] = 90.0
    spec = spec_k * ndh ** spec_e * amb * 2.0
    # The screen mirrored in glossy surfaces facing it.
    spec_screen = np.where(glossy, 0.08, 0.015) * facing
    radiance += spec[:, None] * room + spec_screen[:, None] * screen
    out: np.ndarray = radiance.astype(np.float32)
    return out
