"""Twin of glsl/outline.comp: silhouette and crease lines over a picture, in float64."""

from __future__ import annotations

import math

import numpy as np

from vkhatch.model.effects import DEPTH_JUMP, LIT_THINNING, NOISE_PER_REPEAT, line_width, reach
from vkhatch.model.light import Lighting
from vkhatch.reference.lighting import light_surface, view_position

DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1))
NO_EDGE = 1e9
MASK32 = np.uint64(0xFFFFFFFF)


def lattice_value(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    """The shader's lattice_hash(p) & 0xffff / 65535, in uint32 arithmetic."""
    x = np.asarray(ix, np.int64).astype(np.uint64) & MASK32
    y = np.asarray(iy, np.int64).astype(np.uint64) & MASK32
    h = ((x * np.uint64(0x8DA6B343)) & MASK32) ^ ((y * np.uint64(0xD8163841)) & MASK32)
    h ^= h >> np.uint64(13)
    h = (h * np.uint64(0x85EBCA6B)) & MASK32
    h ^= h >> np.uint64(16)
    return (h & np.uint64(0xFFFF)).astype(np.float64) / 65535.0


def value_noise(p: np.ndarray) -> np.ndarray:
    """Twin of glsl/include/value_noise.glsl at points p (N, 2)."""
    cell = np.floor(p)
    f = p - cell
    f = f * f * (3.0 - 2.0 * f)
    i = cell.astype(np.int64)
    a = lattice_value(i[:, 0], i[:, 1])
    b = lattice_value(i[:, 0] + 1, i[:, 1])
    c = lattice_value(i[:, 0], i[:, 1] + 1)
    d = lattice_value(i[:, 0] + 1, i[:, 1] + 1)
    top = a + (b - a) * f[:, 0]
    bottom = c + (d - c) * f[:, 0]
    return top + (bottom - top) * f[:, 1]


def edge_distances(gbuffer: dict[str, np.ndarray], cos_crease: float, steps: int, object_borders: bool = False):
    """Per pixel: distance to the nearest silhouette and crease (NO_EDGE where none within
    `steps`), and the smallest margin of any comparison made (relative for depths). With
    `object_borders` (a scene's grouped pass) the border with another object (the
    "object_id" channel) is a silhouette on the nearer object's side."""
    with np.errstate(invalid="ignore", over="ignore"):  # inf / NaN G-buffers compare false, as in GLSL
        return _edge_distances(gbuffer, cos_crease, steps, object_borders)


def _edge_distances(gbuffer: dict[str, np.ndarray], cos_crease: float, steps: int, object_borders: bool):
    normal = gbuffer["normal"].astype(np.float64)
    depth = gbuffer["depth"][..., 0].astype(np.float64)
    height, width = depth.shape
    covered = normal[..., 3] > 0.5
    silhouette = np.full((height, width), NO_EDGE)
    crease = np.full((height, width), NO_EDGE)
    margin = np.full((height, width), np.inf)
    ys, xs = np.mgrid[0:height, 0:width]
    safe_depth = np.where(depth > 0, depth, 1.0)
    ids = gbuffer["object_id"][..., 0] if object_borders else np.zeros((height, width), np.float32)
    for j, (dx, dy) in enumerate(DIRECTIONS):
        step_length = 1.0 if j < 4 else math.sqrt(2.0)
        active = covered.copy()
        n_prev, d_prev = normal[..., :3].copy(), depth.copy()  # edges lie between consecutive pixels
        for k in range(1, steps + 1):
            qx, qy = xs + dx * k, ys + dy * k
            inside = (qx >= 0) & (qx < width) & (qy >= 0) & (qy < height)
            active &= inside
            if not active.any():
                break
            cx, cy = np.clip(qx, 0, width - 1), np.clip(qy, 0, height - 1)
            nq, dq = normal[cy, cx], depth[cy, cx]
            distance = (k - 0.5) * step_length
            far = dq > d_prev * (1.0 + DEPTH_JUMP)
            jump_margin = np.abs(dq - d_prev * (1.0 + DEPTH_JUMP)) / safe_depth
            background = nq[..., 3] <= 0.5
            margin = np.where(active & ~background, np.minimum(margin, jump_margin), margin)
            hit = active & (background | far)
            silhouette = np.where(hit, np.minimum(silhouette, distance), silhouette)
            active &= ~hit
            near = dq * (1.0 + DEPTH_JUMP) < d_prev
            margin = np.where(active, np.minimum(margin, np.abs(dq * (1.0 + DEPTH_JUMP) - d_prev) / safe_depth), margin)
            active &= ~near
            other = active & (ids[cy, cx] != ids)
            nearer = dq >= d_prev
            margin = np.where(other, np.minimum(margin, np.abs(dq - d_prev) / safe_depth), margin)
            silhouette = np.where(other & nearer, np.minimum(silhouette, distance), silhouette)
            active &= ~other
            dot = np.sum(n_prev * nq[..., :3], axis=-1)
            margin = np.where(active, np.minimum(margin, np.abs(dot - cos_crease)), margin)
            turned = active & (dot < cos_crease)
            crease = np.where(turned, np.minimum(crease, distance), crease)
            active &= ~turned
            n_prev = np.where(active[..., None], nq[..., :3], n_prev)
            d_prev = np.where(active, dq, d_prev)
    return covered, silhouette, crease, margin


def outline(
    gbuffer: dict[str, np.ndarray],
    picture: np.ndarray,
    style,
    lighting: Lighting,
    return_margin: bool = False,
    object_borders: bool = False,
):
    """The picture (float64 RGB in [0, 1], what the passes before wrote) with the style's
    outlines drawn over it; with `return_margin`, also the smallest distance of any edge
    decision from flipping, per pixel (inf where no decision was made)."""
    height, width = picture.shape[:2]
    w = line_width(style, height)
    cos_crease = math.cos(math.radians(style.lines.crease_angle))
    steps = reach(w, style.lines.wobble)
    covered, silhouette, crease, margin = edge_distances(gbuffer, cos_crease, steps, object_borders)
    lined = covered & ((silhouette < NO_EDGE) | (crease < NO_EDGE))
    rows, cols = np.nonzero(lined)
    out = np.asarray(picture, dtype=np.float64).copy()
    if len(rows):
        normal = gbuffer["normal"][rows, cols].astype(np.float64)
        depth = gbuffer["depth"][rows, cols, 0].astype(np.float64)
        pixels = np.stack([cols, rows], axis=1).astype(np.float64)
        positions = view_position(pixels, (width, height), depth, lighting.view_tan)
        intensity, _ = light_surface(normal[:, :3], positions, style.ambient, lighting)
        line = w * (1.0 - LIT_THINNING * intensity)
        shift = np.zeros(len(rows))
        if style.lines.wobble > 0.0:
            uv = gbuffer["uv"][rows, cols, :2].astype(np.float64) * (NOISE_PER_REPEAT * style.uv_scale)
            line = line * (1.0 + style.lines.wobble * (2.0 * value_noise(uv) - 1.0))
            shift = 0.5 * style.lines.wobble * w * (2.0 * value_noise(uv + np.array([17.25, 5.5])) - 1.0)
        coverage = np.maximum(
            np.clip(line - (silhouette[rows, cols] - shift) + 0.5, 0.0, 1.0),
            np.clip(0.5 * line - (crease[rows, cols] - shift) + 0.5, 0.0, 1.0),
        )
        if style.colours.surface == "base":
            surface = gbuffer["base_color"][rows, cols, :3].astype(np.float64) / 255.0
        else:
            surface = np.broadcast_to(np.asarray(style.colours.paper, np.float64), (len(rows), 3))
        ink = (
            style.colours.dark_shade * surface
            if style.colours.stroke_colors == "shades"
            else np.broadcast_to(style.colours.ink, (len(rows), 3))
        )
        out[rows, cols] = out[rows, cols] + (ink - out[rows, cols]) * coverage[:, None]
    if not return_margin:
        return out
    return out, margin
