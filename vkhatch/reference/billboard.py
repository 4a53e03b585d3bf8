"""Float64 twin of the billboard-normals pass (glsl/billboard_normals.comp).

Per texel of the drawing, an orthographic ray along -z (from the viewer) meets the shape's
primitives analytically; the nearest hit (largest z) wins. Each primitive is convex, so the
ray crosses its boundary at most twice; every crossing of a boundary piece (a quadric's root
that lies on the piece, a face or cap inside its rim) is a candidate, and the largest is the
hit the viewer sees, with that piece's outward normal. Texels no primitive hits get the
billboard's own normal (0, 0, 1) and depth 0 (the stated fallback). Frame and units: see
vkhatch/model/billboard.py (origin at the drawing's centre, y up, units of the drawing's height).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vkhatch.model.billboard import PRIMITIVE_KINDS, Primitive

PARALLEL = 1e-12  # |quadratic coefficient| below this: the ray runs along the quadric's axis


@dataclass(frozen=True)
class PrimitiveNormals:
    normals: np.ndarray  # (H, W, 4) float64: unit normal in the drawing's frame, depth in w
    hit: np.ndarray  # (H, W) int: index of the primitive seen, -1 where none is


def texel_centres(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) x and y of every texel centre in the drawing's frame (row 0 at the top)."""
    cols = (np.arange(width) + 0.5 - width / 2.0) / height
    rows = (height / 2.0 - (np.arange(height) + 0.5)) / height
    x, y = np.meshgrid(cols, rows)
    return x, y


def primitive_frame(p: Primitive) -> tuple[np.ndarray, np.ndarray]:
    """(3, 3) rotation local -> drawing and the centre: local q = R^T (point - centre)."""
    return p.rotation_matrix, np.asarray(p.position, np.float64)


class _Best:
    """The largest candidate crossing so far, with its local normal."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.s = np.full(shape, -np.inf)
        self.n = np.zeros(shape + (3,))

    def offer(self, s: np.ndarray, valid: np.ndarray, normal: np.ndarray) -> None:
        better = valid & (s > self.s)
        self.s = np.where(better, s, self.s)
        self.n = np.where(better[..., None], normal, self.n)


def _roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roots of a s^2 + 2 b s + c = 0 (a linear equation where |a| < PARALLEL): (s1, s2, valid)."""
    with np.errstate(all="ignore"):
        disc = b * b - a * c
        linear = np.abs(a) < PARALLEL
        root = np.sqrt(np.maximum(disc, 0.0))
        s1 = np.where(linear, -c / (2.0 * b), (-b - root) / np.where(linear, 1.0, a))
        s2 = np.where(linear, s1, (-b + root) / np.where(linear, 1.0, a))
        valid = np.where(linear, np.abs(b) > PARALLEL, disc >= 0.0)
    return s1, s2, valid


def _stack(x, y, z) -> np.ndarray:
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def _ellipsoid(best: _Best, o: np.ndarray, d: np.ndarray, e: np.ndarray, centre=(0.0, 0.0, 0.0), keep=None) -> None:
    """An ellipsoid of semi-axes e about `centre`; only crossings where keep(q) holds, if given."""
    u0 = (o - np.asarray(centre)) / e
    u1 = d / e
    a = np.sum(u1 * u1, axis=-1)
    b = np.sum(u0 * u1, axis=-1)
    c = np.sum(u0 * u0, axis=-1) - 1.0
    s1, s2, valid = _roots(a, b, c)
    for s in (s1, s2):
        q = o + s[..., None] * d
        ok = valid if keep is None else valid & keep(q)
        best.offer(s, ok, (q - np.asarray(centre)) / (e * e))


def _side(best: _Best, o, d, radius, y_min, y_max) -> None:
    """The side of a cylinder about the local y axis, between y_min and y_max."""
    a = d[..., 0] ** 2 + d[..., 2] ** 2
    b = o[..., 0] * d[..., 0] + o[..., 2] * d[..., 2]
    c = o[..., 0] ** 2 + o[..., 2] ** 2 - radius * radius
    s1, s2, valid = _roots(a, b, c)
    valid &= a >= PARALLEL
    for s in (s1, s2):
        q = o + s[..., None] * d
        inside = valid & (q[..., 1] >= y_min) & (q[..., 1] <= y_max)
        best.offer(s, inside, _stack(q[..., 0], 0.0, q[..., 2]))


def _plane(best: _Best, o, d, axis: int, value: float, sign: float, rim) -> None:
    """A face at local coordinate[axis] = value with outward normal sign * axis, where rim(q) holds."""
    with np.errstate(all="ignore"):
        s = (value - o[..., axis]) / d[..., axis]
    valid = np.abs(d[..., axis]) >= PARALLEL
    q = o + np.where(valid, s, 0.0)[..., None] * d
    normal = np.zeros(q.shape)
    normal[..., axis] = sign
    best.offer(s, valid & rim(q), normal)


def _box(best: _Best, o, d, e) -> None:
    for axis in range(3):
        others = [k for k in range(3) if k != axis]

        def rim(q, others=others):
            return (np.abs(q[..., others[0]]) <= e[others[0]]) & (np.abs(q[..., others[1]]) <= e[others[1]])

        for sign in (-1.0, 1.0):
            _plane(best, o, d, axis, sign * e[axis], sign, rim)


def _disc_rim(radius: float):
    return lambda q: q[..., 0] ** 2 + q[..., 2] ** 2 <= radius * radius


def _cylinder(best: _Best, o, d, e) -> None:
    radius, half = e[0], e[1]
    _side(best, o, d, radius, -half, half)
    for sign in (-1.0, 1.0):
        _plane(best, o, d, 1, sign * half, sign, _disc_rim(radius))


def _capsule(best: _Best, o, d, e) -> None:
    radius, half = e[0], e[1]
    _side(best, o, d, radius, -half, half)
    r3 = np.array([radius, radius, radius])
    for sign in (-1.0, 1.0):  # the half of each end sphere beyond the segment

        def on_cap(q, sign=sign):
            return sign * q[..., 1] >= half

        _ellipsoid(best, o, d, r3, (0.0, sign * half, 0.0), on_cap)


def _cone(best: _Best, o, d, e) -> None:
    radius, height = e[0], e[1]
    k2 = (radius / height) ** 2
    apex = height / 2.0
    big_y0 = apex - o[..., 1]  # Y = apex - y, from 0 at the apex to height at the base
    a = d[..., 0] ** 2 + d[..., 2] ** 2 - k2 * d[..., 1] ** 2
    b = o[..., 0] * d[..., 0] + o[..., 2] * d[..., 2] + k2 * big_y0 * d[..., 1]
    c = o[..., 0] ** 2 + o[..., 2] ** 2 - k2 * big_y0 * big_y0
    s1, s2, valid = _roots(a, b, c)
    for s in (s1, s2):
        q = o + s[..., None] * d
        big_y = apex - q[..., 1]
        on_side = valid & (big_y >= 0.0) & (big_y <= height)
        best.offer(s, on_side, _stack(q[..., 0], k2 * big_y, q[..., 2]))
    _plane(best, o, d, 1, -apex, -1.0, _disc_rim(radius))


SHAPES = {"ellipsoid": _ellipsoid, "box": _box, "cylinder": _cylinder, "capsule": _capsule, "cone": _cone}
assert set(SHAPES) | {"sphere"} == set(PRIMITIVE_KINDS)


def evaluate(primitives: Sequence[Primitive], x: np.ndarray, y: np.ndarray) -> PrimitiveNormals:
    """Normals and depth where rays along -z through (x, y) (drawing frame) meet the shape."""
    shape = np.shape(x)
    origin = _stack(x, y, 0.0)
    depth = np.full(shape, -np.inf)
    normal = np.zeros(shape + (3,))
    hit = np.full(shape, -1)
    for index, p in enumerate(primitives):
        rotation, centre = primitive_frame(p)
        o = (origin - centre) @ rotation  # rows: R^T (point - centre)
        d = np.broadcast_to(rotation.T @ np.array([0.0, 0.0, 1.0]), o.shape)
        best = _Best(shape)
        e = np.asarray(p.extent, np.float64)
        SHAPES["ellipsoid" if p.kind == "sphere" else p.kind](best, o, d, e)
        nearer = best.s > depth
        depth = np.where(nearer, best.s, depth)
        world = best.n @ rotation.T  # R n
        normal = np.where(nearer[..., None], world, normal)
        hit = np.where(nearer, index, hit)
    covered = hit >= 0
    with np.errstate(all="ignore"):
        unit = normal / np.linalg.norm(normal, axis=-1, keepdims=True)
    unit = np.where(covered[..., None], unit, (0.0, 0.0, 1.0))
    depth = np.where(covered, depth, 0.0)
    return PrimitiveNormals(np.concatenate([unit, depth[..., None]], axis=-1), hit)


def primitive_normals(primitives: Sequence[Primitive], width: int, height: int) -> PrimitiveNormals:
    """The twin of the pass: the normal map of a width x height drawing."""
    x, y = texel_centres(width, height)
    return evaluate(primitives, x, y)


def unstable_texels(
    primitives: Sequence[Primitive], width: int, height: int, angle_deg: float, step: float = 1e-5
) -> np.ndarray:
    """(H, W) bool: texels within `step` (drawing units) of a decision: moving the ray by
    `step` in x or y changes the primitive seen, or its normal by more than `angle_deg`
    (silhouettes, where float32 and float64 may decide a grazing root differently; a texel
    centre in float32 is off by about 1e-7, so the step leaves a factor of 100)."""
    x, y = texel_centres(width, height)
    centre = evaluate(primitives, x, y)
    cos_limit = np.cos(np.radians(angle_deg))
    unstable = np.zeros((height, width), bool)
    for dx, dy in ((step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)):
        moved = evaluate(primitives, x + dx, y + dy)
        cos = np.sum(moved.normals[..., :3] * centre.normals[..., :3], axis=-1)
        unstable |= (moved.hit != centre.hit) | (cos < cos_limit)
    return unstable


def facing_gbuffer(
    drawing: np.ndarray,
    normals: np.ndarray,
    size: tuple[int, int],
    fill: float = 0.9,
    uv_per_height: float = 4.0,
    distance: float = 4.0,
    world_height: float = 1.0,
) -> dict[str, np.ndarray]:
    """The G-buffer of a billboard facing the camera, centred in the view and `fill` of its
    height tall (the view's frame: x right, y up, z toward the viewer, as the drawing's):
    normal = the normal map's (w = coverage), uv = drawing coordinates x uv_per_height,
    depth = distance less the depth above the plane (world units), base_color = the
    drawing. Texels are taken nearest. A float64 stand-in for the raster pass's billboard."""
    width, height = size
    rows, cols = drawing.shape[:2]
    scale = fill * height  # pixels per drawing unit
    px = (np.arange(width) + 0.5 - width / 2.0) / scale
    py = (height / 2.0 - (np.arange(height) + 0.5)) / scale
    x, y = np.meshgrid(px, py)
    col = np.floor((x + cols / rows / 2.0) * rows).astype(int)
    row = np.floor((0.5 - y) * rows).astype(int)
    inside = (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
    col, row = np.clip(col, 0, cols - 1), np.clip(row, 0, rows - 1)
    covered = inside & (drawing[row, col, 3] >= 0.5)
    n = normals[row, col]
    normal = np.zeros((height, width, 4), np.float32)
    normal[covered, :3] = n[covered, :3]
    normal[covered, 3] = 1.0
    uv = np.stack([x, y], axis=-1) * uv_per_height
    deriv = np.zeros((height, width, 4))
    deriv[..., 0], deriv[..., 3] = uv_per_height / scale, -uv_per_height / scale
    depth = np.where(covered, distance - n[..., 3] * world_height, 0.0)[..., None]
    base = np.ones((height, width, 4))
    base[covered, :3] = drawing[row, col, :3][covered]
    return {
        "normal": normal,
        "uv": uv.astype(np.float32),
        "uv_deriv": deriv.astype(np.float32),
        "depth": depth.astype(np.float32),
        "base_color": np.round(base * 255).astype(np.uint8),
    }
