"""Target tones: how dark a style means to draw a surface of intensity I, and the styles
toned to reach it (the presets are built with `toned_style`). Measuring the tone a renderer
really draws is vkhatch/app/tone.py."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from vkhatch.model.style import HatchingStyle, tone_applications
from vkhatch.textures import load_stroke_image, single_stroke
from vkhatch.textures.single_strokes import SINGLE_STROKE_KINDS
from vkhatch.textures.stroke_profile import lookup_band_rows
from vkhatch.textures.stroke_texture import MEAN_INK_DARKENING

#: Rec. 709 luminance weights.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def target_tone(style: HatchingStyle, intensity: np.ndarray | float) -> np.ndarray:
    """The tone the style declares for intensity I: floor + (1 - floor) * g(I)."""
    i = np.clip(np.asarray(intensity, dtype=np.float64), 0.0, 1.0)
    g = i if style.tone.curve == "linear" else i ** float(style.tone.curve)
    return style.tone.floor + (1.0 - style.tone.floor) * g


def stroke_darkening(style: HatchingStyle) -> float:
    """Mean darkening (1 - luminance factor) of a stroke texel at full coverage: the
    prioritized texture's ink range, or the style's single strokes in its ink colour over
    their whole band (the lookup scheme)."""
    if style.hatching.scheme == "threshold":
        return MEAN_INK_DARKENING

    ink = 1.0 - np.asarray(style.colours.ink, dtype=np.float64)
    darkening = []
    for image in _single_stroke_images(style):
        darkening.append(float((((1.0 - image.astype(np.float64) / 255.0) * ink) @ LUMINANCE).mean()))
    return float(np.mean(darkening))


def _single_stroke_images(style: HatchingStyle) -> list[np.ndarray]:
    return [single_stroke(e) if e in SINGLE_STROKE_KINDS else load_stroke_image(e) for e in style.hatching.strokes]


def lookup_band(style: HatchingStyle) -> int:
    """The texels across a lookup style's stroke band: stroke_width is the width the single
    strokes are drawn (vkhatch.textures.stroke_profile), and they draw only part of their
    band, so the band is the one from round(stroke_width) to twice that in which they are
    drawn nearest stroke_width wide, at most the generator's 1/8 of the coarsest level."""
    texture = style.texture
    widest = (texture.size >> (texture.levels - 1)) // 8
    strokes = tuple((e, _mtime(e)) for e in style.hatching.strokes)
    return _band_cached(strokes, texture.stroke_width, widest)


def _mtime(entry: str) -> float:
    """A stroke file's modification time (0 for a built-in stroke or a missing file, which
    load_stroke_image then refuses in one line)."""
    path = Path(entry)
    return path.stat().st_mtime if entry not in SINGLE_STROKE_KINDS and path.is_file() else 0.0


@functools.lru_cache(maxsize=64)
def _band_cached(strokes: tuple, stroke_width: float, widest: int) -> int:
    """lookup_band by the strokes and their files' times: restyling asks it twice a change."""
    images = [single_stroke(e) if e in SINGLE_STROKE_KINDS else load_stroke_image(e) for e, _ in strokes]
    return lookup_band_rows(images, stroke_width, widest)


def needed_coverage(style: HatchingStyle, n: int | None = None, floor: float | None = None) -> float:
    """The coverage each of `n` applications (default: the style's) needs so that their
    product reaches `floor` (default: the style's tone_floor): 1 - coverage * darkening is
    floor ** (1 / n)."""
    n = len(style.tone.applications) if n is None else n
    floor = style.tone.floor if floor is None else floor
    return (1.0 - floor ** (1.0 / n)) / stroke_darkening(style)


def toned_style(
    style: HatchingStyle, n: int, floor: float | None = None, curve: str | float | None = None
) -> HatchingStyle:
    """The style with `n` applications on the intervals of its tone target and the coverage
    they need (vkhatch.model.style.tone_intervals), rounded to 0.01 (at most 0.8, the generator's
    bound: a floor the strokes cannot reach stays unreached, and the generator warns)."""
    floor = style.tone.floor if floor is None else floor
    curve = style.tone.curve if curve is None else curve
    toned = dataclasses.replace(
        style, tone_floor=floor, tone_curve=curve, applications=tone_applications(n, floor, curve)
    )
    return dataclasses.replace(toned, coverage=min(0.8, round(needed_coverage(toned), 2)))
