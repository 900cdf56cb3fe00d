"""The Vitruvian box layout and the hit test (the paper's §4.3.1, Figs. 17–18).

The detected face box is taken as the face length, hairline to chin (`face_length_boxes` box
heights, 1.0 in the paper). By the Vitruvian proportions the shoulders are `shoulder_width_faces`
(2.5) face lengths wide; the shoulder line lies `neck_gap_faces` face lengths below the chin,
centred under the face; the shoulder width is cut into `columns` (5) squares and `rows` rows of
them cover the body below. Boxes are squares in pixels and are stored in normalised frame
coordinates (`x`, `y`, `w`, `h` in 0..1 of the frame width and height), so they survive a change
of video resolution. Ids: 0 = face, 1..rows*columns row-major from the top-left box as seen on
screen. `side` is the remote person's own left/right: the person faces the camera, so their left
shoulder is on the viewer's right unless the video is shown mirrored. Boxes are half-open
(`x <= fx < x + w`), so a point on an edge shared by two boxes belongs to the right/lower one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from hapticchat.errors import BodyError
from hapticchat.settings import BodySettings

__all__ = ["FACE_ID", "BodyLayout", "Box", "Hit", "Side", "build_layout", "inside_fraction"]

FACE_ID = 0

# In box widths: far below a pixel, far above float rounding.
_EDGE_TOLERANCE = 1e-9

Side = Literal["left", "right", "centre"]

# Body part under each row of boxes, top row first (row 0 sits on the shoulder line).
_ROW_PARTS = ("upper chest", "chest", "upper belly", "belly", "lower belly")


@dataclass(frozen=True)
class Box:
    """One body region in normalised frame coordinates; `row`/`col` are None for the face."""

    id: int
    x: float
    y: float
    w: float
    h: float
    row: int | None
    col: int | None
    side: Side
    name: str
    inside_fraction: float

    @property
    def visible(self) -> bool:
        """The whole box lies inside the frame."""
        return self.inside_fraction == 1.0

    @property
    def number(self) -> str:
        """The id as the paper prints it on screen: two digits ("08")."""
        return f"{self.id:02d}"

    @property
    def label(self) -> str:
        """For printing: "05 (left shoulder)"."""
        return f"{self.number} ({self.name})"

    @property
    def cx(self) -> float:
        return self.x + self.w / 2.0

    @property
    def cy(self) -> float:
        return self.y + self.h / 2.0

    def contains(self, fx: float, fy: float) -> bool:
        return self.x <= fx < self.x + self.w and self.y <= fy < self.y + self.h


@dataclass(frozen=True)
class Hit:
    """A touched box and where inside it the touch is (0..1 right and down from its top-left)."""

    box_id: int
    box: Box
    u_in_box: float
    v_in_box: float


@dataclass(frozen=True)
class BodyLayout:
    """The face and the numbered torso boxes found on one frame."""

    t_ms: float
    frame_width_px: int
    frame_height_px: int
    face: Box
    boxes: tuple[Box, ...]
    rows: int
    columns: int
    held: bool = False

    @property
    def all_boxes(self) -> tuple[Box, ...]:
        """The face (id 0) followed by the torso boxes, so `all_boxes[i].id == i`."""
        return (self.face, *self.boxes)

    def box(self, box_id: int) -> Box:
        if not 0 <= box_id <= len(self.boxes):
            raise BodyError(f"no body box {box_id:02d}: ids are 00..{len(self.boxes):02d}")
        return self.all_boxes[box_id]

    def hit(self, fx: float, fy: float) -> Hit | None:
        """The box under the frame point (`fx`, `fy`), or None outside every box or the frame."""
        if not (0.0 <= fx < 1.0 and 0.0 <= fy < 1.0):
            return None
        if self.face.contains(fx, fy):
            face = self.face
            return _hit(face, (fx - face.x) / face.w, (fy - face.y) / face.h)
        # The grid is regular: index it instead of testing boxes, so shared edges are exact.
        first = self.boxes[0]
        gx = (fx - first.x) / first.w
        gy = (fy - first.y) / first.h
        # The tolerance puts a box's own top-left corner in it despite rounding of x0 + col * w.
        col, row = math.floor(gx + _EDGE_TOLERANCE), math.floor(gy + _EDGE_TOLERANCE)
        if not (0 <= col < self.columns and 0 <= row < self.rows):
            return None
        return _hit(self.boxes[row * self.columns + col], gx - col, gy - row)


def _hit(box: Box, u: float, v: float) -> Hit:
    return Hit(box.id, box, min(max(u, 0.0), 1.0), min(max(v, 0.0), 1.0))


def build_layout(face_px: tuple[float, float, float, float], frame_width_px: int,
                 frame_height_px: int, settings: BodySettings, *, t_ms: float = 0.0,
                 held: bool = False) -> BodyLayout:
    """The layout hung on a face box (`x, y, w, h` in pixels of a frame of the given size)."""
    if frame_width_px <= 0 or frame_height_px <= 0:
        raise BodyError(f"frame size {frame_width_px} x {frame_height_px} px is empty")
    fx_px, fy_px, fw_px, fh_px = face_px
    s = settings
    face_length_px = fh_px * s.face_length_boxes
    shoulder_px = s.shoulder_width_faces * face_length_px
    side_px = shoulder_px / s.columns
    left_px = fx_px + fw_px / 2.0 - shoulder_px / 2.0
    top_px = fy_px + fh_px + s.neck_gap_faces * face_length_px

    def make(box_id: int, x: float, y: float, w: float, h: float, row: int | None,
             col: int | None, side: Side, name: str) -> Box:
        nx, ny = x / frame_width_px, y / frame_height_px
        nw, nh = w / frame_width_px, h / frame_height_px
        return Box(box_id, nx, ny, nw, nh, row, col, side, name, inside_fraction(nx, ny, nw, nh))

    face = make(FACE_ID, fx_px, fy_px, fw_px, fh_px, None, None, "centre", "face")
    boxes = []
    for row in range(s.rows):
        for col in range(s.columns):
            side = _side(col, s.columns, mirrored=s.mirrored)
            boxes.append(make(1 + row * s.columns + col, left_px + col * side_px,
                              top_px + row * side_px, side_px, side_px, row, col, side,
                              _name(row, col, s.columns, side)))
    return BodyLayout(t_ms, frame_width_px, frame_height_px, face, tuple(boxes), s.rows,
                      s.columns, held)


def _side(col: int, columns: int, *, mirrored: bool) -> Side:
    offset = col - (columns - 1) / 2.0
    if offset == 0:
        return "centre"
    # Facing the camera, the person's right hand is on the viewer's left.
    on_viewers_left = offset < 0
    return "left" if on_viewers_left == mirrored else "right"


def _name(row: int, col: int, columns: int, side: Side) -> str:
    """"left shoulder", "right inner chest", "centre upper belly": unique within the layout."""
    part = _ROW_PARTS[row] if row < len(_ROW_PARTS) else f"row {row + 1}"
    if side == "centre":
        return f"centre {part}"
    per_side = columns // 2
    distance = min(col, columns - 1 - col)  # 0 = the outermost column of that side
    rank = per_side - distance  # 1 = next to the centre .. per_side = outermost
    if row == 0:
        if rank == per_side:
            return f"{side} shoulder"
        per_side -= 1  # the shoulder took the outermost column
    return f"{side} {_qualifier(rank, per_side)}{part}"


def _qualifier(rank: int, per_side: int) -> str:
    if per_side <= 1:
        return ""
    if per_side == 2:
        return ("inner ", "outer ")[rank - 1]
    if per_side == 3:
        return ("inner ", "middle ", "outer ")[rank - 1]
    return f"{rank}. "


def inside_fraction(x: float, y: float, w: float, h: float) -> float:
    """Share of the normalised box's area that lies inside the frame (0..1)."""
    if w <= 0 or h <= 0:
        return 0.0
    if x >= 0.0 and y >= 0.0 and x + w <= 1.0 and y + h <= 1.0:
        return 1.0  # exact, not 1 - 1e-16 from the division below
    iw = max(0.0, min(x + w, 1.0) - max(x, 0.0))
    ih = max(0.0, min(y + h, 1.0) - max(y, 0.0))
    return (iw * ih) / (w * h)
