"""Draw the contact sheets in docs/renderer.md from the presets (run from the repo root).

`python tools/make_renderer_figures.py` renders a few frames of each preset directly (no
touchset on disk) and writes docs/img/renderer-*.png with the truth marked.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from hapticchat.sim import Finger, Renderer, Stylus
from hapticchat.sim.backgrounds import load_background
from hapticchat.sim.presets import FramePlan, load_preset, plan_touchset
from hapticchat.sim.sheet import SheetTile, contact_sheet

OUT = Path(__file__).resolve().parent.parent / "docs" / "img"


def tile(renderer: Renderer, shown: str, finger: Finger | None, label: str, seed: int,
         crop: tuple[int, int, int, int] | None = None) -> SheetTile:
    screen = renderer.scene.screen
    r = renderer.render(load_background(shown, screen), finger, np.random.default_rng(seed))
    tip = r.truth.tip_uv
    mark = (tip.u_px, tip.v_px) if tip is not None and r.truth.touch_px is not None else None
    return SheetTile(r.image, label, mark, crop)


def label(f: FramePlan) -> str:
    g = f"{f.group['background']}/u{f.group['user']}"
    if f.finger is None:
        return f"{g} empty"
    if not f.touching:
        return f"{g} hover {f.finger.hover_mm:.0f} mm"
    return f"{g} ({f.finger.x_mm:.0f}, {f.finger.y_mm:.0f}) mm"


def write(name: str, img: np.ndarray) -> None:
    path = OUT / name
    cv2.imwrite(str(path), img, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    print(f"{path}: {img.shape[1]}x{img.shape[0]}, {path.stat().st_size / 1000:.0f} KB")


def desktop() -> None:
    preset = load_preset("paper-desktop")
    plan = plan_touchset(preset, 0)
    renderer = Renderer(preset.scene)
    picks: list[FramePlan] = []
    for k, bg in enumerate(preset.backgrounds):
        touches = [f for f in plan.frames if f.touching and f.group["background"] == bg]
        picks.append(touches[(17 * k + 5) % len(touches)])
    picks.append(next(f for f in plan.frames if f.finger is not None and not f.touching))
    picks.append(next(f for f in plan.frames if f.finger is None and f.displayed == "chat-2"))
    tiles = [tile(renderer, f.displayed, f.finger, label(f), i) for i, f in enumerate(picks)]
    write("renderer-desktop.png", contact_sheet(
        tiles, columns=4, tile_width_px=216,
        title="paper-desktop (1280x1024 px, 380x300 mm): green + = true touch point"))


def laptop() -> None:
    preset = load_preset("paper-laptop")
    plan = plan_touchset(preset, 0)
    renderer = Renderer(preset.scene)
    picks = []
    for k, u in enumerate(preset.users):
        bg = preset.backgrounds[k % 2]
        touches = [f for f in plan.frames if f.touching and f.group == {"background": bg,
                                                                        "user": u.id}]
        picks.append(touches[(11 * k + 3) % len(touches)])
    tiles = [tile(renderer, f.displayed, f.finger, label(f), i) for i, f in enumerate(picks)]
    hover = next(f for f in plan.frames if f.finger is not None and not f.touching)
    tiles.append(tile(renderer, hover.displayed, hover.finger, label(hover), 20))
    pen = Finger(172.0, 120.0, tilt_deg=12.0, stylus=Stylus(colour_bgr=(160, 60, 20)))
    tiles.append(tile(renderer, "black", pen, "black stylus (blue pen)", 21))
    tiles.append(tile(renderer, "chat-1", None, "chat-1 empty", 22))
    write("renderer-laptop.png", contact_sheet(
        tiles, columns=4, tile_width_px=216,
        title="paper-laptop (1600x900 px, 345x195 mm): users 1-9, skin, width, nails, hands"))


def mirror_and_tint() -> None:
    preset = load_preset("paper-desktop")
    renderer = Renderer(preset.scene)
    tiles = []
    for shown in ("black", "white"):
        for skin, nail in (("very-light", "natural"), ("medium", "red"), ("very-dark", "natural")):
            f = Finger(190.0, 200.0, skin=skin, nail=nail, tilt_deg=8.0)
            u, v = renderer.scene.camera.project_point(f.x_mm, f.y_mm)
            crop = (round(u) - 200, round(v) - 170, round(u) + 200, round(v) + 110)
            what = "mirror finger" if shown == "black" else "tinted tip"
            tiles.append(tile(renderer, shown, f, f"{shown}, {skin}: {what}", 30, crop))
    write("renderer-mirror-tint.png", contact_sheet(
        tiles, columns=3, tile_width_px=216,
        title="Same touch on black (top) and white (bottom) content"))


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    desktop()
    laptop()
    mirror_and_tint()


if __name__ == "__main__":
    main()
