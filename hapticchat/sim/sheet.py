"""Contact sheets: thumbnails of touch-camera frames in a grid, truth marked, labelled.

Pure drawing: takes images with their labels and optional truth points in image pixels, returns
one BGR image. `hapticchat touchset sheet` feeds it a touchset; the docs' figures come from it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["SheetTile", "contact_sheet"]


@dataclass(frozen=True)
class SheetTile:
    image: np.ndarray
    label: str
    mark_uv: tuple[float, float] | None = None  # truth in the image's pixels (drawn as a cross)
    crop: tuple[int, int, int, int] | None = None  # u0, v0, u1, v1 shown instead of the frame


def contact_sheet(tiles: Sequence[SheetTile], *, columns: int = 4, tile_width_px: int = 400,
                  title: str = "") -> np.ndarray:
    if not tiles:
        raise ValueError("contact sheet: no frames to draw")
    cells = []
    for t in tiles:
        img = t.image
        mark = t.mark_uv
        if t.crop is not None:
            u0, v0, u1, v1 = t.crop
            img = img[v0:v1, u0:u1]
            if mark is not None:
                mark = (mark[0] - u0, mark[1] - v0)
        s = tile_width_px / img.shape[1]
        small = cv2.resize(img, (tile_width_px, round(img.shape[0] * s)),
                           interpolation=cv2.INTER_AREA)
        if mark is not None:
            c = (round(mark[0] * s), round(mark[1] * s))
            cv2.drawMarker(small, c, (0, 255, 0), cv2.MARKER_CROSS, 14, 1, cv2.LINE_AA)
        bar = np.full((22, tile_width_px, 3), 24, np.uint8)
        cv2.putText(bar, t.label, (6, 15), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (235, 235, 235), 1,
                    cv2.LINE_AA)
        cells.append(np.vstack([small, bar]))
    h = max(c.shape[0] for c in cells)
    cells = [cv2.copyMakeBorder(c, 0, h - c.shape[0], 0, 0, cv2.BORDER_CONSTANT, value=0)
             for c in cells]
    while len(cells) % columns:
        cells.append(np.zeros_like(cells[0]))
    rows = [np.hstack([cv2.copyMakeBorder(c, 2, 2, 2, 2, cv2.BORDER_CONSTANT, value=(60, 60, 60))
                       for c in cells[i:i + columns]]) for i in range(0, len(cells), columns)]
    sheet = np.vstack(rows)
    if title:
        head = np.full((30, sheet.shape[1], 3), 16, np.uint8)
        cv2.putText(head, title, (8, 21), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1,
                    cv2.LINE_AA)
        sheet = np.vstack([head, sheet])
    return sheet
