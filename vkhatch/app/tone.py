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

The blocks are shifted by fractions of a texel spread over [0, 1)^2, so the tone measured is
averaged over the sub-texel phases at which the pixels meet the texels. `phase` puts the
whole plane at one phase instead (`PHASES`: on texel centres and on texel corners), where
the thresholds, placed for the filtered profile averaged over phases, err more (`phase_report`,
`lod_sweep`; docs/styles.md, Tone).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vkhatch.model.effects import MAGNIFY_LEVELS
from vkhatch.model.style import Application, HatchingStyle
from vkhatch.model.tone import LUMINANCE, target_tone
from vkhatch.rendering.renderer import Renderer
from vkhatch.textures.stroke_profile import cross_widths

__all__ = [
    "DENSITIES",
    "GRID_PHASES",
    "INTENSITIES",
    "LOD_LEVELS",
    "MAGNIFIED",
    "PHASES",
    "PhaseReport",
    "ToneReport",
    "lod_steps",
    "lod_sweep",
    "measure_phase_tones",
    "measure_stroke_widths",
    "measure_tones",
    "phase_report",
    "plane_gbuffer",
    "stroke_widths",
    "tone_report",
]

#: Level-0 texels per pixel the tone is measured at.
DENSITIES = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
#: Magnified densities (a level-0 texel covers 2 to 50 pixels: the levels below 0).
MAGNIFIED = (0.02, 0.05, 0.1, 0.25)
#: Intensities measured: 0, 0.05, ..., 1.
INTENSITIES = np.linspace(0.0, 1.0, 21)
#: Edge (pixels) of the measured plane: a whole tile, but at least MIN_EDGE (whole tiles
#: a whole number of times) and at most MAX_EDGE (beyond, blocks sample one tile).
MIN_EDGE = 256
MAX_EDGE = 1024
#: Block edge (pixels) of the mosaic.
BLOCK = 32
#: The two sub-texel phases the tone is also measured at, the whole plane at one (`phase`):
#: pixel centres on texel centres (0, 0), where bilinear filtering reads one texel, and on
#: texel corners (1/2, 1/2), where it weighs four alike (docs/styles.md, Tone).
PHASES = ((0.0, 0.0), (0.5, 0.5))
#: A finer set: (u, v) in quarters of a texel of the level sampled, 16 in all.
GRID_PHASES = tuple((i / 4, j / 4) for i in range(4) for j in range(4))
#: The level-of-detail sweep (`lod_sweep`): levels 0 to 4 in tenths (2**level texels per
#: pixel), three intensities, a 128-pixel plane (a stratified sample of the coarser tiles).
LOD_LEVELS = tuple(round(0.1 * k, 1) for k in range(41))
LOD_INTENSITIES = (0.15, 0.45, 0.75)
LOD_EDGE = 128
#: The largest frame edge (pixels) the planes of one size are drawn side by side in, each
#: measured on its own pixels (`side_by_side`): fewer, larger frames than one per plane.
MOSAIC_EDGE = 1024


def plane_gbuffer(
    texture_size: int, uv_scale: float, density: float, edge: int = MAX_EDGE, phase: Sequence[float] | None = None
) -> dict:
    """An `edge`-pixel camera-facing plane at `density` level-0 texels per pixel: G-buffer
    channels for `Renderer.load_gbuffer`. It is a mosaic of `BLOCK`-pixel ramps, each at the
    density, whose origins cover whole tiles where a whole number of tiles fits the edge and
    are otherwise spread evenly over one tile (see the module docstring). Each block is
    shifted by its own fraction of a texel of the level sampled, so the pixels meet the
    texels at every phase, as on a mesh: the tone measured is the average over phases.

    `phase` = (u, v), fractions of a texel of the level sampled: every block shifted by
    that same fraction instead, so that the whole plane meets the texels at one phase
    (pixel centres sit at `phase + (x + 0.5) * density / 2**level` texels of that level;
    (0, 0) at a power-of-two density puts them on texel centres, which reads each stroke's
    texels unfiltered). The blocks' origins stay on whole texels of the level sampled where
    they are spread (`texture_size / blocks` texels apart: a multiple of its texel for every
    preset)."""
    tile = texture_size / density  # pixels per tile
    step = density / (texture_size * uv_scale)  # UV per pixel
    ys, xs = np.mgrid[0:edge, 0:edge].astype(np.float64)
    blocks = edge // BLOCK
    by, bx = ys // BLOCK, xs // BLOCK
    # The level sampled (the finer of the two around the level of detail): below level 0
    # (magnified) level 0 at 2^-level times the frequency, whose tile is 2^level of level 0's.
    level = max(math.floor(math.log2(density)), -MAGNIFY_LEVELS)
    index = by * blocks + bx
    texel = 2.0**level / (texture_size * uv_scale)  # of the level sampled
    if level < 0:
        # Magnified: the two levels sampled repeat at different periods (level and level + 1
        # tiles), so a grid of origins would put blocks on the same place of the finer one:
        # origins on whole texels of the finer level spread by an R2 sequence over a tile of
        # the coarser one (2 texture_size texels of the finer: evenly over both tiles).
        span = 2 * texture_size
        origin_u = np.floor((index * 0.7548776662 + 0.5) % 1.0 * span) * texel
        origin_v = np.floor((index * 0.5698402910 + 0.5) % 1.0 * span) * texel
    elif edge % tile == 0:
        origin_u, origin_v = bx * BLOCK * step, by * BLOCK * step  # contiguous: edge / tile tiles a side
    else:
        origin = 1.0 / (blocks * uv_scale)  # block origins spread evenly over the tile
        origin_u, origin_v = bx * origin, by * origin
    if phase is None:
        phase_u = (index * 0.6180339887) % 1.0 * texel
        phase_v = (index * 0.7548776662 + 0.5) % 1.0 * texel
    else:
        phase_u, phase_v = phase[0] * texel, phase[1] * texel
    u = origin_u + phase_u + (xs - bx * BLOCK + 0.5) * step
    v = origin_v + phase_v + (ys - by * BLOCK + 0.5) * step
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
    phase: Sequence[float] | None = None,
) -> np.ndarray:
    """Measured tone, (len(densities), len(intensities)): the planes of one size side by side
    in frames of at most MOSAIC_EDGE a side (`side_by_side`), one renderer and G-buffer per
    frame, one picture per intensity (relighting re-runs the compute passes only). `edge`: a
    fixed plane size instead of whole tiles (`plane_edge`); `most`: the largest plane
    (smaller is faster, and samples the sparser densities' tiles); `phase`: the whole plane
    at one sub-texel phase (`plane_gbuffer`), not averaged over phases."""
    return _measure(style, densities, intensities, context, edge, most, [phase])[0]


def measure_phase_tones(
    style: HatchingStyle,
    densities=DENSITIES,
    intensities=INTENSITIES,
    phases: Sequence[Sequence[float]] = PHASES,
    context=None,
    edge: int | None = None,
    most: int = MAX_EDGE,
) -> np.ndarray:
    """Measured tone with the whole plane at each phase (None: the mosaic, averaged over
    phases), (len(phases), len(densities), len(intensities)); as `measure_tones` otherwise."""
    return _measure(style, densities, intensities, context, edge, most, list(phases))


def _measure(style, densities, intensities, context, edge, most, phases) -> np.ndarray:
    style = _measured_style(style)
    paper = float(np.dot(style.colours.paper, LUMINANCE))
    out = np.zeros((len(phases), len(densities), len(intensities)))
    edges = [edge or plane_edge(style.texture.size, density, most) for density in densities]
    for size in sorted(set(edges)):
        planes = [(row, index) for row, density in enumerate(densities) if edges[row] == size
                  for index in range(len(phases))]  # fmt: skip
        across = max(1, MOSAIC_EDGE // size)
        for start in range(0, len(planes), across * across):
            frame = planes[start : start + across * across]
            columns = min(len(frame), across)
            gbuffers = [plane_gbuffer(style.texture.size, style.uv_scale, densities[row], size, phases[index])
                        for row, index in frame]  # fmt: skip
            with Renderer((columns * size, -(-len(frame) // columns) * size), context=context, style=style) as renderer:
                renderer.load_gbuffer(side_by_side(gbuffers, columns))
                for col, intensity in enumerate(intensities):
                    renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, float(intensity), 0, 0, 0, 0]]))
                    picture = renderer.render()
                    for k, (row, index) in enumerate(frame):
                        y, x = (k // columns) * size, (k % columns) * size
                        out[index, row, col] = _tone(picture[y : y + size, x : x + size], paper)
    return out


def side_by_side(gbuffers: Sequence[dict], columns: int) -> dict:
    """Equal-sized G-buffers in rows of `columns`, a frame of them (a short last row is padded
    with uncovered pixels): the passes work per pixel, so each plane draws as it does alone."""
    rows = -(-len(gbuffers) // columns)
    padding = [{name: np.zeros_like(array) for name, array in gbuffers[0].items()}] * (rows * columns - len(gbuffers))
    cells = [*gbuffers, *padding]
    return {
        name: np.concatenate(
            [np.concatenate([g[name] for g in cells[r * columns : (r + 1) * columns]], axis=1) for r in range(rows)]
        )
        for name in gbuffers[0]
    }


def _tone(picture: np.ndarray, paper: float) -> float:
    """Mean luminance of an RGB uint8 picture over the paper's."""
    luminance = np.tensordot(picture.astype(np.float64) / 255.0, LUMINANCE, axes=([-1], [0]))
    return float(luminance.mean()) / paper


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


@dataclass(frozen=True)
class PhaseReport:
    """Measured tones with the whole plane at each of several phases, against the target:
    per density, the worst phase's errors."""

    densities: tuple[float, ...]
    intensities: np.ndarray
    phases: tuple[tuple[float, float], ...]
    measured: np.ndarray  # (phases, densities, intensities)
    target: np.ndarray  # (intensities,)

    @property
    def errors(self) -> np.ndarray:
        return np.abs(self.measured - self.target)

    @property
    def max_error(self) -> np.ndarray:
        """Per density: the largest error over the intensities, at the worst phase."""
        return self.errors.max(axis=(0, 2))

    @property
    def mae(self) -> np.ndarray:
        """Per density: the mean absolute error over the intensities, at the worst phase."""
        return self.errors.mean(axis=2).max(axis=0)

    @property
    def worst_phase(self) -> list[tuple[float, float]]:
        """Per density: the phase of the largest error."""
        return [self.phases[i] for i in self.errors.max(axis=2).argmax(axis=0)]


def phase_report(
    style: HatchingStyle, densities=DENSITIES, intensities=INTENSITIES, phases=PHASES, context=None,
    most: int = MAX_EDGE,
) -> PhaseReport:  # fmt: skip
    """Measure the style with the plane at each phase and compare with its target curve."""
    measured = measure_phase_tones(style, densities, intensities, phases, context, most=most)
    return PhaseReport(tuple(densities), np.asarray(intensities), tuple(phases), measured,
                       target_tone(style, intensities))  # fmt: skip


def lod_sweep(style: HatchingStyle, phases=(None, *PHASES), context=None) -> np.ndarray:
    """Measured tone over the level-of-detail sweep (LOD_LEVELS, LOD_INTENSITIES, a
    LOD_EDGE-pixel plane), (len(phases), len(LOD_LEVELS), len(LOD_INTENSITIES)), per phase:
    None for the mosaic (averaged over phases), else the whole plane at that phase."""
    densities = 2.0 ** np.array(LOD_LEVELS)
    return measure_phase_tones(style, densities, LOD_INTENSITIES, phases, context, edge=LOD_EDGE)


def lod_steps(tones: np.ndarray) -> np.ndarray:
    """Per phase of a `lod_sweep`, the largest change of tone from one tenth of a level to
    the next. At one phase the tone moves most where the level crosses an integer: there the
    pixels meet that level's texels at the phase, between integers at a spread of phases."""
    return np.abs(np.diff(tones, axis=1)).max(axis=(1, 2))


# -- stroke width on screen ----------------------------------------------------------------------

#: The stroke-width plane (pixels a side) and the intensity it is lit at: half the strokes drawn.
WIDTH_EDGE = 256
WIDTH_INTENSITY = 0.5


def ramp_gbuffer(texture_size: int, uv_scale: float, density: float, edge: int = WIDTH_EDGE) -> dict:
    """An `edge`-pixel camera-facing plane, one contiguous ramp at `density` level-0 texels
    per pixel (no mosaic: strokes are not cut at block borders), its origin off the texels."""
    step = density / (texture_size * uv_scale)
    ys, xs = np.mgrid[0:edge, 0:edge].astype(np.float64)
    normal = np.zeros((edge, edge, 4), np.float32)
    normal[..., 2] = normal[..., 3] = 1.0
    uv = np.stack([(xs + 0.5) * step + 0.137, (ys + 0.5) * step + 0.291], axis=-1)
    deriv = np.zeros((edge, edge, 4), np.float32)
    deriv[..., 0] = deriv[..., 3] = step
    return {
        "normal": normal,
        "uv": uv.astype(np.float32),
        "uv_deriv": deriv,
        "depth": np.ones((edge, edge, 1), np.float32),
    }


def stroke_widths(picture: np.ndarray, paper: float) -> np.ndarray:
    """Drawn widths (pixels) of the horizontal strokes' cross-sections down the columns of an
    RGB picture in [0, 1] on paper of luminance `paper`: the full width at half ink of each
    (vkhatch.textures.stroke_profile.cross_widths, ink = 1 - luminance / paper)."""
    luminance = np.tensordot(picture[..., :3], LUMINANCE, axes=([-1], [0])) / paper
    return cross_widths(np.clip(1.0 - luminance, 0.0, None))


def width_style(style: HatchingStyle) -> HatchingStyle:
    """The style as its strokes' width is measured: one unswapped application over the whole
    tone (horizontal strokes, its texture and single strokes), ambient 0, no outlines."""
    return dataclasses.replace(_measured_style(style), applications=(Application(0.0, 1.0),))


def measure_stroke_widths(style: HatchingStyle, densities, context=None, edge: int = WIDTH_EDGE) -> np.ndarray:
    """Mean drawn width (pixels, `stroke_widths`) of the style's strokes drawn on a ramp
    plane (`ramp_gbuffer`) at each density, lit at WIDTH_INTENSITY (`width_style`)."""
    style = width_style(style)
    paper = float(np.dot(style.colours.paper, LUMINANCE))
    widths = []
    with Renderer((edge, edge), context=context, style=style) as renderer:
        for density in densities:
            renderer.load_gbuffer(ramp_gbuffer(style.texture.size, style.uv_scale, density, edge))
            renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, WIDTH_INTENSITY, 0, 0, 0, 0]]))
            drawn = stroke_widths(renderer.render().astype(np.float64) / 255.0, paper)
            widths.append(float(drawn.mean()) if len(drawn) else math.inf)
    return np.array(widths)
