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


def _float_chain(values: np.ndarray, weights: np.ndarray | None) -> list[np.ndarray]:
    """The levels of (H, W, C) float values down to 1x1, level 0 first, each side halved
    (rounded down, at least 1) by area averaging in float32 (the levels are stored in 8 or
    16 bits), weighted by (H, W) `weights` where given (a block of weight 0: its plain mean)."""
    values = values.astype(np.float32)
    plain = [values]
    weighted = None if weights is None else [np.concatenate([values * weights[..., None], weights[..., None]], -1)]
    while max(plain[-1].shape[:2]) > 1:
        height, width = (max(1, n // 2) for n in plain[-1].shape[:2])
        plain.append(_halved(plain[-1], height, width))
        if weighted is not None:
            weighted.append(_halved(weighted[-1], height, width))
    if weighted is None:
        return plain
    levels = [values]
    for mean, sums in zip(plain[1:], weighted[1:], strict=True):
        weight = sums[..., -1:]
        levels.append(np.where(weight > 0, sums[..., :-1] / np.maximum(weight, 1e-12), mean))
    return levels


def _stored(level: np.ndarray, dtype: np.dtype) -> np.ndarray:
    if np.issubdtype(dtype, np.integer):
        return np.round(np.clip(level, 0.0, 1.0) * np.iinfo(dtype).max).astype(dtype)
    return level.astype(dtype)


def _unit(image: np.ndarray) -> np.ndarray:
    info = np.iinfo(image.dtype) if np.issubdtype(image.dtype, np.integer) else None
    return image.astype(np.float32) / (info.max if info else 1.0)


def mip_chain(image: np.ndarray, weights: np.ndarray | None = None) -> list[np.ndarray]:
    """Every mip level of a (H, W, C) image, level 0 (the image itself) first, down to 1x1,
    in the image's dtype (integers rounded); `weights` (H, W): each level's texels are the
    weighted means of what they cover (a billboard's normals by its drawing's coverage, so
    the outside lends no normal or height to the edge)."""
    return [image] + [_stored(level, image.dtype) for level in _float_chain(_unit(image), weights)[1:]]


def cutout_mip_chain(rgba: np.ndarray) -> list[np.ndarray]:
    """The mip levels of an RGBA texture whose alpha cuts the surface out (a billboard's
    drawing): the colour averaged weighted by the alpha, so that cut-away texels lend no
    colour to the edge; the alpha its plain mean. (A cut-out part narrower than about two
    texels of the level in use falls below the cut there and is not drawn far away: a
    coverage-preserving scale of each level's alpha, after Castano, was tried and spent its
    budget on the large shapes' edges instead of the thin parts.)"""
    values = _unit(rgba)
    alpha = values[..., 3]
    colours = _float_chain(values[..., :3], alpha)
    alphas = _float_chain(alpha[..., None], None)
    return [rgba] + [
        _stored(np.concatenate([colour, level_alpha], axis=-1), rgba.dtype)
        for colour, level_alpha in zip(colours[1:], alphas[1:], strict=True)
    ]
