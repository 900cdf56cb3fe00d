"""Layouts, box -> motors, Tactile Brush smooth rendering and the wearer's caps."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from firmware_protocol import Hello
from hapticchat.errors import JacketError
from hapticchat.jacket.mapping import MotorLevel, WearerCaps, load_layout, mirror_box, render
from hapticchat.paths import config_dir
from hapticchat.settings import JacketSettings

VEST = load_layout(JacketSettings().layout)


def levels(box: int, u: float, v: float, a: float = 1.0) -> dict[int, float]:
    return {lv.motor: lv.intensity for lv in render(VEST, box, u, v, a, smooth=True)}


def test_every_committed_layout_loads() -> None:
    paths = sorted((config_dir() / "jackets").glob("*.yaml"))
    assert len(paths) >= 2
    for path in paths:
        layout = load_layout(path)
        assert layout.box_count == 10 and layout.motors
        for box in range(1, layout.box_count + 1):
            assert all(0 <= m < len(layout.motors) for m in layout.motors_for(box))


def test_vest_boxes_run_the_motor_under_them_and_sides_are_the_wearers() -> None:
    assert [VEST.motors_for(b) for b in range(1, 11)] == [(i,) for i in range(10)]
    assert VEST.motors_for(0) == ()  # no motor on the face
    # Box 1 is the top-left box on screen: the remote person's right shoulder.
    assert VEST.motors[VEST.motors_for(1)[0]].side == "right"
    assert VEST.motors[VEST.motors_for(5)[0]].side == "left"
    assert VEST.motors[VEST.motors_for(8)[0]].name == "centre-chest"


def test_a_mirrored_view_flips_columns_and_u_but_not_rows() -> None:
    assert render(VEST, 1, 0.5, 0.5, 1.0, smooth=False, mirrored=True) == (MotorLevel(4, 1.0),)
    assert render(VEST, 8, 0.5, 0.5, 1.0, smooth=False, mirrored=True) == (MotorLevel(7, 1.0),)
    mirrored = render(VEST, 2, 0.25, 0.5, 1.0, smooth=True, mirrored=True)
    assert {lv.motor for lv in mirrored} == {3, 4}  # box 4, u = 0.75: towards box 5
    assert mirror_box(VEST, 0, 0.3) == (0, 0.3)


def test_discrete_rendering_ignores_the_position() -> None:
    for u, v in ((0.0, 0.0), (0.9, 0.3)):
        assert render(VEST, 7, u, v, 0.6, smooth=False) == (MotorLevel(6, 0.6),)


def test_smooth_touch_at_the_box_centre_is_its_own_motor() -> None:
    assert levels(3, 0.5, 0.5, 0.8) == pytest.approx({2: 0.8})


def test_smooth_touch_on_a_box_edge_splits_energy_between_neighbours() -> None:
    # u = 1.0 in box 3 is halfway between motors 2 and 3: β = 0.5, A = √0.5·Aᵥ each.
    assert levels(3, 1.0, 0.5) == pytest.approx({2: math.sqrt(0.5), 3: math.sqrt(0.5)})
    # a quarter of the way from motor 2 to motor 3: A₁ = √0.75, A₂ = √0.25
    assert levels(3, 0.75, 0.5) == pytest.approx({2: math.sqrt(0.75), 3: 0.5})
    # between the rows too: the four motors around the corner of boxes 3, 4, 8, 9
    assert levels(3, 1.0, 1.0) == pytest.approx({2: 0.5, 3: 0.5, 7: 0.5, 8: 0.5})


def test_smooth_touch_at_the_outer_edge_stays_on_the_edge_motor() -> None:
    assert levels(1, 0.0, 0.0) == pytest.approx({0: 1.0})


@given(box=st.integers(1, 10), u=st.floats(0, 1), v=st.floats(0, 1), a=st.floats(0.01, 1))
def test_smooth_rendering_keeps_the_touch_energy(box: int, u: float, v: float,
                                                  a: float) -> None:
    out = levels(box, u, v, a)
    assert 1 <= len(out) <= 4
    assert sum(x * x for x in out.values()) == pytest.approx(a * a)


def test_caps_limit_intensity_motor_count_and_lease_before_sending() -> None:
    caps = WearerCaps.from_settings(JacketSettings(max_intensity=0.5, max_motors=2,
                                                   max_lease_ms=800))
    rendered = render(VEST, 3, 0.9, 0.8, 1.0, smooth=True)
    assert len(rendered) == 4
    wire, lease = caps.apply(rendered, 5000)
    assert len(wire) == 2 and max(wire.values()) <= 128 and lease == 800
    strongest = sorted(rendered, key=lambda lv: -lv.intensity)[:2]
    assert set(wire) == {lv.motor for lv in strongest}


def test_caps_are_tightened_by_the_firmware_hello() -> None:
    hello = Hello(1, 0, 1, 10, 600, 500, 3, 1, 10000)
    caps = WearerCaps.from_settings(JacketSettings(max_motors=4, max_lease_ms=1000), hello)
    assert (caps.max_motors, caps.max_lease_ms) == (3, 600)


def test_a_bad_layout_is_one_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\ncolumns: 5\nrows: 2\nbox_width_mm: 80\nbox_height_mm: 100\n"
                    "motors:\n  - {name: a, x_mm: 1, y_mm: 1}\nface: [nose]\n")
    with pytest.raises(JacketError, match=r"bad.yaml: face: unknown motor 'nose'"):
        load_layout(path)
    with pytest.raises(JacketError, match="cannot read"):
        load_layout(tmp_path / "missing.yaml")
