"""Haar face detection on real photographs: one face, no face, the missing-cascade error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hapticchat.body import BodyRegions, FaceCandidate, FaceDetector
from hapticchat.errors import BodyError
from hapticchat.settings import BodySettings


def test_astronaut_has_one_face_on_her_face(
    astronaut_bgr: np.ndarray, astronaut_face_px: tuple[float, float, float, float]
) -> None:
    faces = FaceDetector(BodySettings()).detect(astronaut_bgr)
    assert len(faces) == 1
    x, y, w, h = astronaut_face_px
    face = faces[0]
    # The default (downscaled, coarse) search agrees with the fine full-resolution one.
    assert abs(face.cx_px - (x + w / 2)) < 0.05 * h
    assert abs(face.cy_px - (y + h / 2)) < 0.05 * h
    assert 0.85 < face.h_px / h < 1.25
    assert face.w_px == face.h_px


def test_coffee_has_no_face_and_no_layout(coffee_bgr: np.ndarray) -> None:
    assert FaceDetector(BodySettings()).detect(coffee_bgr) == ()
    assert BodyRegions().process(coffee_bgr, 0.0) is None


def test_search_around_a_face_finds_it_cheaply_and_only_there(
    astronaut_bgr: np.ndarray, astronaut_face_px: tuple[float, float, float, float]
) -> None:
    detector = FaceDetector(BodySettings())
    x, y, w, h = astronaut_face_px
    near = detector.detect_near(astronaut_bgr, FaceCandidate(x + 0.2 * w, y - 0.1 * h, w, h))
    assert len(near) == 1
    assert abs(near[0].cx_px - (x + w / 2)) < 0.05 * h
    # A prior on the shuttle (right of the face, same size): nothing there.
    assert detector.detect_near(astronaut_bgr, FaceCandidate(380.0, 120.0, w, h)) == ()


def test_grey_and_bgra_images_are_accepted(astronaut_bgr: np.ndarray) -> None:
    import cv2

    detector = FaceDetector(BodySettings())
    grey = cv2.cvtColor(astronaut_bgr, cv2.COLOR_BGR2GRAY)
    bgra = cv2.cvtColor(astronaut_bgr, cv2.COLOR_BGR2BGRA)
    assert len(detector.detect(grey)) == 1
    assert len(detector.detect(bgra)) == 1
    with pytest.raises(BodyError, match="BGR or grey"):
        detector.detect(np.zeros((48, 64, 2), np.uint8))


def test_missing_cascade_is_one_line_body_error(tmp_path: Path) -> None:
    with pytest.raises(BodyError) as info:
        BodyRegions(cascade_path=tmp_path / "absent.xml")
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"face cascade not found: {tmp_path / 'absent.xml'}")
    assert "opencv-python-headless" in message


def test_a_file_that_is_no_cascade_is_one_line_body_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text("<opencv_storage></opencv_storage>\n")
    with pytest.raises(BodyError, match="cannot be loaded"):
        FaceDetector(BodySettings(), cascade_path=bad)


def test_weak_larger_false_face_is_not_plausible(astronaut_bgr: np.ndarray) -> None:
    # With finer scale steps the cascade also fires, weakly, on the backdrop right of her face,
    # with a box larger than her face: "the largest face" alone would pick it.
    fine = BodySettings(scale_factor=1.1)
    every = FaceDetector(BodySettings(scale_factor=1.1, min_support=0.0)).detect(astronaut_bgr)
    assert len(every) == 2 and every[0].cx_px > 300 and every[0].h_px > every[1].h_px
    assert every[0].neighbours < 0.5 * every[1].neighbours
    (face,) = FaceDetector(fine).detect(astronaut_bgr)
    assert abs(face.cx_px - 224) < 12 and abs(face.cy_px - 113) < 12
