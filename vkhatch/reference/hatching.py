"""Twin of glsl/hatch.comp: lighting + thresholding with dark and light strokes, in float64."""

from __future__ import annotations

import numpy as np

from vkhatch.passes.params import Lighting
from vkhatch.reference.sampling import mix, stroke_lod, stroke_sample, unorm_levels
from vkhatch.reference.surface import decision_margins, finish, lit_surface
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
    and, for styles that draw with base colours, 'base_color' (H, W, 4) uint8.
    With `return_margin`, also the intensity (NaN off the mesh) and per pixel the smallest
    distance of any threshold comparison from flipping (where float32 may decide otherwise).
    """
    surface = lit_surface(gbuffer, style, lighting)
    lit, highlight = surface.intensity, surface.highlight
    lod = stroke_lod(surface.uv_deriv, texture.size, len(texture.levels))
    level0 = np.floor(lod)
    level1 = np.minimum(level0 + 1, len(texture.levels) - 1)
    t = lod - level0
    levels = unorm_levels(texture.levels)
    pixel_color = surface.tone.copy()
    margin = np.full(len(lit), np.inf)
    for app in style.applications:
        dark_here = np.full(len(lit), style.dark_strokes) & (lit < app.end)
        light_here = np.full(len(lit), style.light_strokes) & (highlight > 1.0 - app.end)
        active = dark_here | light_here
        if not np.any(active):
            continue
        margin = np.minimum(margin, decision_margins(style, *surface.unclamped, app.end, None, None, None))
        uv_k = (surface.uv[:, ::-1] if app.swap else surface.uv) + np.asarray(app.offset, dtype=np.float64)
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
                style, *surface.unclamped, app.end, threshold, dark_here & read, light_here & read
            )
            margin = np.minimum(margin, margins)
            per_level.append((factor, cover))
        factor = np.where((t > 0.0)[:, None], mix(per_level[0][0], per_level[1][0], t[:, None]), per_level[0][0])
        cover = np.where(t > 0.0, mix(per_level[0][1], per_level[1][1], t), per_level[0][1])
        mixed = mix(pixel_color * factor, surface.light_color, cover[:, None])
        pixel_color = np.where(active[:, None], mixed, pixel_color)
    return finish(style.paper, surface, pixel_color, margin, return_margin)
