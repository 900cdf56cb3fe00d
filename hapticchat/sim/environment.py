"""The static part of the scene, computed once per camera: screen lookup, bezel, desk, room.

Because the webcam does not move within a touchset, every pixel's ray is traced once here: where
it meets the screen plane (a cv2.remap lookup into the displayed image, with mip weights against
the strong foreshortening and an analytic edge coverage), its view angle (LCD loss, Fresnel
weight), and what it and its mirror reflection see of the room (monitor bezel, stand, textured
desk, back wall). The per-frame renderer only remaps the displayed image and adds the finger.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from hapticchat.sim.scene import BGR, SceneSpec

__all__ = ["MIP_LEVELS", "StaticScene", "build_static", "srgb_to_linear"]

MIP_LEVELS = 4
_WALL_Z_MM = -650.0
_STAND_Z_MM = -70.0


def srgb_to_linear(bgr: BGR | np.ndarray) -> np.ndarray:
    x = np.asarray(bgr, dtype=np.float64) / 255.0
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4).astype(np.float32)


@dataclass(frozen=True)
class StaticScene:
    """Per-pixel caches for rows `row0:` of the image (above `row0` nothing is on the monitor)."""

    row0: int
    map_x: tuple[np.ndarray, ...]     # per mip level, float32 (rows, W)
    map_y: tuple[np.ndarray, ...]
    mip_weight: np.ndarray            # (rows, W, MIP_LEVELS) float32
    display_cover: np.ndarray         # (rows, W, 1) float32, 0..1 edge-antialiased
    bezel_cover: np.ndarray           # (rows, W, 1)
    cos_view: np.ndarray              # (rows, W, 1) cos of the angle to the screen normal
    fresnel: np.ndarray               # (rows, W, 1) reflectance of the glossy front
    background: np.ndarray            # (H, W, 3) linear, all but the emission and finger
    hit_mm: np.ndarray                # (rows, W, 2) where each ray meets z = 0 (x, y)
    reflection: np.ndarray            # (rows, W, 3) linear: the room as the glass mirrors it


def _value_noise(shape: tuple[int, int], cells: tuple[int, int], rng: np.random.Generator,
                 ) -> np.ndarray:
    small = rng.random((cells[1], cells[0])).astype(np.float32)
    return cv2.resize(small, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)


def _desk_texture(kind: str, size: int = 1024) -> np.ndarray:
    """A linear-light texture, 1 texel per mm, always the same (fixed seed)."""
    rng = np.random.default_rng(20140101)
    if kind == "wood":
        warp = _value_noise((size, size), (5, 9), rng) * 40.0
        zz = np.arange(size, dtype=np.float32)[:, None] + warp
        grain = 0.5 + 0.5 * np.sin(zz * (2 * np.pi / 9.0))
        fine = _value_noise((size, size), (12, 300), rng)
        t = np.clip(0.62 * grain ** 2 + 0.38 * fine, 0, 1)[..., None]
        light, dark = srgb_to_linear((96, 140, 186)), srgb_to_linear((48, 78, 118))
        tex = dark + (light - dark) * t
    elif kind == "keyboard":
        # A laptop's deck: brushed grey with rows of dark keys (19 mm pitch) from the hinge on.
        base = srgb_to_linear((150, 150, 152))
        brushed = _value_noise((size, size), (8, 500), rng) * 0.2 + 0.9
        tex = base * brushed[..., None]
        keys = np.zeros((size, size), np.uint8)
        c = size // 2
        for row in range(6):
            z0 = c + 18 + row * 19
            for col in range(-7, 8):
                x0 = c + col * 19 - 8 + (row % 2) * 5
                cv2.rectangle(keys, (x0, z0), (x0 + 15, z0 + 15), 255, -1, cv2.LINE_AA)
        k = cv2.GaussianBlur(keys.astype(np.float32) / 255.0, (0, 0), 0.8)[..., None]
        tex = tex * (1 - k) + srgb_to_linear((58, 58, 62)) * k
    else:
        base = srgb_to_linear((150, 150, 152) if kind == "grey" else (210, 214, 216))
        brushed = _value_noise((size, size), (8, 500), rng) * 0.25 + 0.87
        tex = base * brushed[..., None]
    out: np.ndarray = tex.astype(np.float32)
    return out


def _environment(scene: SceneSpec, origin: np.ndarray, dirs: np.ndarray,
                 desk_tex: np.ndarray) -> np.ndarray:
    """Linear colour seen along rays (…, 3) from points `origin` (…, 3) into the room."""
    H, W = scene.screen.height_mm, scene.screen.width_mm
    y_desk = H + scene.bezel_bottom_mm + scene.desk_drop_mm
    amb = scene.ambient
    room = srgb_to_linear(scene.room_bgr)
    out = np.empty(dirs.shape, np.float32)
    out[...] = room * amb * 0.55
    dx, dy, dz = dirs[..., 0], dirs[..., 1], dirs[..., 2]
    ox, oy, oz = origin[..., 0], origin[..., 1], origin[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        # Back wall behind the monitor.
        tw = (_WALL_Z_MM - oz) / dz
        wall = (tw > 0) & (oy + tw * dy < y_desk)
        shade = 0.75 + 0.25 * np.clip((oy + tw * dy) / y_desk, 0, 1)
        out[wall] = (room * amb * 0.8)[None, :] * shade[wall, None]
        # The desk: a horizontal plane below the monitor, textured in (x, z).
        td = (y_desk - oy) / dy
        zd = oz + td * dz
        desk = (td > 0) & (dy > 0) & (zd > _WALL_Z_MM) & ~(wall & (tw < td))
        xd = ox + td * dx
        n = desk_tex.shape[0]
        ix = np.clip((xd - W / 2 + n / 2).astype(np.int32), 0, n - 1)
        iz = np.clip((zd + n / 2).astype(np.int32), 0, n - 1)
        # The monitor shades the desk near its foot from the ceiling light.
        side = np.clip((W / 2 + 80 - np.abs(xd - W / 2)) / 120.0, 0, 1)
        foot = np.exp(-((zd - 40.0) / 120.0) ** 2) * side
        lit = amb * (0.8 - 0.3 * np.clip(np.abs(zd) / 600.0, 0, 1)) * (1 - 0.55 * foot)
        out[desk] = desk_tex[iz[desk], ix[desk]] * lit[desk, None]
        # The stand's neck, behind the screen plane.
        ts = (_STAND_Z_MM - oz) / dz
        ys = oy + ts * dy
        xs = ox + ts * dx
        stand = (ts > 0) & (ys > H) & (ys < y_desk) & (np.abs(xs - W / 2) < scene.stand_width_mm
                                                      / 2) & ((ts < td) | ~desk)
        out[stand] = srgb_to_linear((40, 40, 42)) * amb * (0.7 + 0.3 * np.clip(
            (ys[stand, None] - H) / scene.desk_drop_mm, 0, 1))
    return out


def _coverage(coord: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Antialiased inside-ness of [lo, hi] from a per-pixel coordinate map (its pixel footprint)."""
    gy, gx = np.gradient(coord)
    step = np.maximum(np.hypot(gx, gy), 1e-6)
    out: np.ndarray = np.clip(0.5 + (coord - lo) / step, 0, 1) * np.clip(
        0.5 + (hi - coord) / step, 0, 1)
    return out


def build_static(scene: SceneSpec, rays: np.ndarray) -> StaticScene:
    cam = scene.camera
    s = scene.screen
    origin = np.asarray(cam.position_mm, dtype=np.float64)
    d = rays.astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = np.where(d[..., 2] < -1e-9, -origin[2] / d[..., 2], np.inf)
    hx = origin[0] + t0 * d[..., 0]
    hy = origin[1] + t0 * d[..., 1]
    finite = np.isfinite(t0)
    b, bb = scene.bezel_mm, scene.bezel_bottom_mm
    on_monitor = finite & (hx > -b - 2) & (hx < s.width_mm + b + 2) & (hy > -b - 2) & (
        hy < s.height_mm + bb + 2)
    rows = np.nonzero(on_monitor.any(axis=1))[0]
    row0 = int(rows.min()) if rows.size else cam.height_px - 1
    row0 = max(0, row0 - 1)
    sl = slice(row0, None)
    hx_b = np.where(finite[sl], hx[sl], -1e4)
    hy_b = np.where(finite[sl], hy[sl], -1e4)
    px = hx_b / s.width_mm * s.width_px - 0.5
    py = hy_b / s.height_mm * s.height_px - 0.5
    # Mip level from the screen pixels one camera pixel spans (mostly along y: foreshortening).
    gy_v, _ = np.gradient(py)
    _, gx_u = np.gradient(px)
    foot = np.maximum(np.maximum(np.abs(gy_v), np.abs(gx_u)), 1.0)
    level = np.clip(np.log2(foot), 0, MIP_LEVELS - 1)
    lo = np.floor(level).astype(np.int32)
    frac = (level - lo).astype(np.float32)
    weight = np.zeros((*level.shape, MIP_LEVELS), np.float32)
    for k in range(MIP_LEVELS):
        weight[..., k] += np.where(lo == k, 1 - frac, 0) + np.where(lo + 1 == k, frac, 0)
    maps_x = []
    maps_y = []
    for k in range(MIP_LEVELS):
        scale = 2.0 ** k
        maps_x.append(((px + 0.5) / scale - 0.5).astype(np.float32))
        maps_y.append(((py + 0.5) / scale - 0.5).astype(np.float32))
    display = (_coverage(hx_b, 0, s.width_mm) * _coverage(hy_b, 0, s.height_mm))
    monitor = _coverage(hx_b, -b, s.width_mm + b) * _coverage(hy_b, -b, s.height_mm + bb)
    display = np.where(finite[sl], display, 0)
    monitor = np.where(finite[sl], monitor, 0)
    bezel = np.clip(monitor - display, 0, 1)
    cos_v = np.clip(-d[sl][..., 2], 0.0, 1.0)
    f0 = 0.04
    fres = scene.gloss * (f0 + (1 - f0) * (1 - cos_v) ** 5)

    desk_tex = _desk_texture(scene.desk)
    env = _environment(scene, np.broadcast_to(origin, d.shape), d, desk_tex)
    hit = np.stack([hx_b, hy_b, np.zeros_like(hx_b)], axis=-1)
    refl_dir = d[sl].copy()
    refl_dir[..., 2] *= -1
    refl = _environment(scene, hit, refl_dir, desk_tex)
    refl = cv2.GaussianBlur(refl, (0, 0), 1.2)
    bezel_lin = srgb_to_linear(scene.bezel_bgr) * scene.ambient * 1.3
    background = env.copy()
    band = background[sl]
    mon = monitor[..., None]
    disp = display[..., None]
    fr = fres[..., None]
    bez = bezel[..., None]
    # Bezel: dark plastic, semi-matte (a third of the screen's gloss).
    bezel_col = bezel_lin + 0.35 * fr * refl
    screen_refl = fr * refl
    band[...] = band * (1 - mon) + bez * bezel_col + disp * screen_refl
    return StaticScene(
        row0=row0, map_x=tuple(maps_x), map_y=tuple(maps_y), mip_weight=weight,
        display_cover=disp.astype(np.float32), bezel_cover=bez.astype(np.float32),
        cos_view=cos_v[..., None].astype(np.float32), fresnel=fr.astype(np.float32),
        background=background.astype(np.float32),
        hit_mm=np.stack([hx_b, hy_b], axis=-1).astype(np.float32),
        reflection=refl.astype(np.float32),
    )
