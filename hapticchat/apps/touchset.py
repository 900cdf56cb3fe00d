"""`hapticchat touchset render|check|sheet`: rendered test benches as touchsets, and their checks.

`render` turns a preset (configs/touchsets/) into a touchset folder with the format's writer,
frame by frame with a progress line on stderr; each frame's noise comes from (seed, frame index)
so a run is deterministic and `--limit` renders a prefix of the full set. `check` reads a
touchset back, opens every image and prints a summary. `sheet` draws a contact sheet with the
truth marked (projected through the camera the renderer recorded in `source`, when present).
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hapticchat import __version__
from hapticchat.errors import TouchsetError
from hapticchat.sim.backgrounds import load_background, triangle_pattern
from hapticchat.sim.camera import CameraModel
from hapticchat.sim.presets import load_preset, plan_touchset
from hapticchat.sim.renderer import Renderer
from hapticchat.sim.sheet import SheetTile, contact_sheet
from hapticchat.sim.touchset import CameraSize, Touchset, TouchsetWriter, read_touchset

__all__ = ["camera_from_source", "check", "render", "sheet"]


class _Progress:
    def __init__(self, what: str, total: int) -> None:
        self.what, self.total, self.t0 = what, total, time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.every = max(1, total // 10)  # without a terminal: a line per tenth

    def step(self, done: int) -> None:
        if not (self.tty or done == self.total or done % self.every == 0):
            return
        dt = time.perf_counter() - self.t0
        rate = done / dt if dt > 0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else 0.0
        end = "\n" if done == self.total or not self.tty else ""
        print(f"\r{self.what}: {done}/{self.total} ({rate:.1f}/s, {eta:.0f} s left)   ",
              end=end, file=sys.stderr, flush=True)


def _camera_json(cam: CameraModel) -> dict[str, Any]:
    return {"fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy, "k1": cam.k1, "k2": cam.k2,
            "position_mm": list(cam.position_mm), "pitch_deg": cam.pitch_deg,
            "yaw_deg": cam.yaw_deg, "roll_deg": cam.roll_deg}


def camera_from_source(ts: Touchset) -> CameraModel | None:
    """The camera model a rendered touchset recorded in `source.camera_model`, if any."""
    data = ts.source.get("camera_model")
    if not isinstance(data, dict):
        return None
    try:
        x, y, z = (float(v) for v in data["position_mm"])
        values = {k: float(data[k]) for k in ("fx", "fy", "cx", "cy", "k1", "k2", "pitch_deg",
                                              "yaw_deg", "roll_deg")}
    except (TypeError, ValueError, KeyError):
        return None
    return CameraModel(width_px=ts.camera.width_px, height_px=ts.camera.height_px,
                       position_mm=(x, y, z), **values)


def render(preset_name: str, out: Path, *, seed: int = 0, limit: int | None = None) -> str:
    preset = load_preset(preset_name)
    plan = plan_touchset(preset, seed)
    scene = preset.scene
    cam = scene.camera
    if out.exists() and any(out.iterdir()):
        raise TouchsetError(f"{out}: folder is not empty (choose a new --out)")
    t0 = time.perf_counter()
    renderer = Renderer(scene)
    writer = TouchsetWriter(out, screen=scene.screen, camera=CameraSize(cam.width_px,
                                                                        cam.height_px),
                            source={"kind": "rendered", "seed": seed, "preset": preset.name,
                                    "generator": f"hapticchat {__version__} hapticchat.sim",
                                    "camera_model": _camera_json(cam)})
    frames = plan.frames if limit is None else plan.frames[:max(limit, 0)]
    total = len(plan.patterns) + len(plan.references) + len(frames)
    progress = _Progress(f"render {preset.name}", total)
    done = 0
    for k, name in enumerate(plan.patterns):
        shown = triangle_pattern(scene.screen) if name == "triangle" else load_background(
            name, scene.screen)
        img = renderer.render(shown, None, np.random.default_rng([seed, 1, k])).image
        writer.add_pattern(name, shown, img)
        done += 1
        progress.step(done)
    for k, ref in enumerate(plan.references):
        shown = load_background(ref.displayed, scene.screen)
        img = renderer.render(shown, ref.finger, np.random.default_rng([seed, 2, k])).image
        s = scene.screen
        writer.add_reference(ref.finger.x_mm / s.mm_per_px_x, ref.finger.y_mm / s.mm_per_px_y,
                             img, displayed=ref.displayed)
        done += 1
        progress.step(done)
    n_touch = 0
    for k, frame in enumerate(frames):
        shown = load_background(frame.displayed, scene.screen)
        r = renderer.render(shown, frame.finger, np.random.default_rng([seed, 3, k]))
        hover = frame.finger.hover_mm if frame.finger is not None and not frame.touching else None
        writer.add_frame(r.image, r.truth.touch_px, hover_mm=hover, group=frame.group)
        n_touch += r.truth.touch_px is not None
        done += 1
        progress.step(done)
    writer.close()
    dt = time.perf_counter() - t0
    return (f"{out}: {preset.name}, seed {seed}: {len(plan.patterns)} patterns, "
            f"{len(plan.references)} references, {len(frames)} frames ({n_touch} touches) "
            f"in {dt:.1f} s")


def check(directory: Path) -> str:
    ts = read_touchset(directory)
    expected = (ts.camera.height_px, ts.camera.width_px)
    images = [p.captured for p in ts.patterns] + [r.image for r in ts.references] + [
        f.image for f in ts.frames]
    progress = _Progress(f"check {directory}", len(images))
    for k, rel in enumerate(images, 1):
        img = ts.load_image(rel)
        if img.shape[:2] != expected:
            raise TouchsetError(f"{ts.root / rel}: is {img.shape[1]}x{img.shape[0]}, the "
                                f"touchset's camera is {expected[1]}x{expected[0]}")
        progress.step(k)
    groups: Counter[tuple[str, str]] = Counter()
    kinds: Counter[str] = Counter()
    for f in ts.frames:
        groups[(f.background, f.user)] += 1
        kinds["touch" if f.touch else "hover" if f.hover_mm else "empty"] += 1
    s = ts.screen
    lines = [
        f"{ts.root}: touchset/1, {len(images)} images readable",
        f"screen {s.width_px}x{s.height_px} px, {s.width_mm:g}x{s.height_mm:g} mm; "
        f"camera {ts.camera.width_px}x{ts.camera.height_px}",
        f"patterns: {', '.join(p.name for p in ts.patterns)}",
        f"references: {len(ts.references)}: " + ", ".join(
            f"({r.x_px:.0f}, {r.y_px:.0f})" for r in ts.references),
        f"frames: {len(ts.frames)} ({kinds['touch']} touch, {kinds['hover']} hover, "
        f"{kinds['empty']} empty) in {len(groups)} groups",
    ]
    lines += [f"  background={bg or '-'} user={u or '-'}: {n}" for (bg, u), n in sorted(
        groups.items())]
    if ts.source:
        lines.append("source: " + ", ".join(f"{k}={v}" for k, v in ts.source.items()
                                            if k != "camera_model"))
    return "\n".join(lines)


def sheet(directory: Path, out: Path, *, count: int = 24, columns: int = 4) -> str:
    ts = read_touchset(directory)
    if not ts.frames:
        raise TouchsetError(f"{directory}: has no frames to draw")
    cam = camera_from_source(ts)
    picks = np.unique(np.linspace(0, len(ts.frames) - 1, min(count, len(ts.frames))).round()
                      .astype(int))
    s = ts.screen
    tiles = []
    for i in picks:
        f = ts.frames[int(i)]
        mark = None
        if f.touch is not None:
            label = f"#{i} {f.background}/u{f.user} ({f.touch.x_px:.0f}, {f.touch.y_px:.0f}) px"
            if cam is not None:
                u, v = cam.project_point(f.touch.x_px * s.mm_per_px_x, f.touch.y_px * s.mm_per_px_y)
                mark = (u, v)
        elif f.hover_mm is not None:
            label = f"#{i} {f.background}/u{f.user} hover {f.hover_mm:.0f} mm"
        else:
            label = f"#{i} {f.background}/u{f.user} empty"
        tiles.append(SheetTile(ts.load_image(f.image), label, mark))
    img = contact_sheet(tiles, columns=columns, tile_width_px=320,
                        title=f"{directory.name}: {len(ts.frames)} frames, truth marked +")
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), img):
        raise TouchsetError(f"{out}: cannot write the sheet")
    return f"{out}: {len(tiles)} frames"
