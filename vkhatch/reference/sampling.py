"""Twins of glsl/include/level_sampling.glsl and stroke_sampling.glsl: hand-written
nearest-texel, bilinear (one level), trilinear (two levels) and anisotropic (trilinear taps
along the footprint's major axis) filtering with wrapping."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vkhatch.model.effects import DEGENERATE_FOOTPRINT, MAGNIFY_LEVELS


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


def magnified_lod(texels: np.ndarray, level_count: int) -> np.ndarray:
    """The hatching passes' level of detail from footprints of `texels` level-0 texels per
    pixel, continued below level 0 down to -MAGNIFY_LEVELS (level -k: level 0 at 2^k times
    the frequency, `level_uv`): NaN and footprints under DEGENERATE_FOOTPRINT (zero ones too:
    rounding noise, not a magnification) pick level 0 (level_sampling.glsl)."""
    texels = np.asarray(texels, dtype=np.float64)
    usable = texels >= DEGENERATE_FOOTPRINT
    with np.errstate(over="ignore", invalid="ignore"):
        lod = np.clip(np.log2(np.where(usable, texels, 1.0)), -MAGNIFY_LEVELS, level_count - 1)
    return np.where(usable, lod, 0.0)


def level_uv(uv: np.ndarray, offset, level: int) -> np.ndarray:
    """Where level `level` is read (level_sampling.glsl: level_uv): uv + offset, and below
    level 0, level 0 at 2^-level times the frequency, uv * 2^-level + offset."""
    scaled = np.ldexp(uv, -level) if level < 0 else uv
    return scaled + np.asarray(offset, dtype=np.float64)


def across_lod(rate: np.ndarray, texture_size: int, level_count: int) -> np.ndarray:
    """A hatching application's level of detail from the screen-space rate (repeats per
    pixel) of the texture coordinate across its strokes (level_sampling.glsl: across_lod),
    below level 0 too (`magnified_lod`)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return magnified_lod(np.asarray(rate, dtype=np.float64) * texture_size, level_count)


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


def per_level(levels: Sequence[np.ndarray], uv: np.ndarray, level: np.ndarray, read, offset=(0.0, 0.0)) -> np.ndarray:
    """Apply `read(level_array, uv_subset)` to each pixel in its own level (below 0: level 0
    at a multiple of the frequency), at `level_uv(uv, offset, level)`."""
    out = None
    for lvl in np.unique(level).tolist():
        mask = level == lvl
        values = read(levels[max(lvl, 0)], level_uv(uv[mask], offset, lvl))
        if out is None:
            out = np.zeros(uv.shape[:-1] + values.shape[1:])
        out[mask] = values
    return out if out is not None else np.zeros(uv.shape[:-1] + (4,))


def unorm_levels(levels: Sequence[np.ndarray]) -> list[np.ndarray]:
    """uint8 texel levels as the shader reads them (x / 255), in float64: convert once per picture."""
    return [level.astype(np.float64) / 255.0 for level in levels]


def stroke_sample(floats: Sequence[np.ndarray], uv: np.ndarray, lod: np.ndarray, offset=(0.0, 0.0)) -> np.ndarray:
    """Trilinear over float levels: bilinear in the two levels around `lod`, mixed (below
    level 0 as well: `level_uv`)."""
    level0 = np.floor(lod).astype(np.int64)
    level1 = np.minimum(level0 + 1, len(floats) - 1)
    t = (lod - level0)[..., None]
    fine = per_level(floats, uv, level0, bilinear_level, offset)
    return mix(fine, per_level(floats, uv, level1, bilinear_level, offset), t)


def nearest_texel(texels: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The texel under uv (N, 2) of one level (S, S, C), wrapping (a NaN UV reads texel 0)."""
    size = texels.shape[0]
    cell = np.floor((uv - np.floor(uv)) * size)
    i = np.where(np.isfinite(cell), cell, 0.0).astype(np.int64) & (size - 1)
    return texels[i[:, 1], i[:, 0]]


def nearest_level(lod: np.ndarray) -> np.ndarray:
    """The level nearest to lod (in [-MAGNIFY_LEVELS, levels - 1])."""
    return np.floor(lod + 0.5).astype(np.int64)


def filtered_sample(
    floats: Sequence[np.ndarray], uv: np.ndarray, lod: np.ndarray, filter: str, offset=(0.0, 0.0)
) -> np.ndarray:
    """One sample by the style's filter other than "aniso" (stroke_sample in the shader) at
    uv plus an application's offset (`level_uv`); "hardware" is held to the exact trilinear filter."""
    if filter == "nearest":
        return per_level(floats, uv, nearest_level(lod), nearest_texel, offset)
    if filter == "bilinear":
        return per_level(floats, uv, nearest_level(lod), bilinear_level, offset)
    return stroke_sample(floats, uv, lod, offset)


def aniso_footprint(uv_deriv: np.ndarray, texture_size: int, level_count: int, max_taps: int):
    """(axis (N, 2) in UV units, taps (N,), lod (N,)) of each pixel's scaled UV derivatives:
    the major axis, ceil(major / minor) taps (at most max_taps) and the level of detail of
    max(minor, major / max_taps), as aniso_footprint in the shader."""
    d = np.asarray(uv_deriv, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        along_x = np.sqrt(d[..., 0] ** 2 + d[..., 1] ** 2) * texture_size
        along_y = np.sqrt(d[..., 2] ** 2 + d[..., 3] ** 2) * texture_size
        major, minor = np.maximum(along_x, along_y), np.minimum(along_x, along_y)
        ratio = np.minimum(np.ceil(major / minor), max_taps)
        taps = np.where(minor > 0, ratio, np.where(major > 0, max_taps, 1.0))
    lod = magnified_lod(np.maximum(minor, major / max_taps), level_count)
    axis = np.where((along_x >= along_y)[..., None], d[..., :2], d[..., 2:])
    broken = np.isnan(along_x) | np.isnan(along_y)
    infinite = ~broken & np.isinf(major)
    taps = np.where(broken | infinite, 1.0, taps)
    lod = np.where(broken, 0.0, np.where(infinite, level_count - 1, lod))
    axis = np.where((broken | infinite)[..., None], 0.0, axis)
    return axis, taps, lod


def aniso_sample(
    floats: Sequence[np.ndarray], uv: np.ndarray, axis: np.ndarray, taps: np.ndarray, lod: np.ndarray, offset=(0.0, 0.0)
):
    """The mean of `taps` trilinear samples spread evenly over the major axis, centred on uv
    (plus an application's offset: `level_uv`)."""
    total = np.zeros(uv.shape[:-1] + (floats[0].shape[-1],))
    for i in range(int(taps.max(initial=1))):
        use = i < taps
        if not np.any(use):
            break
        s = ((i + 0.5) / taps[use] - 0.5)[:, None]
        total[use] += stroke_sample(floats, uv[use] + axis[use] * s, lod[use], offset)
    return total / taps[:, None]
