"""The renderer against closed-form geometry (docs/geometry.md) and the paper's visual cues."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hapticchat.settings import ScreenSettings
from hapticchat.sim import (
    CameraModel,
    Finger,
    Renderer,
    SceneSpec,
    SensorSpec,
    Stylus,
    SyntheticTouchCamera,
    tap_script,
)

SCREEN = ScreenSettings()  # the paper's Dell: 380 x 300 mm, 1280 x 1024
CLEAN = SensorSpec(noise_sigma=0.0, jpeg_quality=None, defocus_px=0.0)


@pytest.fixture(scope="module")
def renderer() -> Renderer:
    return Renderer(dataclasses.replace(SceneSpec.default_for(SCREEN), sensor=CLEAN))


def white() -> np.ndarray:
    return np.full((SCREEN.height_px, SCREEN.width_px, 3), 255, np.uint8)


def black() -> np.ndarray:
    return np.zeros((SCREEN.height_px, SCREEN.width_px, 3), np.uint8)


def closed_form_v(cam: CameraModel, y_mm: float, z_mm: float = 0.0) -> float:
    """docs/geometry.md: v = c_y + f_y·(z_c − z)/D with D = y + e (axis parallel to the screen)."""
    e, z_c = -cam.position_mm[1], cam.position_mm[2]
    return cam.cy + cam.fy * (z_c - z_mm) / (y_mm + e)


def edge_row(column: np.ndarray) -> float:
    """Sub-pixel row where a dark→bright step down the column crosses half its height."""
    c = column.astype(float)
    lo, hi = np.median(c[:40]), c.max()
    half = (lo + hi) / 2
    k = int(np.argmax(c > half))
    return k - 1 + (half - c[k - 1]) / (c[k] - c[k - 1])


def test_default_camera_sees_reference_1() -> None:
    cam = CameraModel.default_for(SCREEN)
    assert cam.fx == pytest.approx(640 / math.tan(math.radians(30)))
    # Reference 1 (F_v = H/3) lands in the image with room below it for the mirror finger.
    assert closed_form_v(cam, SCREEN.height_mm / 3) < cam.height_px - 40
    laptop = ScreenSettings(345.0, 195.0, 1600, 900)
    cam_l = CameraModel.default_for(laptop)
    assert closed_form_v(cam_l, laptop.height_mm / 3) < cam_l.height_px - 40


def test_project_matches_closed_form_and_pitch() -> None:
    cam = CameraModel.default_for(SCREEN)
    x_c, e, z_c = cam.position_mm[0], -cam.position_mm[1], cam.position_mm[2]
    pts = np.array([[100.0, 150.0, 0.0], [300.0, 260.0, 12.0], [190.0, 100.0, 40.0]])
    uv = cam.project(pts)
    for (x, y, z), (u, v) in zip(pts, uv, strict=True):
        assert u == pytest.approx(cam.cx + cam.fx * (x - x_c) / (y + e), abs=1e-9)
        assert v == pytest.approx(closed_form_v(cam, y, z), abs=1e-9)
    pitched = dataclasses.replace(cam, pitch_deg=6.0)
    u, v = pitched.project_point(x_c, 200.0, 0.0)
    theta = math.atan2(z_c, 200.0 + e)  # angle below the horizontal
    assert v == pytest.approx(cam.cy + cam.fy * math.tan(theta - math.radians(6.0)), abs=1e-6)
    assert u == pytest.approx(cam.cx, abs=1e-6)


def test_pixel_rays_invert_distorted_projection() -> None:
    cam = dataclasses.replace(CameraModel.default_for(SCREEN), k1=-0.12, k2=0.03, yaw_deg=4.0,
                              roll_deg=2.0, pitch_deg=3.0)
    rays = cam.pixel_rays()
    vs, us = np.array([5, 200, 360, 700]), np.array([10, 300, 640, 1270])
    pts = np.asarray(cam.position_mm) + rays[vs, us] * 250.0
    uv = cam.project(pts)
    assert np.abs(uv[:, 0] - us).max() < 0.05
    assert np.abs(uv[:, 1] - vs).max() < 0.05


def test_rendered_bottom_border_lands_on_the_pinhole_row(renderer: Renderer) -> None:
    img = renderer.render(white(), None, np.random.default_rng(0)).image
    v_b = closed_form_v(renderer.scene.camera, SCREEN.height_mm)
    gray = img.mean(axis=2)
    for u in (300, 640, 900):
        assert abs(edge_row(gray[:, u]) - v_b) <= 0.5


def test_tip_truth_and_mask_follow_the_pinhole(renderer: Renderer) -> None:
    cam = renderer.scene.camera
    f = Finger(x_mm=230.0, y_mm=200.0, tilt_deg=0.0)
    out = renderer.render(black(), f, np.random.default_rng(1))
    t = out.truth
    assert t.tip_uv is not None and t.touch_px is not None and t.touch_mm is not None
    assert t.tip_uv.u_px == pytest.approx(cam.cx + cam.fx * (230.0 - 190.0) / 220.0, abs=0.5)
    assert t.tip_uv.v_px == pytest.approx(closed_form_v(cam, 200.0), abs=0.5)
    assert t.border_v == pytest.approx(closed_form_v(cam, 300.0), abs=0.5)
    assert (t.touch_px.x_px, t.touch_px.y_px) == pytest.approx((230 / 380 * 1280, 200 / 300 * 1024))
    u = round(t.tip_uv.u_px)
    rows = np.nonzero(t.finger_mask[:, u])[0]
    # The finger reaches the contact point and hides the border row above it.
    assert abs(rows.max() + 0.5 - t.tip_uv.v_px) <= 1.0
    assert t.finger_mask[round(t.border_v), u]


def test_visible_length_obeys_similar_triangles(renderer: Renderer) -> None:
    """Eqs. (1)–(3): l = K·(1/(F_v + d) − 1/(H + d)), K = f_y·z_c, d = e (axis ∥ screen)."""
    cam = renderer.scene.camera
    e, z_c = -cam.position_mm[1], cam.position_mm[2]
    H = SCREEN.height_mm
    gray = renderer.render(white(), None, np.random.default_rng(0)).image.mean(axis=2)
    v_b = edge_row(gray[:, 640])
    for f_v in (22 * H / 30, 0.9 * H):
        mask = renderer.render(white(), Finger(190.0, f_v), np.random.default_rng(2)).truth
        rows = np.nonzero(mask.finger_mask[:, 640])[0]
        measured = rows.max() + 0.5 - v_b
        expected = cam.fy * z_c * (1 / (f_v + e) - 1 / (H + e))
        assert abs(measured - expected) <= 1.0


def _tip_patch(img: np.ndarray, v: float, u: float, below_px: int) -> np.ndarray:
    r, c = round(v), round(u)
    return img[r + 2:r + below_px, c - 4:c + 5].astype(float)


def test_mirror_finger_shows_on_black_and_fades_on_white(renderer: Renderer) -> None:
    f = Finger(190.0, 220.0)
    rng = np.random.default_rng(3)
    contrast = []
    for shown in (black(), white()):
        touched = renderer.render(shown, f, rng)
        empty = renderer.render(shown, None, rng).image
        tip = touched.truth.tip_uv
        assert tip is not None
        below = _tip_patch(touched.image, tip.v_px, tip.u_px, 40).mean()
        glass = _tip_patch(empty, tip.v_px, tip.u_px, 40).mean()
        contrast.append((below - glass) / glass)  # Weber contrast of the reflection
    on_black, on_white = contrast
    assert on_black > 0.2  # the mirror finger brightens the black glass below the tip
    assert abs(on_white) < on_black / 2


def test_white_content_tints_the_fingertip(renderer: Renderer) -> None:
    f = Finger(190.0, 220.0)
    a = renderer.render(black(), f, np.random.default_rng(4))
    b = renderer.render(white(), f, np.random.default_rng(4))
    tip = a.truth.tip_uv
    assert tip is not None
    r, c = round(tip.v_px), round(tip.u_px)
    patch = (slice(r - 14, r - 3), slice(c - 4, c + 5))
    dark, lit = a.image[patch].astype(float), b.image[patch].astype(float)
    assert a.truth.finger_mask[patch].all()
    assert lit.mean() > dark.mean() * 1.25
    # Neutral screen light on warm skin: blue gains the most.
    assert lit[..., 0].mean() / dark[..., 0].mean() > lit[..., 2].mean() / dark[..., 2].mean()


def test_same_seed_same_frame() -> None:
    r = Renderer(SceneSpec.default_for(SCREEN))
    f = Finger(150.0, 240.0, tilt_deg=-12.0, nail="red", skin="dark")
    a = r.render(black(), f, np.random.default_rng(9)).image
    b = r.render(black(), f, np.random.default_rng(9)).image
    c = r.render(black(), f, np.random.default_rng(10)).image
    assert np.array_equal(a, b)
    assert np.abs(a.astype(int) - c.astype(int)).mean() > 0.3


def test_synthetic_camera_plays_a_tap(renderer: Renderer) -> None:
    script = tap_script(Finger(200.0, 230.0), approach_frames=2, hold_frames=2, lift_frames=1,
                        empty_frames=1)
    source = SyntheticTouchCamera(renderer.scene, script, black(), renderer=renderer)
    touches = []
    times = []
    while (frame := source.read()) is not None:
        assert source.last is not None
        touches.append(source.last.truth.touch_px is not None)
        times.append(frame.t_ms)
    assert touches == [False, False, False, True, True, False, False]
    assert times[1] == pytest.approx(1000 / 30)


def test_hover_has_no_touch_and_a_gap_above_the_glass(renderer: Renderer) -> None:
    touching = renderer.render(black(), Finger(190.0, 220.0), np.random.default_rng(5)).truth
    hovering = renderer.render(black(), Finger(190.0, 220.0, hover_mm=12.0),
                               np.random.default_rng(5)).truth
    assert hovering.touch_px is None and hovering.hover_mm == 12.0
    assert hovering.tip_uv is not None and touching.tip_uv is not None
    lowest = [np.flatnonzero(t.finger_mask[:, 640]).max() for t in (touching, hovering)]
    # 12 mm above the glass at D = 240 mm: f·12/240 ≈ 55 px higher in the image.
    assert lowest[0] - lowest[1] == pytest.approx(renderer.scene.camera.fy * 12 / 240, abs=3)


def test_stylus_replaces_the_finger(renderer: Renderer) -> None:
    pen = Finger(190.0, 220.0, stylus=Stylus(radius_mm=4.0, colour_bgr=(200, 40, 20)))
    out = renderer.render(black(), pen, np.random.default_rng(6))
    t = out.truth
    assert t.touch_px is not None and t.tip_uv is not None
    row = round(t.border_v)
    finger = renderer.render(black(), dataclasses.replace(pen, stylus=None),
                             np.random.default_rng(6)).truth

    def width(mask: np.ndarray) -> int:
        cols = np.flatnonzero(mask[row])
        return int(cols.max() - cols.min() + 1)

    # Same pose, half the radius: about half as wide where it crosses the border row.
    assert width(t.finger_mask) / width(finger.finger_mask) == pytest.approx(0.5, abs=0.1)
    b, _g, r = out.image[row + 3, round(t.tip_uv.u_px)].astype(int)
    assert b > r + 20  # the pen's blue, not skin


def test_motion_blur_follows_the_finger(renderer: Renderer) -> None:
    script = [Finger(150.0 + 12.0 * k, 220.0) for k in range(3)]
    moving = SyntheticTouchCamera(renderer.scene, script, black(), renderer=renderer,
                                  motion_blur=True)
    still = SyntheticTouchCamera(renderer.scene, script, black(), renderer=renderer)
    sharp_edges = []
    for source in (moving, still):
        frames = [source.read() for _ in range(3)]
        img = frames[-1].image.astype(float).mean(axis=2) if frames[-1] else None
        assert img is not None
        row = img[430]  # across the finger, above the border
        sharp_edges.append(np.abs(np.diff(row)).max())
    assert sharp_edges[0] < 0.7 * sharp_edges[1]


def test_content_cache_sees_a_small_change(renderer: Renderer) -> None:
    """A thin line on the screen must change the frame (the emission is cached per content)."""
    shown = black()
    a = renderer.render(shown, None, np.random.default_rng(7)).image
    dotted = shown.copy()
    dotted[500:504, 600:680] = 255  # 4 rows: between rows a sparse fingerprint would sample
    b = renderer.render(dotted, None, np.random.default_rng(7)).image
    assert np.abs(a.astype(int) - b.astype(int)).max() > 20
    grey = renderer.render(np.full(shown.shape[:2], 128, np.uint8), None,
                           np.random.default_rng(7)).image
    assert grey.shape == a.shape and grey.mean() > a.mean()
