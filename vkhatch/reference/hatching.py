"""Twin of glsl/hatch.comp: lighting + thresholding, in float64."""

from __future__ import annotations

import numpy as np

from vkhatch.reference.lighting import lambert_intensity
from vkhatch.reference.sampling import stroke_lod, stroke_sample
from vkhatch.style import HatchingStyle
from vkhatch.textures import StrokeTexture


def hatch(
    gbuffer: dict[str, np.ndarray],
    texture: StrokeTexture,
    style: HatchingStyle,
    lights: np.ndarray,
    return_intensity: bool = False,
):
    """The hatched picture as float64 RGB (H, W, 3) in [0, 1].

    gbuffer: 'normal' (H, W, 4), 'uv' (H, W, 2), 'uv_deriv' (H, W, 4);
    lights: (L, 4) view-space directions to the lights and intensities.
    With `return_intensity`, also returns the intensity per pixel and the
    thresholds (H, W, N) each application compared it against (NaN off the mesh).
    """
    normal = gbuffer["normal"].astype(np.float64)
    height, width = normal.shape[:2]
    color = np.broadcast_to(np.asarray(style.paper, dtype=np.float64), (height, width, 3)).copy()
    covered = normal[..., 3] > 0.5
    intensity = np.full((height, width), np.nan)
    thresholds = np.full((height, width, len(style.applications)), np.nan)

    n = normal[covered, :3]
    uv = gbuffer["uv"][covered, :2].astype(np.float64) * style.uv_scale
    lod = stroke_lod(
        gbuffer["uv_deriv"][covered].astype(np.float64) * style.uv_scale, texture.size, len(texture.levels)
    )
    lit = lambert_intensity(n, style.ambient, lights)
    pixel_color = color[covered]
    for k, app in enumerate(style.applications):
        uv_k = (uv[:, ::-1] if app.swap else uv) + np.asarray(app.offset, dtype=np.float64)
        stroke = stroke_sample(texture.levels, uv_k, lod)
        threshold = app.threshold(stroke[:, 3])  # start + t * (end - start)
        drawn = lit < threshold
        pixel_color[drawn] *= stroke[drawn, :3]
        thresholds[covered, k] = threshold
    color[covered] = pixel_color
    intensity[covered] = lit
    if return_intensity:
        return color, intensity, thresholds
    return color
