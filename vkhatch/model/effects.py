"""The numbers (and small functions of them) that define the effects, shared by each
effect's GPU pass, its float64 twin (vkhatch/reference/) and the generated shader headers:
defined here once, below both, so a twin needs nothing of the GPU side."""

from __future__ import annotations

import math

import numpy as np

MAX_LIGHTS = 8
NO_SURFACE = -1.0  # the light image's intensity where no mesh is (real intensities are in [0, 1])
MAX_ANISO_TAPS = 8  # taps along the major axis of the footprint, at most
# Hatching below level 0 (magnified): level -k is level 0 at 2^k times the frequency, down to
# level -MAGNIFY_LEVELS (1/64 texel per pixel; the goal reaches 1/50). Not further: the scaled
# float32 UV loses 2^k of its precision, and where the coordinate across the strokes hardly
# changes (a face along which it is constant) the level picked only amplifies its rounding.
MAGNIFY_LEVELS = 6
# A footprint under this many level-0 texels per pixel (a texel over 1024 pixels) is taken for
# rounding noise in the derivatives, not a magnification (the coordinate across the strokes
# constant over a face: 2^-15 and 0 on the faces of tests/test_large_coordinates.py's box),
# and picks level 0 as a zero footprint does. A power of two: exact in float32.
DEGENERATE_FOOTPRINT = 1.0 / 1024.0
# Triplanar: a projection weighing less than this part of the three's n^4 sum is left out and
# the others renormalized (a power of two: the product is exact in float32), so the pass
# skips its reads. A colour moves by at most the weights left out (two at most: 1/256, one
# 8-bit level) times the difference between the projections' colours.
TRIPLANAR_CUTOFF = 1.0 / 512.0

REFERENCE_HEIGHT = 1080  # outline_width is given in pixels at this image height
DEPTH_JUMP = 0.05  # a neighbour this much farther (relative to the depth) is across a silhouette
LIT_THINNING = 0.5  # lines at intensity 1 are this much thinner than at intensity 0
NOISE_PER_REPEAT = 6.0  # wobble: noise cells per stroke-texture repeat
MIN_CREASE_ANGLE = 1.0  # degrees: the smallest crease angle a style may set
# Its cosine in float32 (as the outline pass's cos_crease is stored): neighbouring normals
# at least this close never crease in any style (vkhatch/graph/edges.py).
LEAST_CREASE_COS = float(np.float32(math.cos(math.radians(MIN_CREASE_ANGLE))))
# Flags of the edge cells (vkhatch/graph/edges.py, its twin, its shader): a boundary pair
# is looked at from the cell; the cell was looked at (its tile has a covered pixel).
BOUNDARY_TILE, COVERED_TILE = 1, 2
# Pixels per side of the cells the edge flags are kept for: finer than a tile, so a pixel
# near a tile's edge-free side walks nowhere (4: the outline pass 0.38x -> 0.35x the
# hatching pass on the teapot at 1080p).
EDGE_CELL = 4
MAX_LINE_PIXELS = 16.0  # widest line on screen: the pass searches about this far around each pixel


def line_width(style, height: int) -> float:
    """The line width in pixels at an image height (capped at MAX_LINE_PIXELS)."""
    return min(style.lines.width * height / REFERENCE_HEIGHT, MAX_LINE_PIXELS)


def reach(width: float, wobble: float) -> int:
    """How far to search: the widest a line gets (noise widens it by up to `wobble` and
    shifts it by up to wobble / 2 widths), plus the half pixel of antialiasing."""
    widest = width * (1.0 + 1.5 * wobble)
    return max(1, math.ceil(widest + 0.5))


SOURCE_TEXTURE, SOURCE_SCREEN = 0, 1
MAX_ANCHOR_REACH = 128.0  # pixels: an anchor estimated farther from its pixel is not trusted (own pixel)
ANCHOR_STEPS = 4  # Newton steps toward the anchor's pixel (then it must have settled)


def colour_source(brush, mesh_textured: bool) -> int:
    """Where a stroke's colour comes from, with "auto" resolved for the mesh at hand."""
    if brush.colors == "texture" or (brush.colors == "auto" and mesh_textured):
        return SOURCE_TEXTURE
    return SOURCE_SCREEN


WORKGROUP = 8
