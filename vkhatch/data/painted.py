"""A colourful texture of our own, and objects that wear it: the project's stand-in for the
seed's textured butterfly (Figure 8). Everything is computed here; nothing is downloaded.

`painted_texture()` is a tiling, butterfly-wing-like pattern: wavy rainbow bands with
eye spots (a dark rim, a yellow ring, a violet centre with a white highlight). Rows are
stored as the raster pass reads them: row 0 at v = 0.
"""

from __future__ import annotations

import math

import numpy as np

from vkhatch.lazy import lazy_module

trimesh = lazy_module("trimesh")

TAU = 2.0 * math.pi


# A periodic palette: deep blue, teal, green-gold, orange, crimson, violet (and back).
PALETTE = np.array(
    [(0.10, 0.16, 0.50), (0.05, 0.52, 0.62), (0.45, 0.68, 0.30), (0.96, 0.62, 0.16), (0.80, 0.18, 0.20),
     (0.42, 0.16, 0.55)]
)  # fmt: skip


def _palette(t: np.ndarray) -> np.ndarray:
    """Colours along the closed palette at t in [0, 1), smoothly interpolated."""
    x = np.mod(t, 1.0) * len(PALETTE)
    i = np.floor(x).astype(int) % len(PALETTE)
    f = x - np.floor(x)
    f = f * f * (3.0 - 2.0 * f)
    return PALETTE[i] * (1.0 - f[..., None]) + PALETTE[(i + 1) % len(PALETTE)] * f[..., None]


def painted_texture(size: int = 512) -> np.ndarray:
    """(size, size, 4) uint8 RGBA, tiling in u and v."""
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float64)
    u, v = (xs + 0.5) / size, (ys + 0.5) / size
    # Wavy bands through the palette, lighter and darker in a slower wave across them.
    t = v + 0.12 * np.sin(TAU * u) + 0.04 * np.sin(TAU * (3 * u + 2 * v))
    rgb = _palette(t) * (0.8 + 0.25 * np.cos(TAU * (u - v)))[..., None]
    rgb = np.clip(rgb, 0.0, 1.0)
    # Eye spots on a periodic lattice: two large, two small.
    for cu, cv, radius in ((0.25, 0.25, 0.17), (0.75, 0.75, 0.17), (0.75, 0.27, 0.09), (0.25, 0.73, 0.09)):
        du = np.mod(u - cu + 0.5, 1.0) - 0.5
        dv = np.mod(v - cv + 0.5, 1.0) - 0.5
        d = np.hypot(du, dv) / radius
        rings = [
            (d < 1.0, (0.08, 0.05, 0.07)),  # the dark rim
            (d < 0.82, (0.98, 0.78, 0.12)),  # yellow
            (d < 0.55, (0.36, 0.16, 0.62)),  # violet
            (np.hypot(du + 0.25 * radius, dv - 0.25 * radius) / radius < 0.16, (0.97, 0.97, 1.0)),  # highlight
        ]
        for mask, colour in rings:
            rgb[mask] = colour
    rgba = np.concatenate([np.round(rgb * 255), np.full((size, size, 1), 255)], axis=-1)
    return np.ascontiguousarray(rgba.astype(np.uint8))


def uv_sphere(segments: int = 96, rings: int = 48, radius: float = 1.0, repeats: tuple[int, int] = (2, 1)):
    """A sphere with longitude/latitude UVs (u around `repeats[0]` times, v pole to pole
    `repeats[1]` times); the seam's vertices are duplicated. Returns a trimesh mesh."""
    lon = np.linspace(0.0, TAU, segments + 1)
    lat = np.linspace(0.0, math.pi, rings + 1)
    lat_g, lon_g = np.meshgrid(lat, lon, indexing="ij")
    vertices = radius * np.stack(
        [np.sin(lat_g) * np.cos(lon_g), np.cos(lat_g), -np.sin(lat_g) * np.sin(lon_g)], axis=-1
    ).reshape(-1, 3)
    uv = np.stack([lon_g / TAU * repeats[0], (1.0 - lat_g / math.pi) * repeats[1]], axis=-1).reshape(-1, 2)
    index = np.arange((rings + 1) * (segments + 1)).reshape(rings + 1, segments + 1)
    a, b = index[:-1, :-1], index[:-1, 1:]
    c, d = index[1:, :-1], index[1:, 1:]
    faces = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)])
    normals = vertices / radius
    mesh = trimesh.Trimesh(vertices, faces, vertex_normals=normals, process=False)
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv)
    return mesh
