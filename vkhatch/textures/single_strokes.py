"""Single-stroke textures: the look of one stroke, fetched through a stroke-lookup texture.

Buchin & Walther ("Varying The Line Style") draw each stroke of a
stroke-lookup texture (:mod:`vkhatch.textures.stroke_lookup`) with a
single-stroke texture chosen at run time. A single stroke here is a
``(32, 128, 3)`` uint8 RGB image on white (255: no ink): rows run across the
stroke (``t``), columns along it (``s``); pixel ``(row, col)`` sits at
``(s, t) = ((col + 0.5) / 128, (row + 0.5) / 32)``. The renderer multiplies
the paper colour by the stroke's RGB at the (bilinear) lookup and treats
everything outside ``s, t in [0, 1]`` as white, so every stroke fades to
white at its border (the outermost pixel row and column are white; the ink
keeps one to two pixels off the edges). The nominal stroke band is the whole
``t`` range, so ink may fill most of the height.

The built-in strokes are procedural and deterministic (fixed internal
seeds), drawn at 4x4 supersampling for smooth edges:

* ``short_pencil``: a soft, grainy graphite line filling most of the band
  over part of the length (``s`` about 0.08 to 0.75), with light pressure
  variation;
* ``long_pencil``: the same graphite along nearly the whole length;
* ``tapered_ink``: solid dark ink, full width in the middle, tapering to
  points at both ends;
* ``dry_brush``: dark streaks along the length with bristle gaps and
  ragged, drying-out ends;
* ``dotted``: a row of six dots along the centre, taller than long;
* ``charcoal``: wide, soft, rough-edged, dark grey and grainy.

:func:`load_stroke_image` turns a user's image into a single stroke.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path

import numpy as np

from vkhatch.errors import InputError
from vkhatch.textures.image_file import read_image_file, unit_pixels
from vkhatch.textures.resample import resample

__all__ = ["SINGLE_STROKE_KINDS", "SINGLE_STROKE_SHAPE", "load_stroke_image", "single_stroke"]

#: Rows (across the stroke, ``t``) x columns (along it, ``s``).
SINGLE_STROKE_SHAPE = (32, 128)
#: A user's stroke image is resampled to SINGLE_STROKE_SHAPE; a larger side than this is refused
#: (resampling weights grow with the side, and huge images are more likely a mistake or a bomb).
MAX_STROKE_IMAGE_SIDE = 4096
#: The built-in strokes, in index order.
SINGLE_STROKE_KINDS = ("short_pencil", "long_pencil", "tapered_ink", "dry_brush", "dotted", "charcoal")

#: Supersampling factor per axis for anti-aliased edges.
_SS = 4
#: White pixels kept around every built-in stroke (hard guarantee on the outermost one).
_BORDER = 1


def single_stroke(kind: str) -> np.ndarray:
    """The built-in single stroke ``kind`` (one of :data:`SINGLE_STROKE_KINDS`).

    Returns a read-only ``(32, 128, 3)`` uint8 RGB array on white (cached:
    every call returns the same array).
    """
    if kind not in _DRAW:
        raise ValueError(f"unknown single stroke {kind!r}; known kinds: {', '.join(SINGLE_STROKE_KINDS)}")
    return _stroke_cached(kind)


@functools.cache
def _stroke_cached(kind: str) -> np.ndarray:
    rows, cols = SINGLE_STROKE_SHAPE
    # Supersampled coordinates in output pixels: x along (0..128), y across (0..32), y = 16 the centre.
    x = (np.arange(cols * _SS) + 0.5) / _SS
    y = (np.arange(rows * _SS) + 0.5) / _SS
    ink = _DRAW[kind](x[None, :], y[:, None], np.random.default_rng(_SEEDS[kind]))
    ink = np.clip(ink, 0.0, 1.0).reshape(rows, _SS, cols, _SS).mean(axis=(1, 3))
    ink[:_BORDER] = ink[-_BORDER:] = 0.0
    ink[:, :_BORDER] = ink[:, -_BORDER:] = 0.0
    grey = np.round(255.0 * (1.0 - ink)).astype(np.uint8)
    rgb = np.repeat(grey[..., None], 3, axis=-1)
    rgb.setflags(write=False)
    return rgb


# -- procedural helpers ----------------------------------------------------------------------------------------


def _noise(x: np.ndarray, y: np.ndarray, cell: tuple[float, float], rng: np.random.Generator) -> np.ndarray:
    """Smooth value noise in [0, 1] on a lattice of ``cell = (along, across)`` pixels."""
    cx, cy = cell
    gx, gy = x / cx, y / cy
    lattice = rng.random((int(np.ceil(gy.max())) + 2, int(np.ceil(gx.max())) + 2))
    ix, iy = np.floor(gx).astype(np.int64), np.floor(gy).astype(np.int64)
    fx, fy = gx - ix, gy - iy
    fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
    top = lattice[iy, ix] * (1 - fx) + lattice[iy, ix + 1] * fx
    bottom = lattice[iy + 1, ix] * (1 - fx) + lattice[iy + 1, ix + 1] * fx
    return top * (1 - fy) + bottom * fy


def _smoothstep(edge0: float, edge1: float, value: np.ndarray) -> np.ndarray:
    u = np.clip((value - edge0) / (edge1 - edge0), 0.0, 1.0)
    return u * u * (3 - 2 * u)


def _graphite(x: np.ndarray, y: np.ndarray, rng: np.random.Generator, strength: float) -> np.ndarray:
    """Paper grain for graphite: fine and streaky along the stroke; 1 = full ink."""
    fine = _noise(x, y, (1.3, 0.7), rng)
    streak = _noise(x, y, (14.0, 0.8), rng)
    grain = 0.4 * fine + 0.6 * streak
    return 1.0 - strength * _smoothstep(0.4, 0.7, grain)


def _pencil(
    x: np.ndarray, y: np.ndarray, rng: np.random.Generator, x0: float, x1: float, half: float, darkness: float
) -> np.ndarray:
    """A graphite line from ``x0`` to ``x1``: soft round ends, pressure variation, grain.

    Broad and dark enough that the two pencil strokes darken 0.31 of their band in the
    preset's ink: with the stencil gap's coverage, twelve applications then reach the
    light presets' darkest-tone goal (tests/test_tone.py)."""
    u = (x - x0) / (x1 - x0)
    wobble = 0.6 * np.sin(2 * np.pi * (0.7 * u + rng.random()))  # the hand's slight drift, pixels
    # Slightly fuller in the middle, narrowing towards the ends where the pencil lifts.
    half_w = half * (0.8 + 0.2 * np.sin(np.pi * np.clip(u, 0, 1))) * (0.55 + 0.45 * _smoothstep(0.0, 0.12, u))
    dy = np.abs(y - 16.0 - wobble)
    across = 1.0 - _smoothstep(half_w - 1.2, half_w + 0.8, dy)
    # The line lifts off at both ends (a little longer at the end: the stroke trails out).
    ends = _smoothstep(0.0, 0.06, u) * (1.0 - _smoothstep(0.9, 1.0, u))
    pressure = 0.85 + 0.15 * np.sin(2 * np.pi * (1.3 * u + rng.random())) * np.sin(np.pi * np.clip(u, 0, 1))
    core = 0.85 + 0.15 * (1.0 - dy / np.maximum(half_w, 1e-6)).clip(0, 1)  # darker along the middle
    return darkness * across * ends * pressure * core * _graphite(x, y, rng, 0.35)


def _short_pencil(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return _pencil(x, y, rng, 0.08 * 128, 0.75 * 128, 13.5, 1.0)


def _long_pencil(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return _pencil(x, y, rng, 4.0, 124.0, 13.5, 1.0)


def _tapered_ink(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Solid black ink: a full lens with pointed ends, nearly the full height over most of
    its length (it darkens 0.64 of its band, so ink reaches its darkest-tone goal)."""
    x0, x1 = 3.0, 125.0
    u = np.clip((x - x0) / (x1 - x0), 0.0, 1.0)
    half_w = 14.5 * np.sin(np.pi * u) ** 0.55
    bend = 1.0 * np.sin(np.pi * u)  # a slight arc, as a pen stroke swings
    inside = np.abs(y - 16.0 + bend) < half_w
    return 1.0 * inside


def _dry_brush(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Bristle streaks: ink thins out along the stroke into gaps; ragged start and end."""
    x0, x1 = 5.0, 123.0
    # Per row (bristle), its own start and end: ragged ends.
    start = x0 + 7.0 * _noise(np.zeros_like(y), y, (1.0, 2.2), rng)
    end = x1 - 16.0 * _noise(np.zeros_like(y), y, (1.0, 1.7), rng)
    u = (x - start) / (end - start)
    along = _smoothstep(0.0, 0.04, u) * (1.0 - _smoothstep(0.93, 1.0, u))
    # Bristles: noise stretched along the stroke; the brush dries out towards the end.
    bristle = _noise(x, y, (22.0, 1.6), rng) * 0.7 + _noise(x, y, (5.0, 2.5), rng) * 0.3
    dry = 0.3 + 0.3 * np.clip(u, 0, 1) ** 1.5
    streaks = _smoothstep(dry - 0.06, dry + 0.06, bristle)
    edge = 1.0 - _smoothstep(11.0, 14.0, np.abs(y - 16.0))
    return 0.95 * along * streaks * edge


def _dotted(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A row of dots along the centre line, taller than long (on screen the stroke is
    stretched along its length, and this fills 0.47 of the band: dots reach their
    darkest-tone goal)."""
    n_dots, along, across = 6, 9.0, 12.0
    centres = (np.arange(n_dots) + 0.5) * 128.0 / n_dots
    dist = np.min(np.hypot((x[..., None] - centres) / along, ((y - 16.0) / across)[..., None]), axis=-1)
    return 0.95 * (dist < 1.0)


def _charcoal(x: np.ndarray, y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Wide, soft, rough-edged dark grey with a coarse grain (it darkens 0.60 of its band,
    so charcoal reaches its darkest-tone goal)."""
    x0, x1 = 5.0, 123.0
    u = (x - x0) / (x1 - x0)
    rough = 2.0 * (_noise(x, np.zeros_like(x), (4.0, 1.0), rng) - 0.5)
    rough_b = 2.0 * (_noise(x, np.full_like(x, 5.0), (4.0, 1.0), rng) - 0.5)
    top, bottom = 2.0 + rough, 30.0 + rough_b
    across = _smoothstep(top - 1.5, top + 1.5, y) * (1.0 - _smoothstep(bottom - 1.5, bottom + 1.5, y))
    ends = _smoothstep(0.0, 0.05, u) * (1.0 - _smoothstep(0.95, 1.0, u))
    grain = _noise(x, y, (2.2, 1.5), rng)
    texture = 0.7 + 0.2 * _smoothstep(0.2, 0.8, grain) + 0.1 * _noise(x, y, (14.0, 6.0), rng)
    return 0.92 * across * ends * texture


_DRAW: dict[str, Callable[[np.ndarray, np.ndarray, np.random.Generator], np.ndarray]] = {
    "short_pencil": _short_pencil,
    "long_pencil": _long_pencil,
    "tapered_ink": _tapered_ink,
    "dry_brush": _dry_brush,
    "dotted": _dotted,
    "charcoal": _charcoal,
}
_SEEDS = {kind: 1000 + i for i, kind in enumerate(SINGLE_STROKE_KINDS)}


# -- user images -------------------------------------------------------------------------------------------------


def load_stroke_image(path: str | Path) -> np.ndarray:
    """Read a user's stroke image as a ``(32, 128, 3)`` uint8 RGB single stroke on white.

    Grey, grey+alpha, RGB and RGBA images are accepted (any bit depth
    imageio reads; alpha is composited over white). The image's width is the
    stroke's length and its height the stroke's width: it is used as given,
    columns along the stroke, also if it is taller than wide (rotate such an
    image first). It is resampled to 32 x 128 (area averaging where it
    shrinks, bilinear where it grows), so its aspect ratio is not kept. The
    renderer treats everything outside the image as white: leave a white
    border around the ink. Raises :class:`~vkhatch.errors.InputError` naming
    the file for a missing or unreadable file, a file that is no image, an
    empty image or one with more than 4 channels.
    """
    path = Path(path)
    image = read_image_file(path, "stroke image", MAX_STROKE_IMAGE_SIDE)
    if image.ndim not in (2, 3) or image.size == 0:
        raise InputError(f"stroke image {path}: empty or not a 2D image (shape {image.shape})")
    if image.ndim == 2:
        image = image[..., None]
    channels = image.shape[2]
    if channels > 4:
        raise InputError(f"stroke image {path}: {channels} channels, at most 4 (grey, grey+alpha, RGB, RGBA)")
    values = unit_pixels(image, f"stroke image {path}")
    if channels in (2, 4):  # composite over white
        alpha = values[..., -1:]
        values = values[..., :-1] * alpha + (1.0 - alpha)
    if values.shape[2] == 1:
        values = np.repeat(values, 3, axis=2)
    rows, cols = SINGLE_STROKE_SHAPE
    values = resample(resample(values, rows, axis=0), cols, axis=1)
    return np.round(np.clip(values, 0.0, 1.0) * 255.0).astype(np.uint8)
