"""The Vitruvian layout on a real photograph and on hand-computed boxes; hit tests; JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hapticchat.body import (
    BodyLayout,
    BodyRegions,
    build_layout,
    layout_from_dict,
    layout_to_dict,
    layout_to_json,
)
from hapticchat.errors import BodyError
from hapticchat.settings import BodySettings

W, H = 640, 480


def px(layout: BodyLayout, box_id: int) -> tuple[float, float, float, float]:
    b = layout.box(box_id)
    return (b.x * layout.frame_width_px, b.y * layout.frame_height_px,
            b.w * layout.frame_width_px, b.h * layout.frame_height_px)


def test_hand_computed_layout() -> None:
    # Face 80 px at (280, 60): shoulders 2.5 * 80 = 200 px wide, centred on x = 320, starting
    # 0.25 * 80 = 20 px below the chin (y = 160); squares of 200 / 5 = 40 px.
    layout = build_layout((280.0, 60.0, 80.0, 80.0), W, H, BodySettings(), t_ms=12.0)
    assert layout.t_ms == 12.0 and (layout.rows, layout.columns) == (2, 5)
    assert [b.id for b in layout.all_boxes] == list(range(11))
    assert px(layout, 0) == pytest.approx((280, 60, 80, 80))
    for box in layout.boxes:
        row, col = divmod(box.id - 1, 5)
        assert (box.row, box.col) == (row, col)
        assert px(layout, box.id) == pytest.approx((220 + 40 * col, 160 + 40 * row, 40, 40))
        assert box.visible and box.inside_fraction == 1.0


def test_astronaut_layout_follows_the_rules(astronaut_bgr: np.ndarray) -> None:
    layout = BodyRegions().process(astronaut_bgr, 0.0)
    assert layout is not None and not layout.held
    fx, fy, fw, fh = px(layout, 0)
    assert (layout.frame_width_px, layout.frame_height_px) == (512, 512)
    side = 2.5 * fh / 5
    left = fx + fw / 2 - 2.5 * fh / 2
    top = fy + fh + 0.25 * fh
    for box in layout.boxes:
        assert box.row is not None and box.col is not None
        assert px(layout, box.id) == pytest.approx(
            (left + box.col * side, top + box.row * side, side, side), abs=1e-9)
    # The grid spans exactly the shoulder width and sits centred under the face.
    first, last = layout.box(1), layout.box(5)
    assert (last.x + last.w - first.x) * 512 == pytest.approx(2.5 * fh)
    assert (first.x + last.x + last.w) / 2 == pytest.approx(layout.face.cx)


def test_sides_are_the_remote_persons_and_flip_when_mirrored() -> None:
    plain = build_layout((280.0, 60.0, 80.0, 80.0), W, H, BodySettings())
    assert [b.side for b in plain.boxes[:5]] == ["right", "right", "centre", "left", "left"]
    assert plain.box(1).label == "01 (right shoulder)"
    assert plain.box(5).label == "05 (left shoulder)"
    assert plain.box(8).label == "08 (centre chest)"
    assert plain.box(2).label == "02 (right upper chest)"
    assert plain.box(6).label == "06 (right outer chest)"
    assert plain.box(9).label == "09 (left inner chest)"
    assert len({b.name for b in plain.all_boxes}) == 11
    assert plain.face.label == "00 (face)"
    assert plain.box(8).number == "08"
    mirrored = build_layout((280.0, 60.0, 80.0, 80.0), W, H, BodySettings(mirrored=True))
    assert [b.side for b in mirrored.boxes[:5]] == ["left", "left", "centre", "right", "right"]
    assert mirrored.box(1).label == "01 (left shoulder)"


def test_rows_columns_and_ratios_are_settings() -> None:
    s = BodySettings(rows=3, columns=4, shoulder_width_faces=2.0, neck_gap_faces=0.5,
                     face_length_boxes=1.25)
    layout = build_layout((300.0, 40.0, 40.0, 40.0), W, H, s)
    # Face length 1.25 * 40 = 50 px: shoulders 100 px, squares 25 px, line 25 px below the chin.
    assert len(layout.boxes) == 12 and layout.box(12).row == 2 and layout.box(12).col == 3
    assert px(layout, 1) == pytest.approx((270, 105, 25, 25))
    assert px(layout, 12) == pytest.approx((345, 155, 25, 25))
    assert {b.side for b in layout.boxes if b.col in (0, 1)} == {"right"}
    # Four columns: no centre column, two per side.
    assert layout.box(9).name == "right outer upper belly"
    assert layout.box(2).name == "right upper chest" and layout.box(4).name == "left shoulder"
    assert len({b.name for b in layout.boxes}) == 12


def test_boxes_off_the_frame_are_not_visible() -> None:
    # A face low in the frame: the second row (y 460..500 of 480) is half outside.
    layout = build_layout((280.0, 320.0, 80.0, 80.0), W, H, BodySettings())
    assert all(b.visible for b in layout.boxes[:5])
    assert not any(b.visible for b in layout.boxes[5:])
    assert layout.box(6).inside_fraction == pytest.approx(0.5)
    # Face centre at x = 50 px: the grid starts at -50 px, so box 1 is out and box 2 partly.
    edge = build_layout((10.0, 60.0, 80.0, 80.0), W, H, BodySettings())
    assert edge.box(1).inside_fraction == 0.0 and not edge.box(1).visible
    assert edge.box(2).inside_fraction == pytest.approx(0.75)  # x -10..30 px
    assert edge.box(3).visible


def test_hits_on_centres_edges_and_outside(astronaut_bgr: np.ndarray) -> None:
    layout = BodyRegions().process(astronaut_bgr, 0.0)
    assert layout is not None
    for box in layout.all_boxes:
        hit = layout.hit(box.cx, box.cy)
        assert hit is not None and hit.box_id == box.id and hit.box == box
        assert (hit.u_in_box, hit.v_in_box) == pytest.approx((0.5, 0.5))
        # Top-left corner is inside (u = v = 0); just short of the far corner still inside.
        corner = layout.hit(box.x, box.y)
        assert corner is not None and corner.box_id == box.id
        assert (corner.u_in_box, corner.v_in_box) == pytest.approx((0.0, 0.0), abs=1e-9)
        far = layout.hit(box.x + box.w * 0.999, box.y + box.h * 0.999)
        assert far is not None and far.box_id == box.id
        assert far.u_in_box == pytest.approx(0.999) and far.v_in_box == pytest.approx(0.999)
    one, six = layout.box(1), layout.box(6)
    # Across a shared edge the point moves to the neighbour: right of box 1 is box 2, below is 6.
    right = layout.hit(one.x + one.w * 1.001, one.cy)
    below = layout.hit(one.cx, one.y + one.h * 1.001)
    assert right is not None and right.box_id == 2
    assert below is not None and below.box_id == 6
    # Outside: left of the grid, below the last row, between face and shoulders, off the frame.
    eps = 1e-6
    assert layout.hit(one.x - eps, one.cy) is None
    assert layout.hit(six.cx, six.y + six.h + eps) is None
    assert layout.hit(layout.box(5).x + layout.box(5).w + eps, one.cy) is None
    face = layout.face
    assert layout.hit(face.cx, face.y + face.h + 0.5 * (one.y - face.y - face.h)) is None
    assert layout.hit(-0.1, 0.5) is None and layout.hit(0.5, 1.0) is None


def test_hits_only_inside_the_frame_on_a_partly_visible_box() -> None:
    layout = build_layout((10.0, 60.0, 80.0, 80.0), W, H, BodySettings())
    box2 = layout.box(2)  # x from -10 to 30 px
    hit = layout.hit(20 / W, box2.cy)
    assert hit is not None and hit.box_id == 2 and hit.u_in_box == pytest.approx(0.75)
    assert layout.hit(-5 / W, box2.cy) is None


def test_box_lookup_checks_the_id() -> None:
    layout = build_layout((280.0, 60.0, 80.0, 80.0), W, H, BodySettings())
    with pytest.raises(BodyError, match=r"no body box 11: ids are 00\.\.10"):
        layout.box(11)


def test_json_has_the_documented_shape_and_round_trips(astronaut_bgr: np.ndarray) -> None:
    layout = BodyRegions().process(astronaut_bgr, 5.0)
    assert layout is not None
    data = json.loads(layout_to_json(layout))
    assert data["face"] == pytest.approx([layout.face.x, layout.face.y, layout.face.w,
                                          layout.face.h], abs=1e-6)
    assert len(data["boxes"]) == 10
    assert set(data["boxes"][7]) >= {"id", "x", "y", "w", "h", "row", "col", "side", "visible"}
    assert data["boxes"][7]["label"] == "08 (centre chest)"
    back = layout_from_dict(data, t_ms=5.0)
    assert back is not None
    for a, b in zip(back.all_boxes, layout.all_boxes, strict=True):
        assert (a.id, a.row, a.col, a.side, a.name, a.visible) == (
            b.id, b.row, b.col, b.side, b.name, b.visible)
        assert (a.x, a.y, a.w, a.h) == pytest.approx((b.x, b.y, b.w, b.h), abs=1e-6)
    assert layout_to_dict(None) == {"face": None, "boxes": []}
    assert layout_from_dict({"face": None, "boxes": []}) is None


def test_bad_json_is_a_body_error() -> None:
    layout = build_layout((280.0, 60.0, 80.0, 80.0), W, H, BodySettings())
    data = layout_to_dict(layout)
    del data["boxes"][0]["x"]
    with pytest.raises(BodyError, match="layout JSON: missing or malformed field"):
        layout_from_dict(data)
    data = layout_to_dict(layout)
    data["boxes"][3]["side"] = "up"
    with pytest.raises(BodyError, match=r"boxes\[3\].side"):
        layout_from_dict(data)
