"""Touch tracking: border, finger segmentation, geometry, calibration, tracker, events.

Pure numpy/cv2: every function takes images and numbers and returns frozen dataclasses; nothing
here opens a camera or a file.
"""

from hapticchat.touch.border import Border, detect_border
from hapticchat.touch.calibration import (
    Calibration,
    ReferenceCapture,
    ReferenceObservation,
    calibrate,
    calibration_from_dict,
    calibration_to_dict,
)
from hapticchat.touch.events import OneEuroFilter, TouchEvent, TouchSample, TouchStateMachine
from hapticchat.touch.finger import FingerObservation, find_finger
from hapticchat.touch.tracker import Touch, TouchTracker

__all__ = [
    "Border",
    "Calibration",
    "FingerObservation",
    "OneEuroFilter",
    "ReferenceCapture",
    "ReferenceObservation",
    "Touch",
    "TouchEvent",
    "TouchSample",
    "TouchStateMachine",
    "TouchTracker",
    "calibrate",
    "calibration_from_dict",
    "calibration_to_dict",
    "detect_border",
    "find_finger",
]
