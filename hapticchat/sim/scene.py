"""What a synthetic touch-camera scene is made of: frozen dataclasses and the skin palette.

`SceneSpec` fixes everything that stays put within a touchset (screen, camera, bezel, desk, room
light, LCD and gloss, sensor); `Finger` is what moves from frame to frame (where it touches or
hovers, its tilt, size, skin, nail, hand, or a stylus held instead). Colours are 8-bit sRGB in
B, G, R order like every OpenCV image; the renderer converts them to linear light.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal

from hapticchat.settings import ScreenSettings
from hapticchat.sim.camera import CameraModel

__all__ = [
    "SKIN_PALETTE",
    "Finger",
    "LcdSpec",
    "SceneSpec",
    "SensorSpec",
    "Stylus",
    "skin_bgr",
]

BGR = tuple[int, int, int]

# Skin albedos from very light to very dark (sRGB, B, G, R), spanning the Monk scale's range.
SKIN_PALETTE: dict[str, BGR] = {
    "very-light": (190, 212, 243),
    "light": (160, 190, 232),
    "light-medium": (128, 160, 214),
    "medium": (100, 136, 196),
    "medium-tan": (78, 112, 172),
    "tan": (62, 94, 150),
    "brown": (48, 74, 122),
    "dark": (36, 56, 94),
    "very-dark": (26, 38, 62),
}


def skin_bgr(skin: str | BGR) -> BGR:
    """A palette name or an explicit B, G, R triple."""
    if isinstance(skin, str):
        if skin not in SKIN_PALETTE:
            names = ", ".join(SKIN_PALETTE)
            raise ValueError(f"unknown skin tone {skin!r} (expected one of {names})")
        return SKIN_PALETTE[skin]
    return skin


@dataclass(frozen=True)
class Stylus:
    """A pen held instead of a bare finger: one colour, a thin barrel ending in a rounded tip."""

    radius_mm: float = 4.5
    length_mm: float = 140.0
    colour_bgr: BGR = (40, 40, 40)


@dataclass(frozen=True)
class Finger:
    """An index finger touching (or hovering over) the screen at (x_mm, y_mm).

    The finger leaves the screen toward the user: `tilt_deg` leans it sideways (+ = hand toward
    +x), `elevation_deg` drops the hand below the tip (+ = hand lower, toward +y). The pad sphere
    touches z = 0 unless `hover_mm` > 0 lifts it.
    """

    x_mm: float
    y_mm: float
    radius_mm: float = 8.0
    tilt_deg: float = 0.0
    elevation_deg: float = 12.0
    hover_mm: float = 0.0
    skin: str | BGR = "light-medium"
    nail: Literal["natural", "red"] = "natural"
    hand: Literal["right", "left"] = "right"
    length_mm: float = 88.0
    flex_deg: float = 8.0
    stylus: Stylus | None = None

    @property
    def touching(self) -> bool:
        return self.hover_mm <= 0.0


@dataclass(frozen=True)
class LcdSpec:
    """Emission of the panel and its loss at grazing angles (seen almost edge-on by the webcam).

    At view angle θ from the normal the panel's luminance is scaled by
    `min_gain + (1 − min_gain)·cos θ^gain_power`, its colours wash out toward grey by
    `desaturation·(1 − cos θ)` and its black lifts by `black_glow·(1 − cos θ)`.
    """

    peak: float = 1.0
    min_gain: float = 0.22
    gain_power: float = 0.55
    desaturation: float = 0.35
    black_glow: float = 0.012


@dataclass(frozen=True)
class SensorSpec:
    """The webcam's sensor and encoder: applied to linear light, in this order."""

    exposure: float = 1.5
    white_balance_bgr: tuple[float, float, float] = (1.06, 1.0, 0.95)
    defocus_px: float = 0.7
    motion_blur_px: float = 0.0
    motion_angle_deg: float = 90.0
    noise_sigma: float = 2.0
    gamma: float = 2.2
    jpeg_quality: int | None = 88


@dataclass(frozen=True)
class SceneSpec:
    """Everything fixed within a touchset: screen, camera, monitor, desk, light, sensor."""

    screen: ScreenSettings
    camera: CameraModel
    bezel_mm: float = 16.0
    bezel_bottom_mm: float = 22.0
    bezel_bgr: BGR = (28, 27, 26)
    desk: Literal["wood", "grey", "white", "keyboard"] = "wood"
    desk_drop_mm: float = 110.0
    stand_width_mm: float = 90.0
    ambient: float = 0.32
    room_bgr: BGR = (200, 214, 228)
    lcd: LcdSpec = field(default_factory=LcdSpec)
    gloss: float = 0.55
    screen_light: float = 0.9
    sensor: SensorSpec = field(default_factory=SensorSpec)

    @classmethod
    def default_for(cls, screen: ScreenSettings, camera: CameraModel | None = None,
                    **overrides: Any) -> SceneSpec:
        """The default room around `screen`, with the default webcam unless `camera` is given."""
        spec = cls(screen=screen, camera=camera or CameraModel.default_for(screen))
        return dataclasses.replace(spec, **overrides) if overrides else spec
