"""What both hatching twins share: the lit surface of the covered pixels (glsl main())."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vkhatch.model.light import Lighting
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.lighting import unclamped_light_surface, view_position
from vkhatch.reference.sampling import across_lod
from vkhatch.reference.surface_uv import Layer, surface_layers


@dataclass
class Surface:
    covered: np.ndarray  # (H, W) bool
    intensity: np.ndarray  # (N,) for the covered pixels, in row-major order, clamped to [0, 1]
    highlight: np.ndarray  # (N,) clamped to [0, 1]
    unclamped: tuple[np.ndarray, np.ndarray]  # intensity and highlight before clamping: for decision margins
    tone: np.ndarray  # (N, 3) surface colour under the strokes
    light_color: np.ndarray  # (N, 3) colour of light strokes
    layers: list[Layer]  # the style's parametrizations (reference/surface_uv.py), each with its weight


def lit_surface(gbuffer: dict[str, np.ndarray], style: HatchingStyle, lighting: Lighting) -> Surface:
    normal = gbuffer["normal"].astype(np.float64)
    height, width = normal.shape[:2]
    covered = normal[..., 3] > 0.5
    rows, cols = np.nonzero(covered)
    depth = gbuffer["depth"][..., 0].astype(np.float64)[covered]
    positions = view_position(
        np.stack([cols, rows], axis=1).astype(np.float64), (width, height), depth, lighting.view_tan
    )
    unclamped = unclamped_light_surface(normal[covered, :3], positions, style.ambient, lighting)
    intensity, highlight = (np.clip(v, 0.0, 1.0) for v in unclamped)
    if style.colours.surface == "base":
        tone = gbuffer["base_color"][covered, :3].astype(np.float64) / 255.0
    else:
        tone = np.broadcast_to(np.asarray(style.colours.paper, dtype=np.float64), (len(rows), 3)).copy()
    if style.colours.stroke_colors == "shades":
        light_color = tone * (1.0 - style.colours.light_shade) + style.colours.light_shade
    else:
        light_color = np.broadcast_to(np.asarray(style.highlights.colour, dtype=np.float64), tone.shape)
    return Surface(
        covered=covered,
        intensity=intensity,
        highlight=highlight,
        unclamped=unclamped,
        tone=tone,
        light_color=light_color,
        layers=surface_layers(gbuffer, covered, style.uv, style.uv_scale),
    )


@dataclass
class LayerPixels:
    """One parametrization's inputs at the pixels it draws (weight not 0: the shaders skip the rest)."""

    intensity: np.ndarray  # (M,)
    highlight: np.ndarray  # (M,)
    unclamped: tuple[np.ndarray, np.ndarray]
    tone: np.ndarray  # (M, 3)
    light_color: np.ndarray  # (M, 3)
    uv: np.ndarray  # (M, 2)
    lods: tuple[np.ndarray, np.ndarray]  # level of detail of unswapped and of swapped applications
    deriv: np.ndarray  # (M, 4) the render pixel's scaled dUV/dx, dUV/dy (zeros for the projections)


def blend_layers(
    style: HatchingStyle, surface: Surface, texture, draw, return_margin: bool, footprint_scale: float = 1.0
):
    """The hatching passes' main(): `draw(LayerPixels) -> (colour (M, 3), margin (M,))` over
    each parametrization, blended by the weights; then `finish`. Strokes run along the
    texture's u: each application's level of detail comes from the rate across its strokes
    (v's unswapped, u's swapped); with supersampling, that of the output pixel
    (`footprint_scale` times the render pixel's rate)."""
    pixel_color = np.zeros_like(surface.tone)
    margin = np.full(len(surface.intensity), np.inf)
    for layer in surface.layers:
        drawn = layer.weight != 0.0
        lods = tuple(
            across_lod(layer.rate[drawn, i] * footprint_scale, texture.size, len(texture.levels)) for i in (0, 1)
        )
        deriv = np.zeros((int(drawn.sum()), 4)) if layer.deriv is None else layer.deriv[drawn]
        pixels = LayerPixels(
            intensity=surface.intensity[drawn],
            highlight=surface.highlight[drawn],
            unclamped=tuple(v[drawn] for v in surface.unclamped),
            tone=surface.tone[drawn],
            light_color=surface.light_color[drawn],
            uv=layer.uv[drawn],
            lods=lods,
            deriv=deriv,
        )
        color, layer_margin = draw(pixels)
        pixel_color[drawn] += layer.weight[drawn, None] * color
        margin[drawn] = np.minimum(margin[drawn], layer_margin)
    return finish(style.colours.paper, surface, pixel_color, margin, return_margin)


def finish(paper, surface: Surface, pixel_color: np.ndarray, margin: np.ndarray, return_margin: bool):
    """The whole picture: paper off the mesh, the shaded pixels on it; with `return_margin`,
    also the intensity (NaN off the mesh) and the decision margins (inf off the mesh)."""
    height, width = surface.covered.shape
    color = np.broadcast_to(np.asarray(paper, dtype=np.float64), (height, width, 3)).copy()
    color[surface.covered] = pixel_color
    if not return_margin:
        return color
    intensity = np.full((height, width), np.nan)
    intensity[surface.covered] = surface.intensity
    full_margin = np.full((height, width), np.inf)
    full_margin[surface.covered] = margin
    return color, intensity, full_margin


def _distance(value: np.ndarray, bound) -> np.ndarray:
    """How far `highlight > bound` is from flipping. Against a bound of exactly 0 only the
    sign matters, and float32 keeps it (the highlight is a product of positive terms)
    unless the value underflows: so it is far unless tiny enough to flush to zero."""
    bound = np.broadcast_to(np.asarray(bound, dtype=np.float64), np.shape(value))
    distance = np.abs(value - bound)
    sign_only = bound == 0.0
    return np.where(sign_only, np.where((value == 0.0) | (value > 1e-30), np.inf, 0.0), distance)


def decision_margins(style, lit, highlight, end, threshold, dark_here, light_here) -> np.ndarray:
    """The smallest distance from flipping of the comparisons one application makes.
    lit, highlight: the values before clamping (Surface.unclamped): a bound b lies in [0, 1],
    where clamping changes no decision (clamp(x) < b exactly when x < b for b > 0, and
    clamp(x) > b exactly when x > b for b < 1; the other two never hold in either precision)."""
    margin = np.full(len(lit), np.inf)
    if style.hatching.dark_strokes:
        margin = np.minimum(margin, np.abs(lit - end))
        if threshold is not None:
            margin = np.minimum(margin, np.where(dark_here, np.abs(lit - threshold), np.inf))
    if style.highlights.draw:
        margin = np.minimum(margin, _distance(highlight, 1.0 - end))
        if threshold is not None:
            margin = np.minimum(margin, np.where(light_here, _distance(highlight, 1.0 - threshold), np.inf))
    return margin
