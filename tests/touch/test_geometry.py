"""Eqs. (5), (7) and (11)–(14) round-trip exactly on lengths made by the pinhole model."""

from __future__ import annotations

import pytest

from hapticchat.errors import CalibrationError
from hapticchat.touch.geometry import (
    VerticalModel,
    finger_length_px,
    horizontal_mm,
    solve_horizontal,
    solve_vertical,
    tip_column_px,
    vertical_mm,
)
from touch.scene import Pinhole

CAMERAS = [Pinhole(), Pinhole(f_px=900.0, zc_mm=28.0, e_mm=15.0),
           Pinhole(f_px=1300.0, zc_mm=42.0, e_mm=24.0, width_mm=300.0, height_mm=190.0)]


def pinhole_length(cam: Pinhole, y_mm: float) -> float:
    return cam.v(y_mm) - cam.border_v


@pytest.mark.parametrize("cam", CAMERAS)
def test_eq7_recovers_d_and_k_and_eq5_inverts_every_length(cam: Pinhole) -> None:
    h = cam.height_mm
    y1, y2 = h / 3, 22 * h / 30
    model = solve_vertical(pinhole_length(cam, y1), pinhole_length(cam, y2), y1, y2, h)
    assert model.d_mm == pytest.approx(cam.e_mm, abs=1e-9)
    assert model.k_px_mm == pytest.approx(cam.f_px * cam.zc_mm, rel=1e-12)
    for y_mm in (0.3 * h, 0.5 * h, 0.77 * h, 0.99 * h):
        assert vertical_mm(pinhole_length(cam, y_mm), model) == pytest.approx(y_mm, abs=1e-9)
        assert finger_length_px(y_mm, model) == pytest.approx(pinhole_length(cam, y_mm), abs=1e-9)


@pytest.mark.parametrize("cam", CAMERAS)
def test_eqs_11_to_14_recover_the_horizontal_position(cam: Pinhole) -> None:
    w, h = cam.width_mm, cam.height_mm
    y1, y2 = h / 3, 22 * h / 30
    x1, x2 = w / 2, w / 2 + 101 * w / 1280
    model = solve_horizontal(cam.u(x1, y1), y1, x1, cam.u(x2, y2), y2, x2, cam.e_mm, w)
    assert model.midline_u_px == pytest.approx(cam.cx_px, abs=1e-9)
    assert model.ea1_px == pytest.approx(cam.f_px, rel=1e-12)       # EA₁ = f_x
    for x_mm, y_mm in ((0.1 * w, 0.9 * h), (0.5 * w, 0.6 * h), (0.8 * w, 0.75 * h)):
        u = cam.u(x_mm, y_mm)
        assert horizontal_mm(u, y_mm, cam.e_mm, model) == pytest.approx(x_mm, abs=1e-9)
        assert tip_column_px(x_mm, y_mm, cam.e_mm, model) == pytest.approx(u, abs=1e-9)


def test_references_off_the_midline_solve_the_same_model() -> None:
    cam = Pinhole()
    model = solve_horizontal(cam.u(100.0, 120.0), 120.0, 100.0, cam.u(260.0, 250.0), 250.0,
                             260.0, cam.e_mm, cam.width_mm)
    assert model.midline_u_px == pytest.approx(cam.cx_px, abs=1e-9)
    assert model.ea1_px == pytest.approx(cam.f_px, rel=1e-12)


@pytest.mark.parametrize(("l1", "l2", "message"), [
    (50.0, 50.0, "same finger length"),
    (30.0, 80.0, "camera inside the screen"),
])
def test_degenerate_vertical_references_say_what_to_do(l1: float, l2: float,
                                                        message: str) -> None:
    with pytest.raises(CalibrationError, match=message) as info:
        solve_vertical(l1, l2, 100.0, 220.0, 300.0)
    assert "\n" not in str(info.value)


def test_zero_denominator_of_eq7_is_a_calibration_error() -> None:
    # l1·(H−F_v2) = l2·(H−F_v1): 40·80 = 16·200.
    with pytest.raises(CalibrationError, match="degenerate"):
        solve_vertical(40.0, 16.0, 100.0, 220.0, 300.0)


def test_horizontal_references_on_one_ray_are_a_calibration_error() -> None:
    with pytest.raises(CalibrationError, match="one ray"):
        solve_horizontal(640.0, 100.0, 190.0, 640.0, 220.0, 190.0, 20.0, 380.0)


def test_eq5_is_monotonic_nearer_touches_are_longer() -> None:
    model = VerticalModel(k_px_mm=1108.0 * 35.0, d_mm=20.0, height_mm=300.0)
    lengths = [finger_length_px(y, model) for y in (100.0, 150.0, 200.0, 299.0)]
    assert lengths == sorted(lengths, reverse=True)
