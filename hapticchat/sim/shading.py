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
        lit: np.ndarray = out * (self.gain * falloff)[:, None].astype(np.float32)
        return lit


def shade(scene: SceneSpec, finger: Finger, model: HandModel, p: np.ndarray, n: np.ndarray,
          view: np.ndarray, material: np.ndarray, light: ScreenLight) -> np.ndarray:
    """Linear BGR radiance (N, 3) of surface points `p` with normals `n`, seen along `view`."""
    f32 = np.float32
    p32, n = p.astype(f32), n.astype(f32)
    skin = srgb_to_linear(skin_bgr(finger.skin))
    albedo = np.empty(p.shape, f32)
    albedo[:] = skin
    if model.nail:
        natural = 0.72 * skin + 0.28 * srgb_to_linear((190, 200, 232))
        polish = srgb_to_linear((40, 22, 178))
        nail = material == MAT_NAIL
        albedo[nail] = polish if finger.nail == "red" else natural
        # Joint creases on the back of the finger: thin darker bands.
        back = np.clip(n @ model.dorsal.astype(f32), 0, 1)
        dark = np.ones(p.shape[0], f32)
        for j in model.joints:
            d = (p32 - j.astype(f32)) @ model.tip_axis.astype(f32)
            dark -= 0.22 * np.exp(-(d * (1 / 1.6)) ** 2) * back
        albedo *= dark[:, None]
        if finger.touching:
            # The pressed pad blanches: paler and less red near the contact.
            contact = np.array([finger.x_mm, finger.y_mm, 0.0], f32)
            near = np.nonzero(np.abs(p32[:, 2]) < 12.0)[0]
            dist2 = ((p32[near] - contact) ** 2).sum(axis=1)
            k = np.exp(-dist2 * (1 / 25.0)) * 0.35
            pale = skin * 0.6 + srgb_to_linear((170, 200, 235)) * 0.4
            albedo[near] += (pale - albedo[near]) * k[:, None]
    # Skin is not flat colour: a faint mottle a few millimetres across (fixed in space, so it
    # stays put between frames of a still finger).
    px, py, pz = p32[:, 0], p32[:, 1], p32[:, 2]
    mottle = np.sin(0.9 * px + 1.7 * py - 0.4 * pz) * np.sin(1.3 * py - 0.8 * pz + 0.5 * px)
    albedo *= (1.0 + 0.03 * mottle)[:, None]
    if finger.stylus is not None:
        albedo[material == MAT_STYLUS] = srgb_to_linear(finger.stylus.colour_bgr)
    room = srgb_to_linear(scene.room_bgr)
    amb = scene.ambient
    ny, nz = n[:, 1], n[:, 2]
    # Sky from above, bounce from the desk and the user's clothes, both dimmed near the glass.
    occl = 0.55 + 0.45 * np.clip(p32[:, 2] * (1 / 12.0), 0, 1)
    hemi = (0.55 + 0.45 * np.clip(-ny, -1, 1) + 0.35 * np.clip(0.5 + 0.5 * ny + 0.3 * nz, 0, 1)
            ) * occl
    wrap = 0.35
    key = 1.1 * np.clip((n @ _KEY_DIR.astype(f32) + wrap) * (1 / (1 + wrap)), 0, 1)
    facing = np.clip((-nz + 0.3) * (1 / 1.3), 0, 1)
    screen = light.sample(p) * facing[:, None]
    room_light = (amb * (hemi + key))[:, None] * room
    radiance = albedo * (room_light + screen)
    half = _KEY_DIR.astype(f32) + view.astype(f32)
    half /= np.linalg.norm(half, axis=1, keepdims=True)
    ndh = np.clip(np.einsum("ij,ij->i", n, half), 0, 1)
    glossy = (material == MAT_NAIL) | (material == MAT_STYLUS)
    spec = 0.03 * ndh ** 18
    if glossy.any():
        spec[glossy] = (0.35 if finger.nail == "red" else 0.18) * ndh[glossy] ** 90
    spec *= amb * 2.0
    # The screen mirrored in glossy surfaces facing it.
    spec_screen = np.where(glossy, f32(0.08), f32(0.015)) * facing
    radiance += spec[:, None] * room + spec_screen[:, None] * screen
    out: np.ndarray = radiance
    return out
