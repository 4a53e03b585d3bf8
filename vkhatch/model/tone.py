"""Target tones: how dark a style means to draw a surface of intensity I, and the styles
toned to reach it (the presets are built with `toned_style`). Measuring the tone a renderer
really draws is vkhatch/app/tone.py."""

from __future__ import annotations

import dataclasses

import numpy as np

from vkhatch.model.style import HatchingStyle, tone_applications
from vkhatch.textures import load_stroke_image, single_stroke
from vkhatch.textures.single_strokes import SINGLE_STROKE_KINDS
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
    for entry in style.hatching.strokes:
        image = single_stroke(entry) if entry in SINGLE_STROKE_KINDS else load_stroke_image(entry)
        darkening.append(float((((1.0 - image.astype(np.float64) / 255.0) * ink) @ LUMINANCE).mean()))
    return float(np.mean(darkening))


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
