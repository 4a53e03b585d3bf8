"""Twin of glsl/lookup_hatch.comp: the stroke-lookup scheme, in float64."""

from __future__ import annotations

import numpy as np

from vkhatch.reference.lighting import lambert_intensity
from vkhatch.reference.sampling import bilinear_level, mix, stroke_lod
from vkhatch.style import HatchingStyle

STENCIL_MIN = 0.99


def single_stroke(singles: np.ndarray, st: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """Bilinear read of single strokes (K, H, W, 3) as x / 255 at lookups st (N, 2), white outside."""
    _, height, width, _ = singles.shape
    p = st * np.array([width, height]) - 0.5
    cell = np.floor(p)
    f = p - cell
    i = cell.astype(np.int64)
    data = singles.astype(np.float64) / 255.0
    corners = []
    for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
        x, y = i[:, 0] + dx, i[:, 1] + dy
        inside = (x >= 0) & (x < width) & (y >= 0) & (y < height)
        texel = np.ones((len(st), 3))
        texel[inside] = data[kind[inside], y[inside], x[inside]]
        corners.append(texel)
    fx, fy = f[:, :1], f[:, 1:]
    return mix(mix(corners[0], corners[1], fx), mix(corners[2], corners[3], fx), fy)


def level_stroke(texture, singles, level: int, uv, intensity, start, end, ink, kinds) -> np.ndarray:
    """What one application draws at one level: RGB, 1 where nothing is drawn."""
    levels = texture.levels[level].astype(np.float64)
    size = levels.shape[0]
    lookup = bilinear_level(levels, uv)
    drawn = (lookup[:, 3] > STENCIL_MIN) & (intensity < start + lookup[:, 2] * (end - start))
    out = np.ones((len(uv), 3))
    if np.any(drawn):
        texel = np.floor((uv[drawn] - np.floor(uv[drawn])) * size).astype(np.int64) & (size - 1)
        kind = np.minimum(texture.index_levels[level][texel[:, 1], texel[:, 0]].astype(np.int64), kinds - 1)
        st = (lookup[drawn, :2] - 0.25) * 2.0
        stroke = single_stroke(singles, st, kind)
        out[drawn] = mix(np.ones(3), np.asarray(ink, dtype=np.float64), 1.0 - stroke)
    return out


def lookup_hatch(
    gbuffer: dict[str, np.ndarray],
    texture,
    singles: np.ndarray,
    style: HatchingStyle,
    lights: np.ndarray,
    return_margin: bool = False,
):
    """The stroke-lookup picture as float64 RGB (H, W, 3) in [0, 1].

    texture: a StrokeLookupTexture; singles: (K, H, W, 3) uint8 single strokes (kind k = layer k).
    With `return_margin`, also the intensity (NaN off the mesh) and, per pixel, the
    smallest distance of any comparison the shader makes (intensity vs threshold,
    stencil vs STENCIL_MIN) from flipping: where it is tiny, float32 may decide otherwise.
    """
    normal = gbuffer["normal"].astype(np.float64)
    height, width = normal.shape[:2]
    color = np.broadcast_to(np.asarray(style.paper, dtype=np.float64), (height, width, 3)).copy()
    covered = normal[..., 3] > 0.5
    intensity = np.full((height, width), np.nan)
    margin = np.full((height, width), np.inf)

    lit = lambert_intensity(normal[covered, :3], style.ambient, lights)
    uv = gbuffer["uv"][covered, :2].astype(np.float64) * style.uv_scale
    lod = stroke_lod(
        gbuffer["uv_deriv"][covered].astype(np.float64) * style.uv_scale, texture.size, len(texture.levels)
    )
    level0 = np.floor(lod).astype(np.int64)
    level1 = np.minimum(level0 + 1, len(texture.levels) - 1)
    t = (lod - level0)[:, None]
    kinds = len(style.strokes)
    pixel_color = color[covered]
    pixel_margin = np.full(len(uv), np.inf)
    for app in style.applications:
        active = lit < app.end
        pixel_margin = np.minimum(pixel_margin, np.abs(lit - app.end))
        uv_k = (uv[:, ::-1] if app.swap else uv) + np.asarray(app.offset, dtype=np.float64)
        results = []
        for level in (level0, level1):
            result = np.ones((len(uv), 3))
            for lvl in range(len(texture.levels)):
                mask = active & (level == lvl)
                if not np.any(mask):
                    continue
                result[mask] = level_stroke(
                    texture, singles, lvl, uv_k[mask], lit[mask], app.start, app.end, style.ink, kinds
                )
                lookup = bilinear_level(texture.levels[lvl].astype(np.float64), uv_k[mask])
                threshold = app.start + lookup[:, 2] * (app.end - app.start)
                near = np.minimum(np.abs(lookup[:, 3] - STENCIL_MIN), np.abs(lit[mask] - threshold))
                pixel_margin[mask] = np.minimum(pixel_margin[mask], near)
            results.append(result)
        pixel_color *= np.where(active[:, None], mix(results[0], results[1], t), 1.0)
    color[covered] = pixel_color
    intensity[covered] = lit
    margin[covered] = pixel_margin
    if return_margin:
        return color, intensity, margin
    return color
