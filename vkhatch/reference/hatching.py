"""Twin of glsl/hatch.comp: lighting + thresholding with dark and light strokes, in float64."""

from __future__ import annotations

import numpy as np

from vkhatch.passes.params import Lighting
from vkhatch.reference.sampling import mix, stroke_sample, unorm_levels
from vkhatch.reference.surface import LayerPixels, blend_layers, decision_margins, lit_surface
from vkhatch.style import HatchingStyle
from vkhatch.textures import StrokeTexture


def hatch(
    gbuffer: dict[str, np.ndarray],
    texture: StrokeTexture,
    style: HatchingStyle,
    lighting: Lighting,
    return_margin: bool = False,
):
    """The hatched picture as float64 RGB (H, W, 3) in [0, 1].

    gbuffer: 'normal' (H, W, 4), 'uv' (H, W, 2), 'uv_deriv' (H, W, 4), 'depth' (H, W, 1)
    (for uv = box | triplanar 'object_position' and 'object_rate' (H, W, 4) instead of the
    uv channels) and, for styles that draw with base colours, 'base_color' (H, W, 4) uint8.
    With `return_margin`, also the intensity (NaN off the mesh) and per pixel the smallest
    distance of any threshold comparison from flipping (where float32 may decide otherwise).
    """
    surface = lit_surface(gbuffer, style, lighting)
    levels = unorm_levels(texture.levels)
    return blend_layers(style, surface, texture, lambda pixels: _hatch_layer(pixels, levels, style), return_margin)


def _hatch_layer(pixels: LayerPixels, levels, style: HatchingStyle):
    """Every application over one parametrization: (colour (M, 3), margin (M,))."""
    lit, highlight, uv = pixels.intensity, pixels.highlight, pixels.uv
    pixel_color = pixels.tone.copy()
    margin = np.full(len(lit), np.inf)
    for app in style.applications:
        dark_here = np.full(len(lit), style.dark_strokes) & (lit < app.end)
        light_here = np.full(len(lit), style.light_strokes) & (highlight > 1.0 - app.end)
        active = dark_here | light_here
        if not np.any(active):
            continue
        uv_k = (uv[:, ::-1] if app.swap else uv) + np.asarray(app.offset, dtype=np.float64)
        lod = pixels.lods[1 if app.swap else 0]
        level0 = np.floor(lod)
        level1 = np.minimum(level0 + 1, len(levels) - 1)
        t = lod - level0
        # Each of the two levels thresholded on its own, the results mixed (glsl/hatch.comp).
        per_level = []
        for level, read in ((level0, active), (level1, active & (t > 0.0))):
            stroke = np.ones((len(lit), 4))
            stroke[read] = stroke_sample(levels, uv_k[read], level[read])
            threshold = app.threshold(stroke[:, 3])  # start + t * (end - start)
            coverage = 1.0 - stroke[:, :3].mean(axis=1)
            dark = dark_here & (lit < threshold)
            if style.stroke_colors == "shades":
                factor = mix(1.0, style.dark_shade, coverage)[:, None] * np.ones(3)
            else:
                factor = stroke[:, :3]
            factor = np.where(dark[:, None], factor, 1.0)
            cover = np.where(light_here & (highlight > 1.0 - threshold), coverage, 0.0)
            margins = decision_margins(
                style, *pixels.unclamped, app.end, threshold, dark_here & read, light_here & read
            )
            margin = np.minimum(margin, margins)
            per_level.append((factor, cover))
        factor = np.where((t > 0.0)[:, None], mix(per_level[0][0], per_level[1][0], t[:, None]), per_level[0][0])
        cover = np.where(t > 0.0, mix(per_level[0][1], per_level[1][1], t), per_level[0][1])
        mixed = mix(pixel_color * factor, pixels.light_color, cover[:, None])
        pixel_color = np.where(active[:, None], mixed, pixel_color)
    return pixel_color, margin
