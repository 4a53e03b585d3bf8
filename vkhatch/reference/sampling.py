"""Twins of glsl/include/level_sampling.glsl and stroke_sampling.glsl: hand-written
bilinear (one level) and trilinear (two levels) filtering with wrapping."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def footprint_lod(texels: np.ndarray, level_count: int) -> np.ndarray:
    """Level of detail from footprints of `texels` level-0 texels per pixel: NaN and -inf
    (zero footprints) pick level 0, +inf the coarsest (as the shader writes it out)."""
    texels = np.asarray(texels, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        lod = np.log2(texels)
    return np.where(~np.isnan(texels) & (lod > 0.0), np.minimum(lod, level_count - 1), 0.0)


def stroke_lod(uv_deriv: np.ndarray, texture_size: int, level_count: int) -> np.ndarray:
    """Level of detail from per-pixel UV derivatives (..., 4), in level-0 texels: the
    largest (the brush pass)."""
    d = np.asarray(uv_deriv, dtype=np.float64) * texture_size
    with np.errstate(over="ignore", invalid="ignore"):
        # GLSL length() is sqrt(x^2 + y^2): NaN if either is NaN (np.hypot would give inf
        # for NaN and inf together).
        along_x = np.sqrt(d[..., 0] ** 2 + d[..., 1] ** 2)
        along_y = np.sqrt(d[..., 2] ** 2 + d[..., 3] ** 2)
        broken = np.isnan(along_x) | np.isnan(along_y)
        return np.where(broken, 0.0, footprint_lod(np.maximum(along_x, along_y), level_count))


def across_lod(rate: np.ndarray, texture_size: int, level_count: int) -> np.ndarray:
    """A hatching application's level of detail from the screen-space rate (repeats per
    pixel) of the texture coordinate across its strokes (level_sampling.glsl: across_lod)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return footprint_lod(np.asarray(rate, dtype=np.float64) * texture_size, level_count)


def mix(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """GLSL mix: a * (1 - t) + b * t."""
    return a * (1.0 - t) + b * t


def bilinear_level(texels: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear, wrapping read of one level (S, S, C) as float64 at uv (N, 2) -> (N, C)."""
    size = texels.shape[0]
    p = (uv - np.floor(uv)) * size - 0.5
    cell = np.floor(p)
    f = p - cell
    # A NaN UV has no texel: read texel 0 (what ivec2(NaN) gives on lavapipe); its weights
    # are NaN, so every comparison made with the result is false, in the shader as here.
    i = np.where(np.isfinite(cell), cell, 0.0).astype(np.int64)
    x0, y0 = i[:, 0] & (size - 1), i[:, 1] & (size - 1)
    x1, y1 = (i[:, 0] + 1) & (size - 1), (i[:, 1] + 1) & (size - 1)
    fx, fy = f[:, :1], f[:, 1:]
    top = mix(texels[y0, x0], texels[y0, x1], fx)
    bottom = mix(texels[y1, x0], texels[y1, x1], fx)
    return mix(top, bottom, fy)


def per_level(levels: Sequence[np.ndarray], uv: np.ndarray, level: np.ndarray, read) -> np.ndarray:
    """Apply `read(level_array, uv_subset)` to each pixel in its own level."""
    out = None
    for lvl, texels in enumerate(levels):
        mask = level == lvl
        if not np.any(mask):
            continue
        values = read(texels, uv[mask])
        if out is None:
            out = np.zeros(uv.shape[:-1] + values.shape[1:])
        out[mask] = values
    return out if out is not None else np.zeros(uv.shape[:-1] + (4,))


def unorm_levels(levels: Sequence[np.ndarray]) -> list[np.ndarray]:
    """uint8 texel levels as the shader reads them (x / 255), in float64: convert once per picture."""
    return [level.astype(np.float64) / 255.0 for level in levels]


def stroke_sample(floats: Sequence[np.ndarray], uv: np.ndarray, lod: np.ndarray) -> np.ndarray:
    """Trilinear over float levels: bilinear in the two levels around `lod`, mixed."""
    levels = floats
    level0 = np.floor(lod).astype(np.int64)
    level1 = np.minimum(level0 + 1, len(levels) - 1)
    t = (lod - level0)[..., None]
    return mix(per_level(floats, uv, level0, bilinear_level), per_level(floats, uv, level1, bilinear_level), t)
