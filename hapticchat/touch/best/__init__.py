"""`method: best`: the touch tracker beyond the paper (border segments, homography, hover)."""

from hapticchat.touch.best.calibration import BestCalibration, calibrate_best
from hapticchat.touch.best.finger import BestFinger, FingerParams
from hapticchat.touch.best.tracker import BestTracker

__all__ = ["BestCalibration", "BestFinger", "BestTracker", "FingerParams", "calibrate_best"]
