"""The paper's camera geometry (§3.4): finger length ↔ vertical position, tip column ↔ horizontal.

Pure functions of millimetres and pixels under the paper's assumption (optical axis parallel to
the screen and to y, no roll). `K = f_y·z_c` and `d` (camera to the displayed area's top border,
along y) come from two reference touches by eq. (7); eq. (5) inverts the similar-triangle length
of eqs. (1)–(3). Horizontally, eqs. (11)–(14) scale a tip column's offset from the screen's
midline column by its depth `F_v + d`. Equation numbers follow the project's reconstruction of
the paper (docs/evaluation.md). Degenerate inputs raise `CalibrationError`.
"""

from __future__ import annotations

from dataclasses import dataclass

from hapticchat.errors import CalibrationError

__all__ = [
    "HorizontalModel",
    "VerticalModel",
    "finger_length_px",
    "horizontal_mm",
    "solve_horizontal",
    "solve_vertical",
    "tip_column_px",
    "vertical_mm",
]

_EPS = 1e-9


@dataclass(frozen=True)
class VerticalModel:
    """`l = K·(1/(F_v + d) − 1/(H + d))` (eqs. 1–3): K in px·mm, d and H in mm."""

    k_px_mm: float
    d_mm: float
    height_mm: float


@dataclass(frozen=True)
class HorizontalModel:
    """`u = u_m + EA₁·(F_h − W/2)/(F_v + d)` (eqs. 11–14): the midline column and the scale."""

    midline_u_px: float
    ea1_px: float
    width_mm: float


def finger_length_px(y_mm: float, model: VerticalModel) -> float:
    """Eqs. (1)–(3): the visible finger length, border row to tip, of a touch at F_v = `y_mm`."""
    h, d = model.height_mm, model.d_mm
    return model.k_px_mm * (1.0 / (y_mm + d) - 1.0 / (h + d))


def solve_vertical(l1_px: float, l2_px: float, y1_mm: float, y2_mm: float,
                   height_mm: float) -> VerticalModel:
    """Eq. (7): d and K from two references at F_v1, F_v2 with measured lengths l1, l2."""
    h = height_mm
    if abs(l1_px - l2_px) < _EPS or abs(y1_mm - y2_mm) < _EPS:
        raise CalibrationError(
            f"the two references give the same finger length ({l1_px:.1f} px) or height: "
            "touch reference points at two different heights and capture them again")
    denominator = l1_px * (h - y2_mm) - l2_px * (h - y1_mm)
    if abs(denominator) < _EPS:
        raise CalibrationError(
            "eq. (7) is degenerate (l1·(H−F_v2) = l2·(H−F_v1)): the reference lengths do not "
            "fit one camera; check the border row and capture the references again")
    d = (l2_px * (h - y1_mm) * y2_mm - l1_px * (h - y2_mm) * y1_mm) / denominator
    if not d + min(y1_mm, y2_mm) > 0:
        raise CalibrationError(
            f"eq. (7) puts the camera inside the screen (d = {d:.1f} mm): the nearer reference "
            "must show the longer finger; check that the references are in the right order")
    if abs(h - y1_mm) < _EPS:
        raise CalibrationError("reference 1 lies on the bottom border: use a point above it")
    k = l1_px * (y1_mm + d) * (h + d) / (h - y1_mm)
    if not k > 0:
        raise CalibrationError(
            f"eq. (7) gives K = {k:.1f} px·mm (must be positive): the finger lengths are not "
            "measured below the border; recalibrate the border, then the references")
    return VerticalModel(k_px_mm=k, d_mm=d, height_mm=h)


def vertical_mm(length_px: float, model: VerticalModel) -> float:
    """Eq. (5): F_v (mm from the top border) from the finger length `l`."""
    k, d, h = model.k_px_mm, model.d_mm, model.height_mm
    return (k * h - length_px * d * (h + d)) / (length_px * (h + d) + k)


def solve_horizontal(u1_px: float, y1_mm: float, x1_mm: float,
                     u2_px: float, y2_mm: float, x2_mm: float,
                     d_mm: float, width_mm: float) -> HorizontalModel:
    """Eq. (11) and the midline column from the two references' tip columns.

    The paper's reference 1 touches the midline (x = W/2), so its tip column is the midline
    column u_m at every depth; reference 2, Δx₂ right of it, gives EA₁. References off the
    midline are solved as the same two linear equations in u_m and EA₁.
    """
    a1 = (x1_mm - width_mm / 2.0) / (y1_mm + d_mm)
    a2 = (x2_mm - width_mm / 2.0) / (y2_mm + d_mm)
    if abs(a2 - a1) < _EPS:
        raise CalibrationError(
            "eq. (11) is degenerate: the two references lie on one ray from the camera; "
            "place reference 2 to the side of reference 1 (the paper: 101 px right)")
    ea1 = (u2_px - u1_px) / (a2 - a1)                    # eq. (11)
    if abs(ea1) < _EPS:
        raise CalibrationError(
            "eq. (11) gives EA₁ = 0: the references' tips are in one image column; "
            "check that reference 2 was touched right of the midline")
    midline = u1_px - ea1 * a1
    return HorizontalModel(midline_u_px=midline, ea1_px=ea1, width_mm=width_mm)


def horizontal_mm(u_px: float, y_mm: float, d_mm: float, model: HorizontalModel) -> float:
    """Eqs. (12)–(14): F_h (mm from the left edge) from the tip column at depth F_v + d."""
    return model.width_mm / 2.0 + (u_px - model.midline_u_px) * (y_mm + d_mm) / model.ea1_px


def tip_column_px(x_mm: float, y_mm: float, d_mm: float, model: HorizontalModel) -> float:
    """The inverse of `horizontal_mm`: where a touch at (x, y) mm shows in the image."""
    return model.midline_u_px + model.ea1_px * (x_mm - model.width_mm / 2.0) / (y_mm + d_mm)
