"""Tone fidelity: how dark the hatching draws a surface of known intensity.

On a camera-facing plane (a synthetic G-buffer: constant normal, UVs ramping at exactly
`density` level-0 texels per pixel) lit by one light along the normal with ambient 0, the
intensity is the light's strength I. The *tone* is the mean output luminance over whole
texture tiles divided by the paper's luminance; a style's target is
``tone_floor + (1 - tone_floor) * g(I)`` with ``g(I) = I`` (``tone_curve = "linear"``) or
``I ** gamma`` (a number). Used by tests/test_tone.py, tools/tone_figure.py and docs/styles.md (Tone).

Whole tiles: a tile spans ``texture_size / density`` pixels; the plane is one tile (at 0.5
and 1 texel per pixel for a 512-texel texture: 1024 and 512 pixels a side) or 256 pixels
holding a whole number of tiles. It is a mosaic of square blocks, each an exact ramp at
the density shifted by its own fraction of a texel (see `plane_gbuffer`); a plane too small
for whole tiles (a fixed `edge`, or beyond `MAX_EDGE`) spreads its blocks' origins evenly
over one tile: a stratified sample of it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from vkhatch.model.style import HatchingStyle
from vkhatch.model.tone import LUMINANCE, target_tone
from vkhatch.rendering.renderer import Renderer

__all__ = [
    "DENSITIES",
    "INTENSITIES",
    "ToneReport",
    "measure_tones",
    "plane_gbuffer",
    "tone_report",
]

#: Level-0 texels per pixel the tone is measured at.
DENSITIES = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
#: Intensities measured: 0, 0.05, ..., 1.
INTENSITIES = np.linspace(0.0, 1.0, 21)
#: Edge (pixels) of the measured plane: a whole tile, but at least MIN_EDGE (whole tiles
#: a whole number of times) and at most MAX_EDGE (beyond, blocks sample one tile).
MIN_EDGE = 256
MAX_EDGE = 1024
#: Block edge (pixels) of the mosaic.
BLOCK = 32


def plane_gbuffer(texture_size: int, uv_scale: float, density: float, edge: int = MAX_EDGE) -> dict:
    """An `edge`-pixel camera-facing plane at `density` level-0 texels per pixel: G-buffer
    channels for `Renderer.load_gbuffer`. It is a mosaic of `BLOCK`-pixel ramps, each at the
    density, whose origins cover whole tiles where a whole number of tiles fits the edge and
    are otherwise spread evenly over one tile (see the module docstring). Each block is
    shifted by its own fraction of a texel of the level sampled, so the pixels meet the
    texels at every phase, as on a mesh (pixel centres on texel centres would draw each
    stroke's texels unfiltered: darker than anywhere else)."""
    tile = texture_size / density  # pixels per tile
    step = density / (texture_size * uv_scale)  # UV per pixel
    ys, xs = np.mgrid[0:edge, 0:edge].astype(np.float64)
    blocks = edge // BLOCK
    by, bx = ys // BLOCK, xs // BLOCK
    if edge % tile == 0:
        origin = BLOCK * step  # contiguous: the blocks cover edge / tile tiles a side
    else:
        origin = 1.0 / (blocks * uv_scale)  # block origins spread evenly over the tile
    index = by * blocks + bx
    texel = max(1.0, 2.0 ** math.floor(math.log2(density))) / (texture_size * uv_scale)  # of the level sampled
    phase_u = (index * 0.6180339887) % 1.0 * texel
    phase_v = (index * 0.7548776662 + 0.5) % 1.0 * texel
    u = bx * origin + phase_u + (xs - bx * BLOCK + 0.5) * step
    v = by * origin + phase_v + (ys - by * BLOCK + 0.5) * step
    normal = np.zeros((edge, edge, 4), np.float32)
    normal[..., 2] = normal[..., 3] = 1.0
    deriv = np.zeros((edge, edge, 4), np.float32)
    deriv[..., 0] = deriv[..., 3] = step
    return {
        "normal": normal,
        "uv": np.stack([u, v], axis=-1).astype(np.float32),
        "uv_deriv": deriv,
        "depth": np.ones((edge, edge, 1), np.float32),
    }


def _measured_style(style: HatchingStyle) -> HatchingStyle:
    """The style as measured: ambient 0 (the light alone sets the intensity), no outlines."""
    return dataclasses.replace(style, ambient=0.0, outline=False)


def plane_edge(texture_size: int, density: float, most: int = MAX_EDGE) -> int:
    """The plane's edge: one whole tile where it fits in `most` pixels, else `most`."""
    return int(min(most, max(MIN_EDGE, texture_size / density)))


def measure_tones(
    style: HatchingStyle,
    densities=DENSITIES,
    intensities=INTENSITIES,
    context=None,
    edge: int | None = None,
    most: int = MAX_EDGE,
) -> np.ndarray:
    """Measured tone, (len(densities), len(intensities)): one renderer per plane size, one
    G-buffer per density, one frame per intensity (relighting re-runs the compute passes
    only). `edge`: a fixed plane size instead of whole tiles (`plane_edge`); `most`: the
    largest plane (smaller is faster, and samples the sparser densities' tiles)."""
    style = _measured_style(style)
    paper = float(np.dot(style.colours.paper, LUMINANCE))
    out = np.zeros((len(densities), len(intensities)))
    edges = [edge or plane_edge(style.texture.size, density, most) for density in densities]
    for size in sorted(set(edges)):
        with Renderer((size, size), context=context, style=style) as renderer:
            for row, density in enumerate(densities):
                if edges[row] != size:
                    continue
                renderer.load_gbuffer(plane_gbuffer(style.texture.size, style.uv_scale, density, size))
                for col, intensity in enumerate(intensities):
                    renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, float(intensity), 0, 0, 0, 0]]))
                    picture = renderer.render().astype(np.float64) / 255.0
                    out[row, col] = float(np.tensordot(picture, LUMINANCE, axes=([-1], [0])).mean()) / paper
    return out


@dataclass(frozen=True)
class ToneReport:
    """Measured tones against the style's target: errors per density, over all intensities."""

    densities: tuple[float, ...]
    intensities: np.ndarray
    measured: np.ndarray  # (densities, intensities)
    target: np.ndarray  # (intensities,)

    @property
    def mae(self) -> np.ndarray:
        return np.abs(self.measured - self.target).mean(axis=1)

    @property
    def max_error(self) -> np.ndarray:
        return np.abs(self.measured - self.target).max(axis=1)

    @property
    def darkest(self) -> np.ndarray:
        return self.measured.min(axis=1)

    @property
    def monotone(self) -> np.ndarray:
        """Per density: tone never falls as the intensity rises (by more than 8-bit rounding)."""
        return (np.diff(self.measured, axis=1) >= -1.0 / 255).all(axis=1)


def tone_report(
    style: HatchingStyle, densities=DENSITIES, intensities=INTENSITIES, context=None, most: int = MAX_EDGE
) -> ToneReport:
    """Measure the style at every density and compare with its target curve."""
    measured = measure_tones(style, densities, intensities, context, most=most)
    return ToneReport(tuple(densities), np.asarray(intensities), measured, target_tone(style, intensities))
