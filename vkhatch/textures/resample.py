"""Resampling images along an axis, and the mip chains of the raster pass's textures."""

from __future__ import annotations

import numpy as np


def resample(values: np.ndarray, n_out: int, axis: int) -> np.ndarray:
    """Resample one axis to ``n_out`` samples: area averaging to shrink, bilinear (pixel centres) to grow."""
    n_in = values.shape[axis]
    if n_in == n_out:
        return values
    if n_out < n_in:
        # Output pixel i covers input [i, i + 1) * n_in / n_out; weight = overlap with input pixel j.
        edges = np.arange(n_out + 1) * (n_in / n_out)
        j = np.arange(n_in)
        overlap = np.clip(np.minimum(edges[1:, None], j + 1) - np.maximum(edges[:-1, None], j), 0.0, None)
        weights = overlap / overlap.sum(axis=1, keepdims=True)
    else:
        pos = np.clip((np.arange(n_out) + 0.5) * (n_in / n_out) - 0.5, 0.0, n_in - 1)
        lo = np.floor(pos).astype(np.int64)
        hi = np.minimum(lo + 1, n_in - 1)
        frac = pos - lo
        weights = np.zeros((n_out, n_in))
        np.add.at(weights, (np.arange(n_out), lo), 1.0 - frac)
        np.add.at(weights, (np.arange(n_out), hi), frac)
    moved = np.moveaxis(values, axis, 0)
    out = np.tensordot(weights, moved, axes=(1, 0))
    return np.moveaxis(out, 0, axis)


def _halved(values: np.ndarray, height: int, width: int) -> np.ndarray:
    """One mip step: 2x2 block means where both sides are even (the common case, cheap),
    else area resampling."""
    if values.shape[0] == 2 * height and values.shape[1] == 2 * width:
        return values.reshape(height, 2, width, 2, -1).mean(axis=(1, 3), dtype=np.float32)
    return resample(resample(values, height, axis=0), width, axis=1).astype(np.float32)


def mip_chain(image: np.ndarray, alpha_weighted: bool = False) -> list[np.ndarray]:
    """Every mip level of a (H, W, C) image down to 1x1, level 0 (the image itself) first,
    each side halved (rounded down, at least 1) by area averaging (in float32: the levels are
    stored in 8 or 16 bits), in the image's dtype (integers rounded). `alpha_weighted`: RGBA
    whose colour is averaged weighted by alpha (premultiplied), so that transparent texels
    lend no colour to a coverage edge (where a whole block is transparent, its plain average)."""
    dtype = image.dtype
    info = np.iinfo(dtype) if np.issubdtype(dtype, np.integer) else None
    plain = image.astype(np.float32) / (info.max if info else 1.0)
    weighted = np.concatenate([plain[..., :3] * plain[..., 3:], plain[..., 3:]], axis=-1) if alpha_weighted else None
    out = [image]
    while max(plain.shape[:2]) > 1:
        height, width = (max(1, n // 2) for n in plain.shape[:2])
        plain = _halved(plain, height, width)
        level = plain
        if weighted is not None:
            weighted = _halved(weighted, height, width)
            alpha = weighted[..., 3:]
            colour = np.where(alpha > 0, weighted[..., :3] / np.maximum(alpha, 1e-12), plain[..., :3])
            level = np.concatenate([colour, alpha], axis=-1)
        if info is not None:
            level = np.round(np.clip(level, 0.0, 1.0) * info.max)
        out.append(level.astype(dtype))
    return out
