"""The finger and hand as analytic primitives, and their exact ray intersection.

A `Finger` becomes capsules (three phalanges of the index finger, the folded middle, ring and
little fingers, the thumb, or a stylus barrel) and an ellipsoid (the palm). `raycast` intersects
a bundle of rays from one origin (the camera centre) with all of them at once, vectorised, and
returns the nearest hit's distance, normal and material per ray. Mirroring the primitives through
z = 0 gives the finger's reflection in the glossy screen with the same code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hapticchat.sim.scene import Finger

__all__ = ["MAT_NAIL", "MAT_SKIN", "MAT_STYLUS", "Box", "Capsule", "Ellipsoid", "HandModel",
           "Hit", "build_hand", "primitive_bounds", "raycast"]

MAT_SKIN, MAT_NAIL, MAT_STYLUS = 1, 2, 3


@dataclass(frozen=True)
class Capsule:
    a: np.ndarray
    b: np.ndarray
    radius_mm: float
    material: int = MAT_SKIN


@dataclass(frozen=True)
class Ellipsoid:
    centre: np.ndarray
    axes: np.ndarray  # rows: unit axes
    radii_mm: np.ndarray
    material: int = MAT_SKIN


@dataclass(frozen=True)
class HandModel:
    """The primitives plus the frame the nail and creases are defined in."""

    capsules: tuple[Capsule, ...]
    ellipsoids: tuple[Ellipsoid, ...]
    tip_centre: np.ndarray
    tip_axis: np.ndarray  # unit, tip → knuckle along the distal phalanx
    dorsal: np.ndarray    # unit, toward the nail
    joints: tuple[np.ndarray, ...]
    radius_mm: float
    nail: bool

    def mirrored(self) -> HandModel:
        """The reflection through the screen plane z = 0."""
        m = np.array([1.0, 1.0, -1.0])

        def cap(c: Capsule) -> Capsule:
            return Capsule(c.a * m, c.b * m, c.radius_mm, c.material)

        def ell(e: Ellipsoid) -> Ellipsoid:
            return Ellipsoid(e.centre * m, e.axes * m, e.radii_mm, e.material)

        return HandModel(tuple(cap(c) for c in self.capsules),
                         tuple(ell(e) for e in self.ellipsoids), self.tip_centre * m,
                         self.tip_axis * m, self.dorsal * m, tuple(j * m for j in self.joints),
                         self.radius_mm, self.nail)

    @property
    def primitives(self) -> tuple[Capsule | Ellipsoid, ...]:
        return (*self.capsules, *self.ellipsoids)

    def bounds(self) -> np.ndarray:
        """Corner points (N, 3) of boxes that enclose every primitive (for screen-space culling)."""
        return np.concatenate([primitive_bounds(p) for p in self.primitives])


_CUBE = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)


def _unit(v: np.ndarray) -> np.ndarray:
    unit: np.ndarray = v / float(np.linalg.norm(v))
    return unit


def _turn(v: np.ndarray, axis: np.ndarray, deg: float) -> np.ndarray:
    a = math.radians(deg)
    turned: np.ndarray = v * math.cos(a) + np.cross(axis, v) * math.sin(a) + \
        axis * float(axis @ v) * (1 - math.cos(a))
    return turned


def build_hand(f: Finger) -> HandModel:
    """The primitives of `f`: pointing index finger (or stylus) and the hand behind it."""
    r = f.radius_mm
    tilt, elev = math.radians(f.tilt_deg), math.radians(f.elevation_deg)
    axis = _unit(np.array([math.sin(tilt) * math.cos(elev), math.sin(elev),
                           math.cos(tilt) * math.cos(elev)]))
    up = np.array([0.0, -1.0, 0.0])
    dorsal = _unit(up - float(up @ axis) * axis)
    lateral = np.cross(axis, dorsal)  # right hand: toward the little finger
    side = 1.0 if f.hand == "right" else -1.0
    # Right hand, palm down, pointing at the screen: the thumb is on the user's left (-x), the
    # folded fingers on the right; `lateral` is rotated with the finger so the hand leans with it.
    lat = lateral * side * (1.0 if lateral[0] >= 0 else -1.0)
    tip = np.array([f.x_mm, f.y_mm, r + max(f.hover_mm, 0.0)])
    capsules: list[Capsule] = []
    ellipsoids: list[Ellipsoid] = []
    joints: list[np.ndarray] = []
    scale = f.length_mm / 88.0
    if f.stylus is not None:
        s = f.stylus
        tip = np.array([f.x_mm, f.y_mm, s.radius_mm + max(f.hover_mm, 0.0)])
        end = tip + axis * s.length_mm
        capsules.append(Capsule(tip, end, s.radius_mm, MAT_STYLUS))
        grip = tip + axis * 45.0 * scale
        # Thumb and index pinch the barrel; the fist sits behind and below.
        capsules.append(Capsule(grip + dorsal * (s.radius_mm + 6), grip + axis * 35 + dorsal * 14
                                + lat * 8, 7.5 * r / 8.0))
        capsules.append(Capsule(grip - lat * (s.radius_mm + 6), grip + axis * 30 - lat * 18,
                                8.5 * r / 8.0))
        palm_c = grip + axis * 60 * scale - dorsal * 10 + lat * 12
        ellipsoids.append(Ellipsoid(palm_c, np.stack([axis, lat, dorsal]),
                                    np.array([45.0, 40.0, 20.0]) * scale))
        return HandModel(tuple(capsules), tuple(ellipsoids), tip, axis, dorsal, (), s.radius_mm,
                         nail=False)

    lengths = np.array([24.0, 26.0, 40.0]) * scale
    radii = (r, r * 1.06, r * 1.13)
    # Walk from the tip toward the knuckle, bending toward the dorsal side joint by joint so
    # the finger arches (flexed) instead of staying a straight rod.
    direction = axis
    p = tip
    seg_dirs = []
    for i, (length, rad) in enumerate(zip(lengths, radii, strict=True)):
        q = p + direction * length
        capsules.append(Capsule(p, q, rad))
        seg_dirs.append(direction)
        if i < 2:
            joints.append(q)
        p = q
        direction = _unit(_turn(direction, lat, -f.flex_deg))
    knuckle = p
    palm_axis = direction
    palm_dorsal = _unit(dorsal - float(dorsal @ palm_axis) * palm_axis)
    palm_lat = np.cross(palm_axis, palm_dorsal) * (1.0 if float(np.cross(palm_axis, palm_dorsal)
                                                                 @ lat) >= 0 else -1.0)
    palm_c = knuckle + palm_axis * 42 * scale + palm_lat * 30 * scale - palm_dorsal * 6
    ellipsoids.append(Ellipsoid(palm_c, np.stack([palm_axis, palm_lat, palm_dorsal]),
                                np.array([48.0, 42.0, 16.0]) * scale))
    # Middle, ring and little fingers curled under the palm: the proximal phalanges drop
    # almost straight down from the knuckles, the middle ones fold back under the palm.
    for k, (off, fr) in enumerate(((19.0, 1.08), (36.0, 1.04), (51.0, 0.92))):
        base = knuckle + palm_lat * off * scale + palm_axis * (4.0 + 3 * k) - palm_dorsal * 3
        mid = base - palm_axis * 6 * scale - palm_dorsal * 22 * scale
        end = mid + palm_axis * 20 * scale - palm_dorsal * 6 * scale
        capsules.append(Capsule(base, mid, r * fr * 1.12))
        capsules.append(Capsule(mid, end, r * fr))
    # The thumb tucks under the index finger's base, on its own side.
    t0 = knuckle + palm_axis * 42 * scale - palm_lat * 10 * scale - palm_dorsal * 12 * scale
    t1 = knuckle + palm_axis * 6 * scale - palm_lat * 2 * scale - palm_dorsal * 20 * scale
    capsules.append(Capsule(t0, t1, r * 1.15))
    # The wrist and forearm run on toward the user, out of the top of the image.
    w0 = palm_c + palm_axis * 30 * scale - palm_dorsal * 2
    capsules.append(Capsule(w0, w0 + palm_axis * 220 + palm_dorsal * -20, 26.0 * scale))
    return HandModel(tuple(capsules), tuple(ellipsoids), tip, axis, dorsal, tuple(joints), r,
                     nail=True)


@dataclass(frozen=True)
class Hit:
    """Per-ray nearest intersection: distance (inf = miss), unit normal and material (0 = none)."""

    t: np.ndarray
    normal: np.ndarray
    material: np.ndarray


def _capsule_t(ro: np.ndarray, rd: np.ndarray, c: Capsule) -> np.ndarray:
    # Closed-form ray/capsule intersection (cylinder body, then the nearer cap sphere).
    ba = c.b - c.a
    oa = ro - c.a
    baba = float(ba @ ba)
    baoa = float(ba @ oa)
    oaoa = float(oa @ oa)
    r2 = c.radius_mm ** 2
    bard = rd @ ba
    rdoa = rd @ oa
    qa = baba - bard * bard
    qb = baba * rdoa - baoa * bard
    qc = baba * oaoa - baoa * baoa - r2 * baba
    h = qb * qb - qa * qc
    t = np.full(rd.shape[0], np.inf, dtype=np.float64)
    ok = (h >= 0) & (qa > 1e-12)
    with np.errstate(invalid="ignore", divide="ignore"):
        tb = (-qb - np.sqrt(np.where(ok, h, 0.0))) / np.where(ok, qa, 1.0)
        y = baoa + tb * bard
    body = ok & (y > 0) & (y < baba) & (tb > 0)
    t[body] = tb[body]
    for centre in (c.a, c.b):
        oc = ro - centre
        b = rd @ oc
        cc = float(oc @ oc) - r2
        hh = b * b - cc
        hit = hh >= 0
        ts = -b - np.sqrt(np.where(hit, hh, 0.0))
        better = hit & (ts > 0) & (ts < t)
        t[better] = ts[better]
    return t


def _ellipsoid_t(ro: np.ndarray, rd: np.ndarray, e: Ellipsoid) -> np.ndarray:
    o = (e.axes @ (ro - e.centre)) / e.radii_mm
    d = (rd @ e.axes.T) / e.radii_mm
    a = np.einsum("ij,ij->i", d, d)
    b = d @ o
    c = float(o @ o) - 1.0
    h = b * b - a * c
    t = np.full(rd.shape[0], np.inf)
    hit = h >= 0
    ts = (-b - np.sqrt(np.where(hit, h, 0.0))) / a
    ok = hit & (ts > 0)
    t[ok] = ts[ok]
    return t


def primitive_bounds(prim: Capsule | Ellipsoid) -> np.ndarray:
    """Corner points (N, 3) of a box enclosing one primitive."""
    if isinstance(prim, Capsule):
        return np.concatenate([p[None, :] + prim.radius_mm * _CUBE for p in (prim.a, prim.b)])
    corners: np.ndarray = prim.centre[None, :] + float(prim.radii_mm.max()) * _CUBE
    return corners


Box = tuple[int, int, int, int]  # u0, v0, u1, v1 inside the ray grid


def raycast(model: HandModel, origin_mm: np.ndarray, rays: np.ndarray,
            boxes: list[Box | None] | None = None) -> Hit:
    """Nearest intersection of a ray grid (h, w, 3, unit) from `origin_mm` with the primitives.

    `boxes[k]`, when given, is the part of the grid primitive k can cover (None: nowhere); rays
    outside it are not tested against it. Results are flattened to h·w rays.
    """
    h, w = rays.shape[:2]
    n = h * w
    prims: list[Capsule | Ellipsoid] = [*model.capsules, *model.ellipsoids]
    if boxes is None:
        boxes = [(0, 0, w, h)] * len(prims)
    best = np.full((h, w), np.inf)
    which = np.full((h, w), -1, dtype=np.int32)
    for k, (prim, box) in enumerate(zip(prims, boxes, strict=True)):
        if box is None:
            continue
        u0, v0, u1, v1 = box
        rd = rays[v0:v1, u0:u1].reshape(-1, 3).astype(np.float64)
        t = _capsule_t(origin_mm, rd, prim) if isinstance(prim, Capsule) else _ellipsoid_t(
            origin_mm, rd, prim)
        t = t.reshape(v1 - v0, u1 - u0)
        sub_best = best[v0:v1, u0:u1]
        closer = t < sub_best
        sub_best[closer] = t[closer]
        which[v0:v1, u0:u1][closer] = k
    best_f = best.reshape(n)
    which_f = which.reshape(n)
    normal = np.zeros((n, 3))
    material = np.zeros(n, dtype=np.int32)
    hits = np.nonzero(which_f >= 0)[0]
    rd_hit = rays.reshape(n, 3)[hits].astype(np.float64)
    p_hit = origin_mm + rd_hit * best_f[hits, None]
    w_hit = which_f[hits]
    for k, prim in enumerate(prims):
        local_sel = np.nonzero(w_hit == k)[0]
        if local_sel.size == 0:
            continue
        p = p_hit[local_sel]
        if isinstance(prim, Capsule):
            ba = prim.b - prim.a
            s = np.clip(((p - prim.a) @ ba) / float(ba @ ba), 0.0, 1.0)
            nrm = p - (prim.a + s[:, None] * ba)
        else:
            local = ((p - prim.centre) @ prim.axes.T) / prim.radii_mm
            nrm = (local / prim.radii_mm) @ prim.axes
        normal[hits[local_sel]] = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True),
                                                   1e-9)
        material[hits[local_sel]] = prim.material
    if model.nail and hits.size:
        # The nail: an oval on the back of the distal phalanx, from just behind the tip's front
        # to two thirds of the phalanx, about 70 % of the finger's width.
        rel = p_hit - model.tip_centre
        r = model.radius_mm
        along = (rel @ model.tip_axis) / r
        up = (rel @ model.dorsal) / r
        side = (rel @ np.cross(model.tip_axis, model.dorsal)) / r
        oval = ((along - 0.6) / 0.95) ** 2 + (side / 0.68) ** 2
        nail = (w_hit == 0) & (up > 0.2) & (oval < 1.0)
        material[hits[nail]] = MAT_NAIL
    return Hit(best_f, normal, material)
