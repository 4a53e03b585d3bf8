"""Twin of glsl/lookup_hatch.comp: the stroke-lookup scheme, in float64."""

from __future__ import annotations

import numpy as np

from vkhatch.model.light import Lighting
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.sampling import bilinear_level, level_uv, mix
from vkhatch.reference.surface import LayerPixels, blend_layers, decision_margins, lit_surface
from vkhatch.textures.stroke_lookup import STENCIL_MIN


def single_stroke(data: np.ndarray, st: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """Bilinear read of single strokes (K, H, W, 3), float64 in [0, 1], at lookups st (N, 2); white outside."""
    _, height, width, _ = data.shape
    p = st * np.array([width, height]) - 0.5
    cell = np.floor(p)
    f = p - cell
    i = cell.astype(np.int64)
    corners = []
    for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
        x, y = i[:, 0] + dx, i[:, 1] + dy
        inside = (x >= 0) & (x < width) & (y >= 0) & (y < height)
        texel = np.ones((len(st), 3))
        texel[inside] = data[kind[inside], y[inside], x[inside]]
        corners.append(texel)
    fx, fy = f[:, :1], f[:, 1:]
    return mix(mix(corners[0], corners[1], fx), mix(corners[2], corners[3], fx), fy)


def level_stroke(levels, index, singles, uv, lit, highlight, unclamped, app, style: HatchingStyle):
    """What one application draws at one level (`levels`: its lookup texels in float64,
    `index`: its index texels, `singles`: float64 single strokes; `unclamped`: intensity and
    highlight before clamping, for the margins): (dark factor (N, 3), light coverage (N,),
    decision margin (N,))."""
    size = levels.shape[0]
    lookup = bilinear_level(levels, uv)
    stencil = lookup[:, 3] > STENCIL_MIN
    threshold = app.start + lookup[:, 2] * (app.end - app.start)
    dark = stencil & style.hatching.dark_strokes & (lit < threshold)
    light = stencil & style.highlights.draw & (highlight > 1.0 - threshold)
    everywhere = np.ones(len(uv), bool)
    margin = np.minimum(
        np.abs(lookup[:, 3] - STENCIL_MIN),
        decision_margins(style, *unclamped, app.end, threshold, everywhere, everywhere),
    )
    factor = np.ones((len(uv), 3))
    coverage = np.zeros(len(uv))
    drawn = dark | light
    if np.any(drawn):
        texel = np.floor((uv[drawn] - np.floor(uv[drawn])) * size).astype(np.int64) & (size - 1)
        kind = np.minimum(index[texel[:, 1], texel[:, 0]].astype(np.int64), len(style.hatching.strokes) - 1)
        stroke = single_stroke(singles, (lookup[drawn, :2] - 0.25) * 2.0, kind)
        cov = 1.0 - stroke.mean(axis=1)
        if style.colours.stroke_colors == "shades":
            dark_factor = mix(1.0, style.colours.dark_shade, cov)[:, None] * np.ones(3)
        else:
            dark_factor = mix(np.ones(3), np.asarray(style.colours.ink, dtype=np.float64), 1.0 - stroke)
        factor[drawn] = np.where(dark[drawn][:, None], dark_factor, 1.0)
        coverage[drawn] = np.where(light[drawn], cov, 0.0)
    return factor, coverage, margin


def lookup_hatch(
    gbuffer: dict[str, np.ndarray],
    texture,
    singles: np.ndarray,
    style: HatchingStyle,
    lighting: Lighting,
    return_margin: bool = False,
    footprint_scale: float = 1.0,
):
    """The stroke-lookup picture as float64 RGB (H, W, 3) in [0, 1].

    texture: a StrokeLookupTexture; singles: (K, H, W, 3) uint8 single strokes (kind k = layer k).
    With `return_margin`, also the intensity (NaN off the mesh) and per pixel the smallest
    distance of any comparison the shader makes (intensity or highlight vs threshold,
    stencil vs STENCIL_MIN) from flipping. `footprint_scale`: the supersampling factor the
    level of detail is chosen for.
    """
    surface = lit_surface(gbuffer, style, lighting)
    levels = [level.astype(np.float64) for level in texture.levels]  # converted once per picture
    strokes = singles.astype(np.float64) / 255.0

    def draw(pixels: LayerPixels):
        return _lookup_layer(pixels, levels, strokes, texture, style)

    return blend_layers(style, surface, texture, draw, return_margin, footprint_scale)


def _lookup_layer(pixels: LayerPixels, levels, strokes, texture, style: HatchingStyle):
    """Every application over one parametrization: (colour (M, 3), margin (M,))."""
    lit, highlight, uv = pixels.intensity, pixels.highlight, pixels.uv
    pixel_color = pixels.tone.copy()
    margin = np.full(len(lit), np.inf)
    for app in style.tone.applications:
        active = (style.hatching.dark_strokes & (lit < app.end)) | (style.highlights.draw & (highlight > 1.0 - app.end))
        margin = np.minimum(margin, decision_margins(style, *pixels.unclamped, app.end, None, None, None))
        uv_k = uv[:, ::-1] if app.swap else uv  # the offset is added where a level is read (level_uv)
        lod = pixels.lods[1 if app.swap else 0]
        level0 = np.floor(lod).astype(np.int64)
        level1 = np.minimum(level0 + 1, len(texture.levels) - 1)
        t = lod - level0
        per_level = []
        for level in (level0, level1):
            factor, coverage = np.ones((len(lit), 3)), np.zeros(len(lit))
            # Below level 0 (magnified): level 0 at 2, 4, ... times the frequency (level_uv).
            for lvl in np.unique(level[active]).tolist():
                mask = active & (level == lvl)
                stored = max(lvl, 0)
                unclamped = tuple(v[mask] for v in pixels.unclamped)
                f, c, m = level_stroke(
                    levels[stored], texture.index_levels[stored], strokes, level_uv(uv_k[mask], app.offset, lvl),
                    lit[mask], highlight[mask], unclamped, app, style,
                )  # fmt: skip
                factor[mask], coverage[mask] = f, c
                margin[mask] = np.minimum(margin[mask], m)
            per_level.append((factor, coverage))
        factor = mix(per_level[0][0], per_level[1][0], t[:, None])
        coverage = mix(per_level[0][1], per_level[1][1], t)
        mixed = mix(pixel_color * factor, pixels.light_color, coverage[:, None])
        pixel_color = np.where(active[:, None], mixed, pixel_color)
    return pixel_color, margin
