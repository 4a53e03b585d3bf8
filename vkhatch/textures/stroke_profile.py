"""The drawn width of strokes: the full width at half ink of their cross-sections.

One measure for every stroke, threshold or lookup, on a picture or on a single-stroke
image: down each column of an ink array (0 paper, 1 full ink) a stroke's cross-section is a
run of pixels with ink above INK_FLOOR, and its width is the distance between the outermost
points where the ink crosses half the run's peak, interpolated linearly between pixel
centres (a solid run of n pixels is n wide). A stroke-lookup texture's band holds a single
stroke across it; the stroke draws only part of the band (soft edges, a tapered lens, dots,
bristles), so `lookup_band_rows` picks the band in which its single strokes are drawn
`stroke_width` wide (vkhatch.model.tone.lookup_band). A stroke of separate streaks (the
dry brush's bristles) has cross-sections the width of its streaks.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["INK_FLOOR", "band_samples", "cross_widths", "drawn_band_width", "lookup_band_rows"]

#: Ink below this (a share of full ink) is paper: it separates two strokes' cross-sections.
INK_FLOOR = 0.02


def cross_widths(ink: np.ndarray, floor: float = INK_FLOOR) -> np.ndarray:
    """The widths (pixels) of the strokes' cross-sections down the columns of `ink` (rows
    across horizontal strokes): full width at half each cross-section's peak."""
    ink = np.asarray(ink, dtype=np.float64)
    inked = np.pad(ink > floor, ((1, 1), (0, 0))).astype(np.int8)
    padded = np.pad(ink, ((1, 1), (0, 0)))
    widths = []
    for column in range(ink.shape[1]):
        steps = np.flatnonzero(np.diff(inked[:, column]))
        values = padded[:, column]
        for start, end in zip(steps[::2] + 1, steps[1::2] + 1, strict=True):  # padded rows [start, end)
            run = values[start:end]
            half = run.max() / 2.0
            above = np.flatnonzero(run >= half)
            first, last = start + above[0], start + above[-1]
            left = first - (values[first] - half) / (values[first] - values[first - 1])
            right = last + (values[last] - half) / (values[last] - values[last + 1])
            widths.append(right - left)
    return np.asarray(widths)


def band_samples(image: np.ndarray, rows: int) -> np.ndarray:
    """A single stroke's ink (a (H, W, 3) uint8 image on white) as a `rows`-texel band
    samples it at one texel per pixel: bilinear down its columns at t = (i + 0.5) / rows."""
    ink = 1.0 - image[..., 0].astype(np.float64) / 255.0
    height = ink.shape[0]
    t = (np.arange(rows) + 0.5) / rows * height - 0.5
    below = np.clip(np.floor(t).astype(np.int64), 0, height - 1)
    above = np.clip(below + 1, 0, height - 1)
    frac = (t - np.floor(t))[:, None]
    return ink[below] * (1.0 - frac) + ink[above] * frac


def drawn_band_width(images, rows: int) -> float:
    """Mean drawn width (texels, = pixels at one texel per pixel) of the single strokes
    `images` in a `rows`-texel band: the mean of their mean cross-section widths."""
    return float(np.mean([cross_widths(band_samples(image, rows)).mean() for image in images]))


def lookup_band_rows(images, stroke_width: float, widest: int) -> int:
    """The band (texels) in which the single strokes `images` are drawn nearest
    `stroke_width` wide, from round(stroke_width) (at least 1: the band the threshold
    scheme's solid strokes fill) to twice that but at most `widest` (the narrower band on
    a tie)."""
    narrowest = max(1, math.floor(stroke_width + 0.5))
    bands = range(narrowest, max(narrowest, min(2 * narrowest, widest)) + 1)
    drawn = np.array([drawn_band_width(images, rows) for rows in bands])
    return bands[int(np.argmin(np.abs(drawn - stroke_width)))]
