"""Real photographs for the body-region tests (scikit-image's public-domain samples, as BGR)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage import data

from hapticchat.body import FaceDetector
from hapticchat.settings import BodySettings


@pytest.fixture(scope="session")
def astronaut_bgr() -> np.ndarray:
    return np.ascontiguousarray(cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR))


@pytest.fixture(scope="session")
def coffee_bgr() -> np.ndarray:
    return np.ascontiguousarray(cv2.cvtColor(data.coffee(), cv2.COLOR_RGB2BGR))


@pytest.fixture(scope="session")
def astronaut_face_px(astronaut_bgr: np.ndarray) -> tuple[float, float, float, float]:
    """The truth for the moving-photo clips: the face found at full resolution, fine scale steps."""
    fine = BodySettings(detect_width_px=1920, scale_factor=1.05, min_face_px=60)
    (face,) = FaceDetector(fine).detect(astronaut_bgr)
    # Sanity against the photo itself: Eileen Collins' face is left of centre, in the top third.
    assert abs(face.cx_px - 224) < 12 and abs(face.cy_px - 113) < 12, face
    return (face.x_px, face.y_px, face.w_px, face.h_px)
