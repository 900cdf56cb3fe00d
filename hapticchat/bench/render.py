"""`hapticchat bench render`: frames per second of the synthetic touch camera on one core.

Renders a preset's scene at its camera resolution (1280×720 for the paper's presets) with
OpenCV limited to one thread, cycling through touches, hovers and empty frames on black and
photo content. Reports the median and mean wall time per frame and the median CPU time (on a
shared machine wall time includes waiting for a core); the one-off scene setup (ray and lookup
caches) is timed separately. `--fresh` changes the displayed image every frame, as a live call's
video does, which defeats the per-content emission cache touchsets benefit from.
"""

from __future__ import annotations

import statistics
import time

import cv2
import numpy as np

from hapticchat.sim.backgrounds import load_background
from hapticchat.sim.presets import load_preset, plan_touchset
from hapticchat.sim.renderer import Renderer

__all__ = ["run"]


def run(preset_name: str = "paper-desktop", *, frames: int = 40, fresh: bool = False) -> str:
    """Time `frames` renders; `fresh` shows new content every frame (a live video: no cache)."""
    cv2.setNumThreads(1)
    preset = load_preset(preset_name)
    plan = plan_touchset(preset, 0)
    t0 = time.perf_counter()
    renderer = Renderer(preset.scene)
    setup_s = time.perf_counter() - t0
    # A spread of the touchset's own frames: every k-th, so backgrounds and poses vary.
    step = max(1, len(plan.frames) // max(frames, 1))
    chosen = [plan.frames[i] for i in range(0, len(plan.frames), step)][:frames]
    renderer.render(load_background(chosen[0].displayed, preset.scene.screen), chosen[0].finger,
                    np.random.default_rng(0))
    times = []
    cpu = []
    for k, f in enumerate(chosen):
        shown = load_background(f.displayed, preset.scene.screen)
        if fresh:
            shown = np.roll(shown, 7 * (k + 1), axis=1)
        t, c = time.perf_counter(), time.process_time()
        renderer.render(shown, f.finger, np.random.default_rng(k))
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    cam = preset.scene.camera
    med = statistics.median(times)
    mean = statistics.fmean(times)
    # On a shared machine wall time includes waiting for a core; CPU time does not.
    cpu_med = statistics.median(cpu)
    content = "new content every frame" if fresh else "touchset content (cached per image)"
    return (f"render {preset.name} at {cam.width_px}x{cam.height_px}, one OpenCV thread, "
            f"{content}, "
            f"{len(times)} frames: median {med * 1000:.0f} ms ({1 / med:.1f} frames/s), "
            f"mean {mean * 1000:.0f} ms ({1 / mean:.1f} frames/s); CPU time median "
            f"{cpu_med * 1000:.0f} ms ({1 / cpu_med:.1f} frames/s of one core); "
            f"scene setup {setup_s:.1f} s")
