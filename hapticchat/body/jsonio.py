"""JSON conversion of a `BodyLayout`, kept at the edge (`hapticchat regions --json`, the UI).

The shape is the one `hapticchat regions` documents, normalised frame coordinates throughout:
`{"face": [x, y, w, h], "boxes": [{"id", "x", "y", "w", "h", "row", "col", "side", "visible",
"label"}], "held", "frame_px": [width_px, height_px]}`; no layout is `{"face": null, "boxes": []}`.
`layout_from_dict` reads it back (a UI or a test may receive layouts as JSON) and checks it.
"""

from __future__ import annotations

import json
from typing import Any

from hapticchat.body.layout import BodyLayout, Box, inside_fraction
from hapticchat.errors import BodyError

__all__ = ["layout_from_dict", "layout_to_dict", "layout_to_json"]

# Enough digits for sub-pixel positions on any screen, short enough to read.
_DIGITS = 6


def _r(value: float) -> float:
    return round(float(value), _DIGITS)


def layout_to_dict(layout: BodyLayout | None) -> dict[str, Any]:
    """Plain JSON-ready data; None becomes `{"face": null, "boxes": []}`."""
    if layout is None:
        return {"face": None, "boxes": []}
    face = layout.face
    return {
        "face": [_r(face.x), _r(face.y), _r(face.w), _r(face.h)],
        "boxes": [
            {"id": b.id, "x": _r(b.x), "y": _r(b.y), "w": _r(b.w), "h": _r(b.h), "row": b.row,
             "col": b.col, "side": b.side, "visible": b.visible, "label": b.label}
            for b in layout.boxes
        ],
        "held": layout.held,
        "frame_px": [layout.frame_width_px, layout.frame_height_px],
    }


def layout_to_json(layout: BodyLayout | None) -> str:
    """One line of JSON (`layout_to_dict`)."""
    return json.dumps(layout_to_dict(layout), separators=(",", ":"))


def layout_from_dict(data: Any, *, t_ms: float = 0.0) -> BodyLayout | None:
    """The layout `layout_to_dict` wrote; `BodyError` naming the first bad field."""
    try:
        if data["face"] is None:
            return None
        width_px, height_px = (int(v) for v in data["frame_px"])
        x, y, w, h = (float(v) for v in data["face"])
        face = Box(0, x, y, w, h, None, None, "centre", "face", inside_fraction(x, y, w, h))
        boxes = []
        for i, item in enumerate(data["boxes"], start=1):
            if int(item["id"]) != i:
                raise BodyError(f"layout JSON: boxes[{i - 1}].id is {item['id']}, expected {i}")
            bx, by, bw, bh = (float(item[k]) for k in ("x", "y", "w", "h"))
            side = item["side"]
            if side not in ("left", "right", "centre"):
                raise BodyError(f"layout JSON: boxes[{i - 1}].side is {side!r}")
            name = str(item.get("label", "")).partition("(")[2].rstrip(")") or side
            boxes.append(Box(i, bx, by, bw, bh, int(item["row"]), int(item["col"]), side, name,
                             inside_fraction(bx, by, bw, bh)))
        if not boxes:
            raise BodyError("layout JSON: a layout with a face needs boxes")
        rows = max(b.row for b in boxes if b.row is not None) + 1
        columns = max(b.col for b in boxes if b.col is not None) + 1
        return BodyLayout(t_ms, width_px, height_px, face, tuple(boxes), rows, columns,
                          bool(data.get("held", False)))
    except (KeyError, TypeError, ValueError) as exc:
        raise BodyError(f"layout JSON: missing or malformed field ({exc})") from exc

