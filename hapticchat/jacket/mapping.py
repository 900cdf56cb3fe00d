"""Which motors a touch runs: jacket layouts, smooth rendering and the wearer's caps.

A `JacketLayout` (`configs/jackets/*.yaml`) places motors on the torso in the coordinates the
toucher sees (x to the right on screen = towards the wearer's left, y down from the shoulder
line) over the body-box grid (box 0 = face, 1..columns*rows row-major from the top-left box on
screen, as `hapticchat.body` numbers them). `render` turns a touch on a box, at (u, v) in [0, 1]
inside it, into motor intensities: discrete (the box's motors at the touch's intensity) or
smooth, where the touch is a phantom actuator between the four neighbouring box motors with the
Tactile Brush energy model (Israr & Poupyrev, CHI 2011): between two motors at fraction β of
the way, A₁ = √(1−β)·Aᵥ and A₂ = √β·Aᵥ, applied along x then y, so the energy Σ A² is Aᵥ².
`WearerCaps.apply` then limits intensity, lease and motor count before anything is sent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from firmware_protocol import Hello
from hapticchat.errors import JacketError
from hapticchat.paths import project_root
from hapticchat.settings import JacketSettings

__all__ = [
    "JacketLayout",
    "Motor",
    "MotorLevel",
    "WearerCaps",
    "load_layout",
    "mirror_box",
    "render",
]

Side = Literal["left", "right", "centre"]


@dataclass(frozen=True)
class Motor:
    """One vibration motor: its index on the wire and where it sits on the torso."""

    index: int
    name: str
    x_mm: float
    y_mm: float
    side: Side


@dataclass(frozen=True)
class MotorLevel:
    """A motor at an intensity 0.0..1.0."""

    motor: int
    intensity: float


@dataclass(frozen=True)
class JacketLayout:
    name: str
    motors: tuple[Motor, ...]
    columns: int
    rows: int
    box_width_mm: float
    box_height_mm: float
    face: tuple[int, ...] = ()
    boxes: dict[int, tuple[int, ...]] = field(default_factory=dict)  # torso box -> motors

    @property
    def box_count(self) -> int:
        """Torso boxes (ids 1..box_count); id 0 is the face."""
        return self.columns * self.rows

    def motors_for(self, box_id: int) -> tuple[int, ...]:
        """The motor indices a touch on `box_id` runs (empty for an unknown box)."""
        if box_id == 0:
            return self.face
        return self.boxes.get(box_id, ())


def load_layout(path: str | Path) -> JacketLayout:
    """Read a layout file (relative paths are from the project folder); JacketError if bad."""
    path = Path(path)
    if not path.is_absolute():
        path = project_root() / path
    try:
        data: Any = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise JacketError(f"jacket layout {path}: cannot read ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise JacketError(f"jacket layout {path}: not valid YAML") from exc
    try:
        return _parse_layout(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise JacketError(f"jacket layout {path}: {exc}") from exc


def _parse_layout(data: Any) -> JacketLayout:
    if not isinstance(data, dict):
        raise ValueError("expected a mapping at the top")
    columns, rows = int(data["columns"]), int(data["rows"])
    width, height = float(data["box_width_mm"]), float(data["box_height_mm"])
    if columns < 1 or rows < 1 or width <= 0 or height <= 0:
        raise ValueError("columns, rows and box sizes must be positive")
    motors = []
    for index, item in enumerate(data["motors"]):
        side = str(item.get("side", "centre"))
        if side not in ("left", "right", "centre"):
            raise ValueError(f"motor {index}: side must be left, right or centre, got {side!r}")
        motors.append(Motor(index, str(item["name"]), float(item["x_mm"]), float(item["y_mm"]),
                            side))  # type: ignore[arg-type]
    if not 1 <= len(motors) <= 16:
        raise ValueError(f"1..16 motors, got {len(motors)}")
    by_name = {m.name: m.index for m in motors}
    if len(by_name) != len(motors):
        raise ValueError("motor names must be unique")

    def indices(names: Any, where: str) -> tuple[int, ...]:
        unknown = [n for n in names if n not in by_name]
        if unknown:
            raise ValueError(f"{where}: unknown motor {unknown[0]!r}")
        return tuple(by_name[n] for n in names)

    boxes: dict[int, tuple[int, ...]] = {}
    for motor in motors:  # default: the motors lying inside each box
        col, row = int(motor.x_mm // width), int(motor.y_mm // height)
        if 0 <= col < columns and 0 <= row < rows:
            box = 1 + row * columns + col
            boxes[box] = (*boxes.get(box, ()), motor.index)
    for key, names in (data.get("boxes") or {}).items():
        box = int(key)
        if not 1 <= box <= columns * rows:
            raise ValueError(f"boxes: box {box} is not 1..{columns * rows}")
        boxes[box] = indices(names, f"boxes.{box}")
    return JacketLayout(str(data["name"]), tuple(motors), columns, rows, width, height,
                        indices(data.get("face") or [], "face"), boxes)


def mirror_box(layout: JacketLayout, box_id: int, u_in_box: float) -> tuple[int, float]:
    """The box id and u of the same body place in the other view (mirrored <-> not)."""
    if not 1 <= box_id <= layout.box_count:
        return box_id, u_in_box
    row, col = divmod(box_id - 1, layout.columns)
    return 1 + row * layout.columns + (layout.columns - 1 - col), 1.0 - u_in_box


def render(layout: JacketLayout, box_id: int, u_in_box: float, v_in_box: float,
           intensity: float, *, smooth: bool, mirrored: bool = False) -> tuple[MotorLevel, ...]:
    """Motor intensities for a touch at (u, v) in box `box_id` (strongest first).

    Box ids and u count from the left of an unmirrored view (box 1 = the wearer's right
    shoulder); `mirrored=True` takes them from a mirrored one.
    """
    intensity = min(max(intensity, 0.0), 1.0)
    if intensity == 0.0 or not 0 <= box_id <= layout.box_count:
        return ()
    if mirrored:
        box_id, u_in_box = mirror_box(layout, box_id, u_in_box)
    if not smooth or box_id == 0:
        return tuple(MotorLevel(m, intensity) for m in layout.motors_for(box_id))
    col, row = divmod(box_id - 1, layout.columns)[::-1]
    u, v = min(max(u_in_box, 0.0), 1.0), min(max(v_in_box, 0.0), 1.0)
    # Box motors sit at box centres (col + 0.5): find the two columns and rows around the touch.
    energy: dict[int, float] = {}
    for cx, wx in _between(col + u, layout.columns):
        for cy, wy in _between(row + v, layout.rows):
            for motor in layout.motors_for(1 + cy * layout.columns + cx):
                energy[motor] = energy.get(motor, 0.0) + wx * wy
    total = sum(energy.values())
    if total <= 0.0:
        return ()
    # A = √w·Aᵥ (Tactile Brush, separably in x and y); renormalised when a neighbour box has
    # no motor, so the touch keeps its energy Aᵥ².
    levels = [MotorLevel(m, intensity * math.sqrt(w / total)) for m, w in energy.items()
              if w > 0.0]
    return tuple(sorted(levels, key=lambda lv: (-lv.intensity, lv.motor)))


def _between(position: float, cells: int) -> list[tuple[int, float]]:
    """The two cells whose centres enclose `position` (in cell units) and their weights
    1 − β and β; one cell at the edges."""
    left = math.floor(position - 0.5)
    beta = position - 0.5 - left
    if left < 0:
        return [(0, 1.0)]
    if left >= cells - 1:
        return [(cells - 1, 1.0)]
    return [(left, 1.0 - beta), (left + 1, beta)]


@dataclass(frozen=True)
class WearerCaps:
    """The wearer's limits, tightened by what the firmware reports in HELLO."""

    max_intensity: float = 1.0
    max_lease_ms: int = 1000
    max_motors: int = 4

    @classmethod
    def from_settings(cls, settings: JacketSettings, hello: Hello | None = None) -> WearerCaps:
        lease, motors = settings.max_lease_ms, settings.max_motors
        if hello is not None:
            lease, motors = min(lease, hello.max_lease_ms), min(motors, hello.max_active)
        return cls(settings.max_intensity, lease, motors)

    def apply(self, levels: tuple[MotorLevel, ...], lease_ms: int) -> tuple[dict[int, int], int]:
        """Wire levels (motor -> 1..255) of the strongest `max_motors` motors, each at most
        `max_intensity`, and the lease clamped to `max_lease_ms`."""
        strongest = sorted(levels, key=lambda lv: (-lv.intensity, lv.motor))[: self.max_motors]
        wire: dict[int, int] = {}
        for level in strongest:
            value = round(min(level.intensity, self.max_intensity) * 255)
            if value > 0:
                wire[level.motor] = value
        return wire, max(0, min(lease_ms, self.max_lease_ms))
