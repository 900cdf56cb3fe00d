"""Touch sources for the demo: what the toucher's touch camera says the scripted finger does.

`TouchSensor.sense(phase, x_mm, y_mm, t_ms, displayed)` gets the scripted finger's true screen
position and the image A's screen shows (B's live frame, letterboxed) and returns a `Sensed`
sample or None when nothing is observed. `TrackedSensor` (the default, `--touch tracker`) is the
real pipeline: it renders the synthetic touch camera's image of the finger over the displayed
content and runs the tracker of `tracker.method` on it (`paper`: `make_tracker`; `best`: the
`BestTracker`), after calibrating once exactly as a user would (the triangle pattern, then the
paper's two reference touches on a mid-grey screen; `best` also the white and black captures and
seven more references). `RendererTruthSensor` (`--touch truth`) returns the renderer's ground
truth, for machines too slow to render. Both run in a worker thread; rendering is the slow part.

The demo's touch camera (`demo_scene`): 640×360 with a 62° horizontal field of view, on a short
stalk 80 mm above the top border of the displayed area and 45 mm in front of the glass, axis
parallel to the screen. The default webcam (20 mm up, 33 mm out) sees only the lower part of the
screen; this pose sees B's face near the top of the video and both shoulder boxes, keeps the
paper's far reference (22H/30) long enough in the image to calibrate, and renders in ~30 ms.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from hapticchat.bench.accuracy import make_tracker
from hapticchat.call.schema import Phase
from hapticchat.settings import Config, ScreenSettings
from hapticchat.sim import CameraModel, Finger, Renderer, SceneSpec
from hapticchat.sim.backgrounds import load_background, triangle_pattern
from hapticchat.touch import ReferenceCapture, calibrate
from hapticchat.touch.best.calibration import calibrate_best
from hapticchat.touch.best.setup import AnyTracker
from hapticchat.touch.best.tracker import BestTracker
from hapticchat.ui.letterbox import letterboxed

__all__ = [
    "DEMO_CAMERA_TEXT",
    "RendererTruthSensor",
    "Sensed",
    "TouchSensor",
    "TrackedSensor",
    "demo_scene",
    "letterboxed",
]

DEMO_CAMERA_TEXT = "640x360, 62 deg FOV, 80 mm above the top border, 45 mm out, pitch 0"
DEMO_SKIN = "light-medium"


@dataclass(frozen=True)
class Sensed:
    """One observed touch sample; `error_mm` is the distance from the true point (tracked)."""

    phase: Phase
    x_mm: float
    y_mm: float
    error_mm: float | None = None


class TouchSensor(Protocol):
    name: str

    def sense(self, phase: Phase, x_mm: float, y_mm: float, t_ms: float,
              displayed: np.ndarray | None) -> Sensed | None:
        """The observed sample, or None when nothing is observed."""
        ...


def demo_scene(screen: ScreenSettings) -> SceneSpec:
    """The demo's touch camera and room (a bright room: the finger stands out from the video)."""
    camera = CameraModel.default_for(screen, width_px=640, height_px=360, hfov_deg=62.0,
                                     e_mm=80.0, z_mm=45.0)
    return SceneSpec.default_for(screen, camera=camera, ambient=0.8)


def _finger(x_mm: float, y_mm: float) -> Finger:
    return Finger(x_mm, y_mm, skin=DEMO_SKIN)


class TrackedSensor:
    """The touch camera rendered and tracked: the real pipeline on a synthetic camera."""

    def __init__(self, config: Config, *, seed: int = 0) -> None:
        screen = config.screen
        self.screen = screen
        self.renderer = Renderer(demo_scene(screen))
        self.rng = np.random.default_rng(seed)
        black = load_background("black", screen)
        # References on a mid-grey screen: on black the screen barely lights the fingertip (the
        # lengths come out short), on white its mirror image merges with it (too long).
        grey = load_background("grey", screen)
        triangle = self.renderer.render(triangle_pattern(screen), None, self.rng).image
        # The paper's references: the midline at H/3, and 101 px right of it at 22H/30; the best
        # method takes more, spread over the region the demo touches.
        points = [(screen.width_mm / 2, screen.height_mm / 3),
                  (screen.width_mm / 2 + 101.0 * (screen.width_px / 1280.0)
                   * screen.mm_per_px_x, 22 * screen.height_mm / 30)]
        if config.tracker.method == "best":
            points += [(screen.width_mm / 2 + dx, y) for y in (70.0, 140.0, 210.0)
                       for dx in (-70.0, 70.0)] + [(screen.width_mm / 2, 70.0)]
        refs = []
        for x_mm, y_mm in points:
            finger = dataclasses.replace(_finger(x_mm, y_mm), elevation_deg=10.0)
            image = self.renderer.render(grey, finger, self.rng).image
            refs.append(ReferenceCapture(image, x_mm / screen.mm_per_px_x,
                                         y_mm / screen.mm_per_px_y))
        self.tracker: AnyTracker
        if config.tracker.method == "best":
            white, empty, red, green, blue = (
                self.renderer.render(load_background(name, screen), None, self.rng).image
                for name in ("white", "black", "red", "green", "blue"))
            self.tracker = BestTracker(calibrate_best(
                triangle, white, empty, refs, screen, colours=(red, green, blue),
                reference_displayed=[grey] * len(refs)))
        else:
            self.tracker = make_tracker(calibrate(triangle, refs, screen, config.tracker),
                                        config.tracker)
        self.name = (f"tracker ({config.tracker.method}) on the rendered touch camera "
                     f"({DEMO_CAMERA_TEXT})")
        self.samples = 0
        self.unseen = 0
        self._black = black

    def sense(self, phase: Phase, x_mm: float, y_mm: float, t_ms: float,
              displayed: np.ndarray | None) -> Sensed | None:
        if phase == "up":
            return Sensed("up", x_mm, y_mm)  # the finger leaves: the tracker sees nothing
        shown = self._black if displayed is None else letterboxed(displayed, self.screen)
        image = self.renderer.render(shown, _finger(x_mm, y_mm), self.rng).image
        # The toucher's app knows what its screen shows: the best tracker uses it.
        touch = self.tracker.process(image, t_ms, shown)
        self.samples += 1
        if touch is None:
            self.unseen += 1
            return None
        return Sensed(phase, touch.x_mm, touch.y_mm,
                      math.hypot(touch.x_mm - x_mm, touch.y_mm - y_mm))


class RendererTruthSensor:
    """The demo touch camera's ground truth for a finger at the scripted point (`--touch truth`)."""

    def __init__(self, config: Config) -> None:
        self.screen = config.screen
        self.camera = demo_scene(config.screen).camera
        self.name = "renderer truth (no rendering, no tracker)"
        self.samples = 0
        self.unseen = 0

    def sense(self, phase: Phase, x_mm: float, y_mm: float, t_ms: float,
              displayed: np.ndarray | None) -> Sensed | None:
        self.samples += 1
        u, v = self.camera.project_point(x_mm, y_mm)
        if not (math.isfinite(v) and 0 <= u < self.camera.width_px
                and v < self.camera.height_px):
            self.unseen += 1
        return Sensed(phase, x_mm, y_mm, 0.0 if phase != "up" else None)
