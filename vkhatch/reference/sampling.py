"""Twin of glsl/include/stroke_sampling.glsl: hand-written trilinear filtering."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def stroke_lod(uv_deriv: np.ndarray, texture_size: int, level_count: int) -> np.ndarray:
    """Level of detail from per-pixel UV derivatives (..., 4), in level-0 texels."""
    d = np.asarray(uv_deriv, dtype=np.float64) * texture_size
    rho = np.maximum(np.hypot(d[..., 0], d[..., 1]), np.hypot(d[..., 2], d[..., 3]))
    with np.errstate(divide="ignore"):
        return np.clip(np.log2(rho), 0.0, level_count - 1)


def _mix(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    return a * (1.0 - t) + b * t


def stroke_bilinear(levels: Sequence[np.ndarray], uv: np.ndarray, level: np.ndarray) -> np.ndarray:
    """Bilinear, wrapping lookup of (..., 2) uv in per-pixel `level`; texels as floats in [0, 1]."""
    out = np.zeros(uv.shape[:-1] + (4,))
    for lvl, texels in enumerate(levels):
        mask = level == lvl
        if not np.any(mask):
            continue
        size = texels.shape[0]
        p = (uv[mask] - np.floor(uv[mask])) * size - 0.5
        cell = np.floor(p)
        f = p - cell
        i = cell.astype(np.int64)
        data = texels.astype(np.float64) / 255.0
        x0, y0 = i[:, 0] & (size - 1), i[:, 1] & (size - 1)
        x1, y1 = (i[:, 0] + 1) & (size - 1), (i[:, 1] + 1) & (size - 1)
        fx, fy = f[:, :1], f[:, 1:]
        top = _mix(data[y0, x0], data[y0, x1], fx)
        bottom = _mix(data[y1, x0], data[y1, x1], fx)
        out[mask] = _mix(top, bottom, fy)
    return out


def stroke_sample(levels: Sequence[np.ndarray], uv: np.ndarray, lod: np.ndarray) -> np.ndarray:
    """Trilinear: bilinear in the two levels around `lod`, mixed by its fraction."""
    level0 = np.floor(lod).astype(np.int64)
    level1 = np.minimum(level0 + 1, len(levels) - 1)
    t = (lod - level0)[..., None]
    return _mix(stroke_bilinear(levels, uv, level0), stroke_bilinear(levels, uv, level1), t)
