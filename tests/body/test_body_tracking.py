"""Tracking across frames: a moving, scaling face on a synthetic clip; hold, drop, rejection."""

from __future__ import annotations

import numpy as np
import pytest

from hapticchat.body import BodyRegions, FaceCandidate, FaceTracker
from hapticchat.body.synthetic import ClipFrame, Pose, moving_photo_clip
from hapticchat.settings import BodySettings

BoxPx = tuple[float, float, float, float]


def centre_error(frame: ClipFrame, truth_px: BoxPx, regions: BodyRegions) -> float | None:
    """Distance of the layout's face centre from the truth, in truth face lengths."""
    layout = regions.last_layout
    if layout is None:
        return None
    x, y, w, h = frame.map_box(truth_px)
    cx = layout.face.cx * layout.frame_width_px
    cy = layout.face.cy * layout.frame_height_px
    return float(np.hypot(cx - (x + w / 2), cy - (y + h / 2)) / h)


def test_face_translated_and_scaled_is_tracked_within_5_percent(
    astronaut_bgr: np.ndarray, astronaut_face_px: BoxPx
) -> None:
    # 2 s at 30 fps: 140 px right, 20 px up, and 28 % bigger, with smooth start and stop.
    clip = moving_photo_clip(astronaut_bgr, start=Pose(0.9, 250, 270), end=Pose(1.15, 390, 250),
                             frames=60)
    regions = BodyRegions()
    errors = []
    for frame in clip:
        layout = regions.process(frame.image, frame.t_ms)
        assert layout is not None and not layout.held, frame.index
        error = centre_error(frame, astronaut_face_px, regions)
        assert error is not None
        errors.append(error)
    assert max(errors) < 0.05, [round(e, 3) for e in errors]
    # The box follows the scale too (the Haar box runs ~10 % larger than the fine reference).
    last = clip[-1].map_box(astronaut_face_px)
    assert regions.last_layout is not None
    ratio = regions.last_layout.face.h * 480 / last[3]
    assert 0.9 < ratio < 1.3


def test_lost_face_is_held_then_dropped_then_found_again(
    astronaut_bgr: np.ndarray, astronaut_face_px: BoxPx
) -> None:
    settings = BodySettings(hold_ms=390)
    hidden = range(10, 40)  # 1 s without anyone in view
    clip = moving_photo_clip(astronaut_bgr, start=Pose(1.0, 300, 260), end=Pose(1.05, 340, 260),
                             frames=50, hidden=hidden)
    regions = BodyRegions(settings)
    states = []
    prev = None
    for frame in clip:
        layout = regions.process(frame.image, frame.t_ms)
        states.append("none" if layout is None else "held" if layout.held else "seen")
        if layout is not None and layout.held:
            # Held still where the face was last seen.
            held_face = layout.face
            assert prev is not None and held_face == prev.face
        prev = layout
    last_seen_ms = clip[9].t_ms
    expected = [
        "seen" if i not in hidden else "held" if f.t_ms - last_seen_ms <= 390 else "none"
        for i, f in enumerate(clip)
    ]
    assert states == expected
    assert states.count("held") == 11  # 390 ms at 33.3 ms per frame
    error = centre_error(clip[40], astronaut_face_px, regions)
    assert error is not None and error < 0.05


def test_held_box_stays_where_the_face_was() -> None:
    tracker = FaceTracker(BodySettings(hold_ms=100))
    face = FaceCandidate(100.0, 80.0, 60.0, 60.0)
    for i in range(3):
        tracker.update([face], i * 33.0)
    held = tracker.update([], 100.0)
    assert held is not None and held.held
    assert (held.x_px, held.y_px, held.w_px, held.h_px) == pytest.approx((100, 80, 60, 60))
    assert held.seen_ms == 66.0
    assert tracker.update([], 166.0) is not None  # 100 ms after it was last seen
    assert tracker.update([], 167.0) is None
    assert not tracker.tracking


def test_implausible_jumps_are_rejected_and_the_largest_plausible_face_is_kept() -> None:
    tracker = FaceTracker(BodySettings(max_jump_faces=1.0, max_scale_change=1.5, hold_ms=500))
    face = FaceCandidate(100.0, 100.0, 50.0, 50.0)
    tracker.update([face], 0.0)
    # A bigger face 3 face lengths away and a far too large one at the same place: both rejected.
    far = FaceCandidate(250.0, 100.0, 60.0, 60.0)
    huge = FaceCandidate(80.0, 80.0, 90.0, 90.0)
    result = tracker.update([huge, far], 33.0)
    assert result is not None and result.held
    assert result.x_px == pytest.approx(100.0)
    # Next to a plausible one, the implausible candidates are ignored even though they are larger.
    near = FaceCandidate(110.0, 100.0, 52.0, 52.0)
    result = tracker.update([huge, far, near], 66.0)
    assert result is not None and not result.held
    # Back after a held frame, the track starts from the detection instead of lagging behind.
    assert result.x_px == pytest.approx(110.0) and result.w_px == pytest.approx(52.0)
    # With no track, the largest face wins.
    tracker.reset()
    first = tracker.update([huge, far, near], 100.0)
    assert first is not None and first.w_px == 90.0


def test_smoothing_damps_jitter_and_follows_constant_motion() -> None:
    rng = np.random.default_rng(6)
    tracker = FaceTracker(BodySettings(smoothing=0.5))
    raw, smooth = [], []
    for i in range(120):
        true_x = 100.0 + 2.0 * i  # 2 px per frame to the right
        noisy = true_x + rng.normal(0.0, 3.0)
        result = tracker.update([FaceCandidate(noisy, 200.0, 80.0, 80.0)], i * 33.0)
        assert result is not None
        if i >= 20:  # after the filter has converged
            raw.append(noisy - true_x)
            smooth.append(result.x_px - true_x)
    assert np.std(smooth) < 0.8 * np.std(raw)
    # The alpha-beta filter has no steady lag on constant motion (a plain average would lag 2 px).
    assert abs(np.mean(smooth)) < 0.5


def test_no_smoothing_returns_each_detection() -> None:
    tracker = FaceTracker(BodySettings(smoothing=0.0))
    for i, x in enumerate((100.0, 120.0, 110.0)):
        result = tracker.update([FaceCandidate(x, 50.0, 60.0, 60.0)], i * 33.0)
        assert result is not None and result.x_px == pytest.approx(x)


def test_a_new_resolution_restarts_the_track(astronaut_bgr: np.ndarray) -> None:
    import cv2

    regions = BodyRegions()
    first = regions.process(astronaut_bgr, 0.0)
    small = cv2.resize(astronaut_bgr, (384, 384), interpolation=cv2.INTER_AREA)
    second = regions.process(small, 33.0)
    assert first is not None and second is not None
    assert (second.frame_width_px, second.frame_height_px) == (384, 384)
    # Normalised coordinates survive the change: the same face, within 5 % of its size.
    assert abs(second.face.cx - first.face.cx) < 0.05 * first.face.w
