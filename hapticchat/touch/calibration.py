"""The touch calibration (§3.2.1, §3.4): bottom border, reference touches and derived constants.

`calibrate` takes the capture of the triangle pattern and the reference captures (images and
their known screen points) and returns a frozen `Calibration`: the border row, every reference's
observed tip and length, `d` and `K` from eq. (7), and the midline column and EA₁ of eq. (11).
`calibration_to_dict` / `calibration_from_dict` are the YAML edge (the file itself is written by
`hapticchat.apps`); loading validates every field. A reference the method cannot see, or two
references that make eq. (7) or (11) degenerate, raise `CalibrationError` saying what to redo.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from hapticchat.errors import CalibrationError
from hapticchat.settings import ScreenSettings, TrackerSettings
from hapticchat.touch.border import Border, detect_border
from hapticchat.touch.finger import find_finger
from hapticchat.touch.geometry import (
    HorizontalModel,
    VerticalModel,
    solve_horizontal,
    solve_vertical,
)

__all__ = [
    "CALIBRATION_FORMAT",
    "Calibration",
    "ReferenceCapture",
    "ReferenceObservation",
    "calibrate",
    "calibration_from_dict",
    "calibration_to_dict",
]

CALIBRATION_FORMAT = "hapticchat-calibration/1"


@dataclass(frozen=True)
class ReferenceCapture:
    """A camera image of a finger resting on a known screen point (screen pixels)."""

    image: np.ndarray
    x_px: float
    y_px: float


@dataclass(frozen=True)
class ReferenceObservation:
    """What the tracker saw of one reference: its point (mm) and the finger's tip and length."""

    x_mm: float
    y_mm: float
    tip_u_px: float
    tip_v_px: float
    length_px: float


@dataclass(frozen=True)
class Calibration:
    """Everything the tracker needs besides the image: border, references, eqs. (7) and (11)."""

    screen: ScreenSettings
    camera_width_px: int
    camera_height_px: int
    border_v_px: float
    apex_u_px: float
    roll_deg: float
    references: tuple[ReferenceObservation, ...]
    d_mm: float
    k_px_mm: float
    midline_u_px: float
    ea1_px: float

    @property
    def vertical(self) -> VerticalModel:
        return VerticalModel(self.k_px_mm, self.d_mm, self.screen.height_mm)

    @property
    def horizontal(self) -> HorizontalModel:
        return HorizontalModel(self.midline_u_px, self.ea1_px, self.screen.width_mm)


def calibrate(triangle: np.ndarray, references: Sequence[ReferenceCapture],
              screen: ScreenSettings, settings: TrackerSettings) -> Calibration:
    """Calibrate from the triangle capture and the paper's two references (the first two)."""
    border: Border = detect_border(triangle)
    if len(references) < 2:
        raise CalibrationError(
            f"calibration needs two reference touches, got {len(references)}: touch the "
            "midpoint at 1/3 of the height and the point 101 px right of it at 22/30")
    observed = []
    for k, ref in enumerate(references[:2]):
        x_mm, y_mm = ref.x_px * screen.mm_per_px_x, ref.y_px * screen.mm_per_px_y
        if ref.image.shape[:2] != triangle.shape[:2]:
            raise CalibrationError(
                f"reference {k + 1}: image is {ref.image.shape[1]}×{ref.image.shape[0]} but the "
                "triangle capture is not; capture everything with one camera resolution")
        finger = find_finger(ref.image, border.v_px, settings)
        if finger is None or finger.length_px <= 0:
            raise CalibrationError(
                f"reference {k + 1} ({x_mm:.0f}, {y_mm:.0f} mm): no finger found below the "
                "bottom border; the point may be outside the camera's view: lower the "
                "reference, or raise/tilt the camera, keep the finger on it and capture again")
        observed.append(ReferenceObservation(x_mm, y_mm, finger.tip_u_px, finger.tip_v_px,
                                             finger.length_px))
    r1, r2 = observed
    vertical = solve_vertical(r1.length_px, r2.length_px, r1.y_mm, r2.y_mm, screen.height_mm)
    horizontal = solve_horizontal(r1.tip_u_px, r1.y_mm, r1.x_mm, r2.tip_u_px, r2.y_mm, r2.x_mm,
                                  vertical.d_mm, screen.width_mm)
    return Calibration(
        screen=screen, camera_width_px=int(triangle.shape[1]),
        camera_height_px=int(triangle.shape[0]), border_v_px=border.v_px,
        apex_u_px=border.apex_u_px, roll_deg=border.roll_deg, references=tuple(observed),
        d_mm=vertical.d_mm, k_px_mm=vertical.k_px_mm,
        midline_u_px=horizontal.midline_u_px, ea1_px=horizontal.ea1_px,
    )


def calibration_to_dict(calibration: Calibration) -> dict[str, Any]:
    """Plain data for YAML (floats rounded to what the method can resolve)."""
    data = asdict(calibration)
    data["references"] = [asdict(r) for r in calibration.references]
    return {"format": CALIBRATION_FORMAT, **data}


_FLOATS = ("border_v_px", "apex_u_px", "roll_deg", "d_mm", "k_px_mm", "midline_u_px", "ea1_px")


def calibration_from_dict(data: Any, *, source: str) -> Calibration:
    """A validated `Calibration` from YAML data; `CalibrationError` names the bad field."""
    def fail(where: str, what: str) -> CalibrationError:
        return CalibrationError(f"{source}: {where}: {what} (run `hapticchat calibrate` again)")

    def number(value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or \
                not math.isfinite(value):
            raise fail(where, f"expected a number, got {value!r}")
        return float(value)

    if not isinstance(data, Mapping):
        raise fail("(top level)", "expected a mapping")
    if data.get("format") != CALIBRATION_FORMAT:
        raise fail("format", f"expected {CALIBRATION_FORMAT!r}, got {data.get('format')!r}")
    expected = {"format", "screen", "camera_width_px", "camera_height_px", "references", *_FLOATS}
    for key in expected - set(data):
        raise fail(key, "missing")
    for key in set(data) - expected:
        raise fail(key, "unknown field")
    s = data["screen"]
    if not isinstance(s, Mapping) or set(s) != {"width_mm", "height_mm", "width_px", "height_px"}:
        raise fail("screen", "expected width_mm, height_mm, width_px, height_px")
    screen = ScreenSettings(
        width_mm=number(s["width_mm"], "screen.width_mm"),
        height_mm=number(s["height_mm"], "screen.height_mm"),
        width_px=int(number(s["width_px"], "screen.width_px")),
        height_px=int(number(s["height_px"], "screen.height_px")),
    )
    refs = data["references"]
    if not isinstance(refs, list) or len(refs) < 2:
        raise fail("references", "expected a list of at least two references")
    fields = ("x_mm", "y_mm", "tip_u_px", "tip_v_px", "length_px")
    references = []
    for i, ref in enumerate(refs):
        if not isinstance(ref, Mapping) or set(ref) != set(fields):
            raise fail(f"references[{i}]", f"expected the fields {', '.join(fields)}")
        references.append(ReferenceObservation(
            *(number(ref[f], f"references[{i}].{f}") for f in fields)))
    values = {key: number(data[key], key) for key in _FLOATS}
    calibration = Calibration(
        screen=screen, camera_width_px=int(number(data["camera_width_px"], "camera_width_px")),
        camera_height_px=int(number(data["camera_height_px"], "camera_height_px")),
        references=tuple(references), **values,
    )
    if calibration.k_px_mm <= 0 or calibration.ea1_px == 0:
        raise fail("k_px_mm", "K must be positive and EA₁ non-zero")
    return calibration
