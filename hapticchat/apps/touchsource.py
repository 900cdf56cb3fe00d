"""Touch sources for the demo: where the touch camera says the scripted finger is.

`TouchSensor.sense(phase, x_mm, y_mm, t_ms)` gets the scripted finger's true position and returns
what the toucher's side would observe. `RendererTruthSensor` places a `Finger` in the synthetic
touch-camera scene (a touchset preset) and returns the renderer's ground truth for it: the point
under the pad while it touches, nothing while it hovers. It also counts points the camera of that
scene would not see (`presets.visible`). The paper's tracker, once it is on main, slots in as
another `TouchSensor` that renders the frame and tracks the finger in it.
"""

from __future__ import annotations

import dataclasses
from typing import Protocol

from hapticchat.call.schema import Phase
from hapticchat.sim import Finger, Renderer
from hapticchat.sim.presets import Preset, load_preset, visible

__all__ = ["RendererTruthSensor", "TouchSensor", "TruthSensor"]


class TouchSensor(Protocol):
    name: str

    def sense(self, phase: Phase, x_mm: float, y_mm: float, t_ms: float
              ) -> tuple[Phase, float, float] | None:
        """The observed (phase, x_mm, y_mm), or None when nothing is observed."""
        ...


class TruthSensor:
    """The scripted position itself."""

    name = "scripted truth"

    def sense(self, phase: Phase, x_mm: float, y_mm: float, t_ms: float
              ) -> tuple[Phase, float, float] | None:
        return phase, x_mm, y_mm


class RendererTruthSensor:
    """The synthetic touch camera's ground truth for a finger at the scripted point."""

    def __init__(self, preset: str = "paper-desktop") -> None:
        self.preset: Preset = load_preset(preset)
        self.renderer = Renderer(self.preset.scene)
        self.name = f"renderer truth ({self.preset.name} scene; tracker not wired in yet)"
        self.samples = 0
        self.unseen = 0

    def sense(self, phase: Phase, x_mm: float, y_mm: float, t_ms: float
              ) -> tuple[Phase, float, float] | None:
        finger = Finger(x_mm, y_mm)
        if phase == "up":
            finger = dataclasses.replace(finger, hover_mm=15.0)
        truth = self.renderer.truth_for(finger)
        self.samples += 1
        if not visible(self.preset, x_mm, y_mm):
            self.unseen += 1
        if truth.touch_mm is None:
            return ("up", x_mm, y_mm) if phase == "up" else None
        return phase, truth.touch_mm.x_mm, truth.touch_mm.y_mm
