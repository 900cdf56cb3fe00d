"""What the screen displays in a rendered touchset: plain colours and the committed chat photos.

`black`, `white` and `grey` are generated; `chat-N` names a JPEG under assets/backgrounds/
(`chat-N-<W>x<H>.jpg`, made from scikit-image's public-domain samples by
tools/make_backgrounds.py), taken at the screen's resolution when present, else scaled to cover.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from hapticchat.errors import ConfigError
from hapticchat.paths import asset_path
from hapticchat.settings import ScreenSettings

__all__ = ["PLAIN", "background_names", "load_background", "triangle_pattern"]

# Plain screens (BGR): the calibration patterns besides the triangle.
PLAIN = {"black": (0, 0, 0), "grey": (128, 128, 128), "white": (255, 255, 255),
         "red": (0, 0, 255), "green": (0, 255, 0), "blue": (255, 0, 0)}


def background_names() -> list[str]:
    folder = asset_path("backgrounds")
    names = {p.name.rsplit("-", 1)[0] for p in folder.glob("*-*x*.jpg")}
    return [*PLAIN, *sorted(names)]


@lru_cache(maxsize=16)
def _load(name: str, width_px: int, height_px: int) -> np.ndarray:
    if name in PLAIN:
        plain = np.empty((height_px, width_px, 3), np.uint8)
        plain[:] = PLAIN[name]
        plain.setflags(write=False)
        return plain
    folder = asset_path("backgrounds")
    exact = folder / f"{name}-{width_px}x{height_px}.jpg"
    candidates = [exact] if exact.is_file() else sorted(folder.glob(f"{name}-*x*.jpg"))
    if not candidates:
        known = ", ".join(background_names())
        raise ConfigError(f"background {name!r}: no such image in {folder} (known: {known})")
    img = cv2.imread(str(candidates[0]), cv2.IMREAD_COLOR)
    if img is None:
        raise ConfigError(f"{candidates[0]}: cannot be read as an image")
    if img.shape[:2] != (height_px, width_px):
        s = max(width_px / img.shape[1], height_px / img.shape[0])
        img = cv2.resize(img, (round(img.shape[1] * s), round(img.shape[0] * s)),
                         interpolation=cv2.INTER_AREA)
        y0, x0 = (img.shape[0] - height_px) // 2, (img.shape[1] - width_px) // 2
        img = np.ascontiguousarray(img[y0:y0 + height_px, x0:x0 + width_px])
    img.setflags(write=False)
    return img


def load_background(name: str, screen: ScreenSettings) -> np.ndarray:
    """The BGR image (screen pixels) the screen shows for background `name` (read-only)."""
    return _load(name, screen.width_px, screen.height_px)


def triangle_pattern(screen: ScreenSettings) -> np.ndarray:
    """White screen, black triangle: top-left, top-right and bottom-middle corners (touchset.md)."""
    w, h = screen.width_px, screen.height_px
    img = np.full((h, w, 3), 255, np.uint8)
    # Corners in pixel-edge coordinates, drawn at 1/16 px precision.
    pts = np.array([[0, 0], [w, 0], [w / 2, h]], np.float64) - 0.5
    cv2.fillConvexPoly(img, np.round(pts * 16).astype(np.int32), (0, 0, 0), cv2.LINE_AA, 4)
    return img
