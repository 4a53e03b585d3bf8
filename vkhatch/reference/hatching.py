"""Twin of glsl/hatch.comp: lighting + thresholding with dark and light strokes, in float64."""

from __future__ import annotations

import numpy as np

from vkhatch.model.effects import MAX_ANISO_TAPS
from vkhatch.model.light import Lighting
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.sampling import aniso_footprint, aniso_sample, filtered_sample, mix, unorm_levels
from vkhatch.reference.surface import LayerPixels, blend_layers, decision_margins, lit_surface
from vkhatch.textures import StrokeTexture


def hatch(
    gbuffer: dict[str, np.ndarray],
    texture: StrokeTexture,
    style: HatchingStyle,
    lighting: Lighting,
    return_margin: bool = False,
    footprint_scale: float = 1.0,
):
    """The hatched picture as float64 RGB (H, W, 3) in [0, 1].

    gbuffer: 'normal' (H, W, 4), 'uv' (H, W, 2), 'uv_deriv' (H, W, 4), 'depth' (H, W, 1)
    (for uv = box | triplanar 'object_position' and 'object_rate' (H, W, 4) instead of the
    uv channels) and, for styles that draw with base colours, 'base_color' (H, W, 4) uint8.
    With `return_margin`, also the intensity (NaN off the mesh) and per pixel the smallest
    distance of any threshold comparison from flipping (where float32 may decide otherwise).
    `footprint_scale`: the supersampling factor the level of detail is chosen for.
    """
    surface = lit_surface(gbuffer, style, lighting)
    levels = unorm_levels(texture.levels)

    def draw(pixels: LayerPixels):
        return _hatch_layer(pixels, levels, style, texture.size, footprint_scale)

    return blend_layers(style, surface, texture, draw, return_margin, footprint_scale)


def _hatch_layer(pixels: LayerPixels, levels, style: HatchingStyle, texture_size: int, footprint_scale: float):
    """Every application over one parametrization: (colour (M, 3), margin (M,))."""
    lit, highlight, uv = pixels.intensity, pixels.highlight, pixels.uv
    # The aniso footprint of the output pixel (the smooth step steps by the render pixel's derivatives).
    footprint = None
    if style.hatching.filter == "aniso":
        footprint = aniso_footprint(
            pixels.deriv * np.float32(footprint_scale), texture_size, len(levels), MAX_ANISO_TAPS
        )

    def sample(uv: np.ndarray, active: np.ndarray, lod: np.ndarray, app) -> np.ndarray:
        """The style's filter at uv plus the application's offset for the active pixels
        (filtered_stroke in the shader)."""
        if style.hatching.filter != "aniso":
            return filtered_sample(levels, uv[active], lod[active], style.hatching.filter, app.offset)
        axis, taps, aniso_lod = (f[active] for f in footprint)
        return aniso_sample(levels, uv[active], axis[:, ::-1] if app.swap else axis, taps, aniso_lod, app.offset)

    pixel_color = pixels.tone.copy()
    margin = np.full(len(lit), np.inf)
    for app in style.tone.applications:
        dark_here = np.full(len(lit), style.hatching.dark_strokes) & (lit < app.end)
        light_here = np.full(len(lit), style.highlights.draw) & (highlight > 1.0 - app.end)
        active = dark_here | light_here
        if not np.any(active):
            continue
        uv_k = uv[:, ::-1] if app.swap else uv  # the offset is added where a level is read (level_uv)
        lod = pixels.lods[1 if app.swap else 0]
        if style.hatching.antialias != "smooth" and style.hatching.filter in ("exact", "hardware"):
            pixel_color, margin = _two_level_step(
                pixels, levels, style, app, uv_k, lod, (dark_here, light_here), pixel_color, margin
            )
            continue
        stroke = np.ones((len(lit), 4))
        stroke[active] = sample(uv_k, active, lod, app)
        threshold = app.threshold(stroke[:, 3])  # start + t * (end - start)
        coverage = 1.0 - stroke[:, :3].mean(axis=1)
        factor = dark_factor(stroke, coverage, style)
        if style.hatching.antialias == "smooth":
            deriv = pixels.deriv[:, [1, 0, 3, 2]] if app.swap else pixels.deriv
            width = np.zeros(len(lit))
            for step in (deriv[:, :2], deriv[:, 2:]):
                across = np.zeros(len(lit))
                across[active] = sample(uv_k + step, active, lod, app)[:, 3] - stroke[active, 3]
                width += np.abs(across)
            width *= app.end - app.start
            dark_weight = np.where(dark_here, stroke_weight(threshold - lit, width), 0.0)[:, None]
            pixel_color = pixel_color * mix(1.0, factor, dark_weight)
            light_weight = np.where(light_here, stroke_weight(highlight - (1.0 - threshold), width), 0.0)
            pixel_color = mix(pixel_color, pixels.light_color, (coverage * light_weight)[:, None])
            # Only where the ramp has no width is a comparison made that float32 may flip.
            threshold = np.where(width > 0, np.inf, threshold)
        else:
            dark = dark_here & (lit < threshold)
            pixel_color = np.where(dark[:, None], pixel_color * factor, pixel_color)
            light = light_here & (highlight > 1.0 - threshold)
            mixed = mix(pixel_color, pixels.light_color, coverage[:, None])
            pixel_color = np.where(light[:, None], mixed, pixel_color)
        margins = decision_margins(style, *pixels.unclamped, app.end, threshold, dark_here, light_here)
        margin = np.minimum(margin, margins)
    return pixel_color, margin


def dark_factor(stroke: np.ndarray, coverage: np.ndarray, style: HatchingStyle) -> np.ndarray:
    """(N, 3): what a dark stroke multiplies the colour by (dark_factor in glsl/hatch.comp):
    the stroke's ink, or a darker shade of the surface as dark as the stroke's coverage."""
    if style.colours.stroke_colors == "shades":
        return mix(1.0, style.colours.dark_shade, coverage)[:, None] * np.ones(3)
    return stroke[:, :3]


def _two_level_step(pixels: LayerPixels, levels, style: HatchingStyle, app, uv_k, lod, here, pixel_color, margin):
    """One application, hard step, trilinear filter: each of the two levels around the level
    of detail thresholded on its own, the results mixed (two_level_step in glsl/hatch.comp);
    below level 0, level 0 at 2, 4, ... times the frequency (sampling.level_uv).
    `here`: the application's (dark_here, light_here) masks, as _hatch_layer made them."""
    lit, highlight = pixels.intensity, pixels.highlight
    dark_here, light_here = here
    active = dark_here | light_here
    level0 = np.floor(lod)
    level1 = np.minimum(level0 + 1, len(levels) - 1)
    t = lod - level0
    per_level = []
    for level, read in ((level0, active), (level1, active & (t > 0.0))):
        stroke = np.ones((len(lit), 4))
        stroke[read] = filtered_sample(levels, uv_k[read], level[read], style.hatching.filter, app.offset)
        threshold = app.threshold(stroke[:, 3])  # start + t * (end - start)
        coverage = 1.0 - stroke[:, :3].mean(axis=1)
        factor = np.where((dark_here & (lit < threshold))[:, None], dark_factor(stroke, coverage, style), 1.0)
        cover = np.where(light_here & (highlight > 1.0 - threshold), coverage, 0.0)
        margins = decision_margins(style, *pixels.unclamped, app.end, threshold, dark_here & read, light_here & read)
        margin = np.minimum(margin, margins)
        per_level.append((factor, cover))
    factor = np.where((t > 0.0)[:, None], mix(per_level[0][0], per_level[1][0], t[:, None]), per_level[0][0])
    cover = np.where(t > 0.0, mix(per_level[0][1], per_level[1][1], t), per_level[0][1])
    mixed = mix(pixel_color * factor, pixels.light_color, cover[:, None])
    return np.where(active[:, None], mixed, pixel_color), margin


def stroke_weight(x: np.ndarray, width: np.ndarray) -> np.ndarray:
    """The hard step x > 0, or with a width > 0 the ramp clamp(x / width + 0.5, 0, 1); NaN gets 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ramp = x / width + 0.5
    ramp = np.where(ramp > 0.0, np.minimum(ramp, 1.0), 0.0)
    return np.where(width > 0, ramp, np.where(x > 0.0, 1.0, 0.0))
