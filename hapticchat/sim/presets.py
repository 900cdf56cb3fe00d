"""Touchset presets (configs/touchsets/*.yaml): the paper's test bench as a plan of frames.

A preset names the screen, the camera, the room, the backgrounds and the users; `load_preset`
validates it into a `Preset` (errors name the file and the key), `plan_touchset` turns it into
the deterministic list of what to render for a seed: calibration patterns, reference touches
(the paper's two, then up to 7 spread over the visible region) and, per (background, user)
group, touch frames on the preset's grid inside the camera's visible triangle, hover frames and
empty frames.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from hapticchat.errors import ConfigError
from hapticchat.paths import config_dir
from hapticchat.settings import ScreenSettings
from hapticchat.sim.camera import CameraModel
from hapticchat.sim.scene import SKIN_PALETTE, Finger, SceneSpec, SensorSpec

__all__ = ["CALIBRATION_SCREENS", "FramePlan", "Preset", "ReferencePlan", "TouchsetPlan", "User",
           "load_preset", "plan_touchset", "preset_path", "reference_points_mm", "visible"]

# Plain screens captured without a finger for calibration (besides the triangle).
CALIBRATION_SCREENS = ("white", "black", "red", "green", "blue")


@dataclass(frozen=True)
class User:
    id: str
    skin: str = "light-medium"
    radius_mm: float = 8.0
    nail: Literal["natural", "red"] = "natural"
    hand: Literal["right", "left"] = "right"
    length_mm: float = 88.0


@dataclass(frozen=True)
class Preset:
    name: str
    scene: SceneSpec
    backgrounds: tuple[str, ...]
    users: tuple[User, ...]
    grid_mm: float
    touches_per_group: int
    hovers_per_group: int
    empties_per_group: int
    margin_px: float = 40.0
    edge_mm: float = 10.0
    tilt_deg: float = 20.0
    elevation_deg: tuple[float, float] = (4.0, 18.0)
    reference_user: str = ""


@dataclass(frozen=True)
class FramePlan:
    displayed: str
    finger: Finger | None
    group: dict[str, str]

    @property
    def touching(self) -> bool:
        return self.finger is not None and self.finger.touching


@dataclass(frozen=True)
class ReferencePlan:
    finger: Finger
    displayed: str = "black"


@dataclass(frozen=True)
class TouchsetPlan:
    preset: Preset
    patterns: tuple[str, ...]
    references: tuple[ReferencePlan, ...]
    frames: tuple[FramePlan, ...]


def preset_path(name_or_path: str) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.is_file():
        return p
    return config_dir() / "touchsets" / f"{name_or_path}.yaml"


def _take(data: dict[str, Any], key: str, kind: type, where: str, default: Any = None) -> Any:
    if key not in data:
        if default is None:
            raise ConfigError(f"{where}: {key}: missing")
        return default
    value = data.pop(key)
    ok = isinstance(value, kind) and not isinstance(value, bool) if kind in (int, float) else (
        isinstance(value, kind))
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value, ok = float(value), True
    if not ok:
        raise ConfigError(f"{where}: {key}: expected {kind.__name__}, got {value!r}")
    return value


def _section(cls: type, data: Any, where: str, **extra: Any) -> Any:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping")
    names = {f.name: f for f in dataclasses.fields(cls)}
    kwargs: dict[str, Any] = dict(extra)
    for key, value in data.items():
        if key not in names:
            raise ConfigError(f"{where}: {key}: unknown key (expected one of {', '.join(names)})")
        default = names[key].default
        if isinstance(default, tuple) and isinstance(value, list):
            value = tuple(value)
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from exc


def load_preset(name_or_path: str) -> Preset:
    path = preset_path(name_or_path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such preset (try paper-desktop or paper-laptop)")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read ({exc})") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    w = str(path)
    screen = _section(ScreenSettings, data.pop("screen", None), f"{w}: screen")
    cam_data = dict(data.pop("camera", None) or {})
    pose = {k: cam_data.pop(k) for k in ("pitch_deg", "yaw_deg", "roll_deg") if k in cam_data}
    try:
        camera = dataclasses.replace(CameraModel.default_for(screen, **cam_data), **pose)
    except TypeError as exc:
        raise ConfigError(f"{w}: camera: {exc}") from exc
    sensor = _section(SensorSpec, data.pop("sensor", None), f"{w}: sensor")
    scene = _section(SceneSpec, data.pop("scene", None), f"{w}: scene", screen=screen,
                     camera=camera, sensor=sensor)
    users_raw = data.pop("users", None)
    if not isinstance(users_raw, list) or not users_raw:
        raise ConfigError(f"{w}: users: expected a non-empty list")
    users = tuple(_section(User, u, f"{w}: users[{i}]") for i, u in enumerate(users_raw))
    for i, u in enumerate(users):
        if u.skin not in SKIN_PALETTE:
            raise ConfigError(f"{w}: users[{i}]: skin: unknown tone {u.skin!r} (expected one of "
                              f"{', '.join(SKIN_PALETTE)})")
    backgrounds = data.pop("backgrounds", None)
    if not isinstance(backgrounds, list) or not all(isinstance(b, str) for b in backgrounds):
        raise ConfigError(f"{w}: backgrounds: expected a list of names")
    elevation = tuple(_take(data, "elevation_deg", list, w, [4.0, 18.0]))
    preset = Preset(
        name=_take(data, "name", str, w), scene=scene, backgrounds=tuple(backgrounds),
        users=users, grid_mm=_take(data, "grid_mm", float, w),
        touches_per_group=_take(data, "touches_per_group", int, w),
        hovers_per_group=_take(data, "hovers_per_group", int, w, 4),
        empties_per_group=_take(data, "empties_per_group", int, w, 4),
        margin_px=_take(data, "margin_px", float, w, 40.0),
        edge_mm=_take(data, "edge_mm", float, w, 10.0),
        tilt_deg=_take(data, "tilt_deg", float, w, 20.0),
        elevation_deg=(float(elevation[0]), float(elevation[-1])),
        reference_user=str(_take(data, "reference_user", str, w, users[0].id)),
    )
    if data:
        raise ConfigError(f"{w}: {next(iter(data))}: unknown key")
    return preset


def visible(preset: Preset, x_mm: float, y_mm: float) -> bool:
    """True when the contact point is on the screen and its tip lands well inside the image."""
    s, cam, m = preset.scene.screen, preset.scene.camera, preset.margin_px
    if not (preset.edge_mm <= x_mm <= s.width_mm - preset.edge_mm
            and preset.edge_mm <= y_mm <= s.height_mm - preset.edge_mm):
        return False
    u, v = cam.project_point(x_mm, y_mm)
    return math.isfinite(v) and v < cam.height_px - m and m < u < cam.width_px - m


def _grid(preset: Preset, offset: float) -> list[tuple[float, float]]:
    s, g = preset.scene.screen, preset.grid_mm
    n_x = int(s.width_mm // g) + 2
    pts = []
    for j in range(int(s.height_mm // g) + 2):
        y = (j + offset) * g
        for i in range(-n_x, n_x + 1):
            x = s.width_mm / 2 + (i + offset) * g
            if visible(preset, x, y):
                pts.append((x, y))
    return pts


def reference_points_mm(preset: Preset) -> list[tuple[float, float]]:
    """The paper's two references, then 7 of a 3×3 grid over the visible region.

    The grid's rows sit at 15 %, 50 % and 85 % of the visible depth range, its columns at the
    midline and ±60 % of the visible half-width of that row; its top-centre and middle-centre
    points are left out because the paper's references already sample there.
    """
    s, cam = preset.scene.screen, preset.scene.camera
    ref1 = (s.width_mm / 2, s.height_mm / 3)
    ref2 = (s.width_mm / 2 + 101.0 * (s.width_px / 1280.0) * s.mm_per_px_x, 22 * s.height_mm / 30)
    ys = [y for y in np.arange(0.0, s.height_mm, 1.0) if visible(preset, s.width_mm / 2, y)]
    y_lo, y_hi = (min(ys), max(ys)) if ys else (s.height_mm / 2, s.height_mm / 2)
    out = [ref1, ref2]
    for fr in (0.15, 0.5, 0.85):
        y = y_lo + fr * (y_hi - y_lo)
        half = min(s.width_mm / 2 - preset.edge_mm,
                   (cam.cx - preset.margin_px) / cam.fx * cam.screen_depth(y))
        for col in (-0.6, 0.0, 0.6):
            if col == 0.0 and fr < 0.85:
                continue
            out.append((s.width_mm / 2 + col * half, y))
    return out


def _user_finger(u: User, x: float, y: float, rng: np.random.Generator, preset: Preset,
                 hover_mm: float = 0.0) -> Finger:
    tilt = float(rng.uniform(-preset.tilt_deg, preset.tilt_deg))
    lo, hi = preset.elevation_deg
    return Finger(x_mm=x, y_mm=y, radius_mm=u.radius_mm * float(rng.uniform(0.96, 1.04)),
                  tilt_deg=tilt, elevation_deg=float(rng.uniform(lo, hi)), hover_mm=hover_mm,
                  skin=u.skin, nail=u.nail, hand=u.hand, length_mm=u.length_mm,
                  flex_deg=float(rng.uniform(3.0, 12.0)))


def plan_touchset(preset: Preset, seed: int) -> TouchsetPlan:
    """Everything to render, drawn from `seed` alone (frames are then rendered independently)."""
    rng = np.random.default_rng([seed, 7919])
    by_id = {u.id: u for u in preset.users}
    ref_user = by_id.get(preset.reference_user, preset.users[0])
    refs = tuple(ReferencePlan(Finger(x, y, radius_mm=ref_user.radius_mm, skin=ref_user.skin,
                                      nail=ref_user.nail, hand=ref_user.hand,
                                      elevation_deg=10.0, length_mm=ref_user.length_mm))
                 for x, y in reference_points_mm(preset))
    grid = _grid(preset, 0.0)
    extra = _grid(preset, 0.5)
    if not grid:
        raise ConfigError(f"preset {preset.name}: no grid point is visible to the camera")
    frames: list[FramePlan] = []
    for bg in preset.backgrounds:
        for u in preset.users:
            group = {"background": bg, "user": u.id}
            order = [extra[i] for i in rng.permutation(len(extra))]
            points = (grid + order)
            while len(points) < preset.touches_per_group:
                points = points + grid
            for x, y in points[:preset.touches_per_group]:
                frames.append(FramePlan(bg, _user_finger(u, x, y, rng, preset), group))
            for _ in range(preset.hovers_per_group):
                x, y = grid[int(rng.integers(len(grid)))]
                hover = float(rng.uniform(5.0, 20.0))
                frames.append(FramePlan(bg, _user_finger(u, x, y, rng, preset, hover), group))
            for _ in range(preset.empties_per_group):
                frames.append(FramePlan(bg, None, group))
    # The red, green and blue screens calibrate the best tracker's screen model; every
    # background is also a pattern, so a reader knows what the screen showed for a frame.
    patterns: tuple[str, ...] = ("triangle", *CALIBRATION_SCREENS)
    patterns += tuple(bg for bg in preset.backgrounds if bg not in patterns)
    return TouchsetPlan(preset, patterns, refs, tuple(frames))
