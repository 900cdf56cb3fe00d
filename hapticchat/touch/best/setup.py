"""Building a tracker of either method from a touchset (the benches' and the CLI's entry).

`tracker_from_touchset(touchset, settings)` returns the paper's `TouchTracker` (triangle and the
first two references, as the paper) or the `BestTracker` (triangle, white and black captures,
every reference, and the red, green and blue captures for its screen model when the touchset
has them), and how many references it used. Both answer `process(image, t_ms, displayed)`.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.settings import TrackerSettings
from hapticchat.sim.touchset import Touchset
from hapticchat.touch.best.calibration import BestCalibration, calibrate_best
from hapticchat.touch.best.finger import FingerParams
from hapticchat.touch.best.tracker import BestTracker
from hapticchat.touch.calibration import ReferenceCapture
from hapticchat.touch.tracker import Touch

__all__ = ["AnyTracker", "best_calibration_from_touchset", "tracker_from_touchset"]


class AnyTracker(Protocol):
    def process(self, image: np.ndarray, t_ms: float,
                displayed: np.ndarray | None = None) -> Touch | None: ...


def best_calibration_from_touchset(touchset: Touchset,
                                   params: FingerParams | None = None) -> BestCalibration:
    """The best tracker's calibration from a touchset's captures and all its references."""
    names = {p.name for p in touchset.patterns}
    for needed in ("triangle", "white", "black"):
        if needed not in names:
            raise CalibrationError(
                f"{touchset.root}: the best tracker needs the {needed!r} pattern capture "
                "(the screen shown full-screen without a finger); record it, or use "
                "--method paper")
    load = touchset.load_image
    refs = [ReferenceCapture(load(r.image), r.x_px, r.y_px) for r in touchset.references]
    colours = None
    shown: list[np.ndarray | None] = []
    if {"red", "green", "blue"} <= names:
        red, green, blue = (load(touchset.pattern(c).captured) for c in ("red", "green", "blue"))
        colours = (red, green, blue)
        # What the screen showed for each reference (black unless the touchset names another),
        # each image read once: references sharing it share its mip levels too.
        images = {name: load(touchset.pattern(name).displayed)
                  for name in {r.displayed for r in touchset.references} & names}
        shown = [images.get(r.displayed) for r in touchset.references]
    return calibrate_best(load(touchset.pattern("triangle").captured),
                          load(touchset.pattern("white").captured),
                          load(touchset.pattern("black").captured),
                          refs, touchset.screen, params or FingerParams(), colours,
                          shown or None)


def tracker_from_touchset(touchset: Touchset,
                          settings: TrackerSettings) -> tuple[AnyTracker, int]:
    """(tracker of `settings.method`, number of references it used)."""
    if settings.method == "best":
        best = BestTracker(best_calibration_from_touchset(touchset))
        return best, best.calibration.references_used
    from hapticchat.bench.accuracy import calibrate_from_touchset, make_tracker

    return make_tracker(calibrate_from_touchset(touchset, settings), settings), 2
