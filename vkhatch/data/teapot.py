"""The Utah (Newell) teapot, tessellated from its original Bezier patches.

The data are Martin Newell's 1975 teapot (University of Utah): 32 bicubic
Bezier patches over 306 control points, public domain. The numbers here were
copied mechanically (not retyped) from the table in K-3D,
``modules/opengl_painters/teapot_painter.cpp`` (github.com/K-3D/k3d, commit
e04de665ed96af0b4a19b993549e25721ecc1168), which carries the classic data set
with one-based indices, and cross-checked against an independent copy of the
same table. Points 205, 206, 216 and 223 are used by no patch; the classic
table has them too.

The data are z-up; :func:`teapot` turns them y-up (``(x, y, z) -> (x, z, -y)``,
a rotation) so the teapot stands on the plane y = 0, 3.15 units tall, with the
spout toward +x and the handle toward -x.

Parameters. ``u`` follows a control-point row (index ``4 * row + column``:
the column), ``v`` follows the rows. On the surfaces of revolution (rim, body,
lid, bottom) ``u`` runs around the axis, each patch a quarter turn, from +x
toward +z first (clockwise seen from above, y-up), so ``u = 1`` of one patch
meets ``u = 0`` of the next; ``v`` runs along the profile: downward from the lip
over rim and body, outward from the knob on the lid, and inward from the outer
edge to the centre on the bottom. The bottom patches are reparametrised
``(u, v) -> (1 - u, 1 - v)`` (a half turn in parameter space, so the
orientation is kept) so that their edges meet the lower body with matching
``u`` and ``v`` (``v = 1`` of the body is ``v = 0`` of the bottom). Handle and
spout are tubes: ``u`` goes around the tube, ``v`` along it.

Texture coordinates are the patch parameters scaled and offset per patch,
``U = u0 + su * u`` and ``V = v0 + sv * v``, so that one UV unit spans about
:data:`UV_UNIT_LENGTH` (3) world units everywhere: about a body patch's quarter
circumference (3.14 at the widest, 2.8 on average), so the body keeps the
density it had with plain patch parameters around the axis. The patches form
four stitched surfaces, :data:`TEAPOT_SURFACES`, each a chain of rings (along
``v``) of patches (around, in ``u`` order). Lengths are mean arc lengths
measured on a fixed 32 x 32 grid of cells on each patch, so the UVs do not
depend on ``subdivisions``:

* Around (``u``), all patches of a surface share one scale ``su``, and patch
  ``k`` of a ring starts at ``u0 = k * su``. ``su`` is the surface's mean
  around-length per patch (the ``u`` arc length, averaged over the surface's
  area, so the rows of larger radius count more) over ``UV_UNIT_LENGTH``,
  rounded to a whole number of UV units per patch or, where that would be 0,
  to a whole number (at least 1) per turn. The texture repeats with period 1,
  so either way it closes up around the axis: rim, body and bottom get 1 per
  patch (4 per turn), the lid 1/2 per patch (2 per turn), handle and spout
  1/2 per patch (1 per turn; both tubes are thinner than that would need, so
  their ``u`` density is higher than elsewhere: a turn is 1.2 world units on
  the handle, 1.0 to 2.9 on the spout).
* Along (``v``), each ring's ``sv`` is its patches' mean ``v`` arc length over
  ``UV_UNIT_LENGTH``, and ``v0`` accumulates down the chain, so ``V`` starts
  at 0 at the lip, at the lid's knob top and at the tubes' first ends (the
  handle's upper end, the spout's base). The map is linear in each patch's
  ``v``, so the density still varies a little along a patch where its
  parameter speed does.

So ``U`` and ``V`` are equal at coincident vertices of every shared patch edge,
except where a ring closes (``u = 1`` of its last patch meets ``u = 0`` of its
first), where ``U`` differs by the whole number of units per turn: invisible
to the repeating texture. Not continuous, because no edge is shared: the lid
and the rim (the lid sits inside the lip), and the handle and spout ends
against the body. At the two poles (lid top, bottom centre) a whole patch edge
collapses to a point with a range of ``U`` there, as with any polar
parametrisation; the ``u`` density varies with the radius around every
surface of revolution for the same reason.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from vkhatch.lazy import lazy_module

trimesh = lazy_module("trimesh")

__all__ = [
    "TEAPOT_PARTS",
    "TEAPOT_PATCHES",
    "TEAPOT_SURFACES",
    "TEAPOT_VERTICES",
    "UV_UNIT_LENGTH",
    "control_points",
    "teapot",
]

# fmt: off
#: The 306 control points, z-up, in Newell's original units.
TEAPOT_VERTICES: tuple[tuple[float, float, float], ...] = (
    (1.4, 0.0, 2.4), (1.4, -0.784, 2.4), (0.784, -1.4, 2.4), (0.0, -1.4, 2.4),
    (1.3375, 0.0, 2.53125), (1.3375, -0.749, 2.53125), (0.749, -1.3375, 2.53125),
    (0.0, -1.3375, 2.53125), (1.4375, 0.0, 2.53125), (1.4375, -0.805, 2.53125),
    (0.805, -1.4375, 2.53125), (0.0, -1.4375, 2.53125), (1.5, 0.0, 2.4),
    (1.5, -0.84, 2.4), (0.84, -1.5, 2.4), (0.0, -1.5, 2.4), (-0.784, -1.4, 2.4),
    (-1.4, -0.784, 2.4), (-1.4, 0.0, 2.4), (-0.749, -1.3375, 2.53125),
    (-1.3375, -0.749, 2.53125), (-1.3375, 0.0, 2.53125), (-0.805, -1.4375, 2.53125),
    (-1.4375, -0.805, 2.53125), (-1.4375, 0.0, 2.53125), (-0.84, -1.5, 2.4),
    (-1.5, -0.84, 2.4), (-1.5, 0.0, 2.4), (-1.4, 0.784, 2.4), (-0.784, 1.4, 2.4),
    (0.0, 1.4, 2.4), (-1.3375, 0.749, 2.53125), (-0.749, 1.3375, 2.53125),
    (0.0, 1.3375, 2.53125), (-1.4375, 0.805, 2.53125), (-0.805, 1.4375, 2.53125),
    (0.0, 1.4375, 2.53125), (-1.5, 0.84, 2.4), (-0.84, 1.5, 2.4), (0.0, 1.5, 2.4),
    (0.784, 1.4, 2.4), (1.4, 0.784, 2.4), (0.749, 1.3375, 2.53125),
    (1.3375, 0.749, 2.53125), (0.805, 1.4375, 2.53125), (1.4375, 0.805, 2.53125),
    (0.84, 1.5, 2.4), (1.5, 0.84, 2.4), (1.75, 0.0, 1.875), (1.75, -0.98, 1.875),
    (0.98, -1.75, 1.875), (0.0, -1.75, 1.875), (2.0, 0.0, 1.35), (2.0, -1.12, 1.35),
    (1.12, -2.0, 1.35), (0.0, -2.0, 1.35), (2.0, 0.0, 0.9), (2.0, -1.12, 0.9),
    (1.12, -2.0, 0.9), (0.0, -2.0, 0.9), (-0.98, -1.75, 1.875), (-1.75, -0.98, 1.875),
    (-1.75, 0.0, 1.875), (-1.12, -2.0, 1.35), (-2.0, -1.12, 1.35), (-2.0, 0.0, 1.35),
    (-1.12, -2.0, 0.9), (-2.0, -1.12, 0.9), (-2.0, 0.0, 0.9), (-1.75, 0.98, 1.875),
    (-0.98, 1.75, 1.875), (0.0, 1.75, 1.875), (-2.0, 1.12, 1.35), (-1.12, 2.0, 1.35),
    (0.0, 2.0, 1.35), (-2.0, 1.12, 0.9), (-1.12, 2.0, 0.9), (0.0, 2.0, 0.9),
    (0.98, 1.75, 1.875), (1.75, 0.98, 1.875), (1.12, 2.0, 1.35), (2.0, 1.12, 1.35),
    (1.12, 2.0, 0.9), (2.0, 1.12, 0.9), (2.0, 0.0, 0.45), (2.0, -1.12, 0.45),
    (1.12, -2.0, 0.45), (0.0, -2.0, 0.45), (1.5, 0.0, 0.225), (1.5, -0.84, 0.225),
    (0.84, -1.5, 0.225), (0.0, -1.5, 0.225), (1.5, 0.0, 0.15), (1.5, -0.84, 0.15),
    (0.84, -1.5, 0.15), (0.0, -1.5, 0.15), (-1.12, -2.0, 0.45), (-2.0, -1.12, 0.45),
    (-2.0, 0.0, 0.45), (-0.84, -1.5, 0.225), (-1.5, -0.84, 0.225), (-1.5, 0.0, 0.225),
    (-0.84, -1.5, 0.15), (-1.5, -0.84, 0.15), (-1.5, 0.0, 0.15), (-2.0, 1.12, 0.45),
    (-1.12, 2.0, 0.45), (0.0, 2.0, 0.45), (-1.5, 0.84, 0.225), (-0.84, 1.5, 0.225),
    (0.0, 1.5, 0.225), (-1.5, 0.84, 0.15), (-0.84, 1.5, 0.15), (0.0, 1.5, 0.15),
    (1.12, 2.0, 0.45), (2.0, 1.12, 0.45), (0.84, 1.5, 0.225), (1.5, 0.84, 0.225),
    (0.84, 1.5, 0.15), (1.5, 0.84, 0.15), (-1.6, 0.0, 2.025), (-1.6, -0.3, 2.025),
    (-1.5, -0.3, 2.25), (-1.5, 0.0, 2.25), (-2.3, 0.0, 2.025), (-2.3, -0.3, 2.025),
    (-2.5, -0.3, 2.25), (-2.5, 0.0, 2.25), (-2.7, 0.0, 2.025), (-2.7, -0.3, 2.025),
    (-3.0, -0.3, 2.25), (-3.0, 0.0, 2.25), (-2.7, 0.0, 1.8), (-2.7, -0.3, 1.8),
    (-3.0, -0.3, 1.8), (-3.0, 0.0, 1.8), (-1.5, 0.3, 2.25), (-1.6, 0.3, 2.025),
    (-2.5, 0.3, 2.25), (-2.3, 0.3, 2.025), (-3.0, 0.3, 2.25), (-2.7, 0.3, 2.025),
    (-3.0, 0.3, 1.8), (-2.7, 0.3, 1.8), (-2.7, 0.0, 1.575), (-2.7, -0.3, 1.575),
    (-3.0, -0.3, 1.35), (-3.0, 0.0, 1.35), (-2.5, 0.0, 1.125), (-2.5, -0.3, 1.125),
    (-2.65, -0.3, 0.9375), (-2.65, 0.0, 0.9375), (-2.0, -0.3, 0.9), (-1.9, -0.3, 0.6),
    (-1.9, 0.0, 0.6), (-3.0, 0.3, 1.35), (-2.7, 0.3, 1.575), (-2.65, 0.3, 0.9375),
    (-2.5, 0.3, 1.125), (-1.9, 0.3, 0.6), (-2.0, 0.3, 0.9), (1.7, 0.0, 1.425),
    (1.7, -0.66, 1.425), (1.7, -0.66, 0.6), (1.7, 0.0, 0.6), (2.6, 0.0, 1.425),
    (2.6, -0.66, 1.425), (3.1, -0.66, 0.825), (3.1, 0.0, 0.825), (2.3, 0.0, 2.1),
    (2.3, -0.25, 2.1), (2.4, -0.25, 2.025), (2.4, 0.0, 2.025), (2.7, 0.0, 2.4),
    (2.7, -0.25, 2.4), (3.3, -0.25, 2.4), (3.3, 0.0, 2.4), (1.7, 0.66, 0.6),
    (1.7, 0.66, 1.425), (3.1, 0.66, 0.825), (2.6, 0.66, 1.425), (2.4, 0.25, 2.025),
    (2.3, 0.25, 2.1), (3.3, 0.25, 2.4), (2.7, 0.25, 2.4), (2.8, 0.0, 2.475),
    (2.8, -0.25, 2.475), (3.525, -0.25, 2.49375), (3.525, 0.0, 2.49375),
    (2.9, 0.0, 2.475), (2.9, -0.15, 2.475), (3.45, -0.15, 2.5125), (3.45, 0.0, 2.5125),
    (2.8, 0.0, 2.4), (2.8, -0.15, 2.4), (3.2, -0.15, 2.4), (3.2, 0.0, 2.4),
    (3.525, 0.25, 2.49375), (2.8, 0.25, 2.475), (3.45, 0.15, 2.5125),
    (2.9, 0.15, 2.475), (3.2, 0.15, 2.4), (2.8, 0.15, 2.4), (0.0, 0.0, 3.15),
    (0.0, -0.002, 3.15), (0.002, 0.0, 3.15), (0.8, 0.0, 3.15), (0.8, -0.45, 3.15),
    (0.45, -0.8, 3.15), (0.0, -0.8, 3.15), (0.0, 0.0, 2.85), (0.2, 0.0, 2.7),
    (0.2, -0.112, 2.7), (0.112, -0.2, 2.7), (0.0, -0.2, 2.7), (-0.002, 0.0, 3.15),
    (-0.45, -0.8, 3.15), (-0.8, -0.45, 3.15), (-0.8, 0.0, 3.15), (-0.112, -0.2, 2.7),
    (-0.2, -0.112, 2.7), (-0.2, 0.0, 2.7), (0.0, 0.002, 3.15), (-0.8, 0.45, 3.15),
    (-0.45, 0.8, 3.15), (0.0, 0.8, 3.15), (-0.2, 0.112, 2.7), (-0.112, 0.2, 2.7),
    (0.0, 0.2, 2.7), (0.45, 0.8, 3.15), (0.8, 0.45, 3.15), (0.112, 0.2, 2.7),
    (0.2, 0.112, 2.7), (0.4, 0.0, 2.55), (0.4, -0.224, 2.55), (0.224, -0.4, 2.55),
    (0.0, -0.4, 2.55), (1.3, 0.0, 2.55), (1.3, -0.728, 2.55), (0.728, -1.3, 2.55),
    (0.0, -1.3, 2.55), (1.3, 0.0, 2.4), (1.3, -0.728, 2.4), (0.728, -1.3, 2.4),
    (0.0, -1.3, 2.4), (-0.224, -0.4, 2.55), (-0.4, -0.224, 2.55), (-0.4, 0.0, 2.55),
    (-0.728, -1.3, 2.55), (-1.3, -0.728, 2.55), (-1.3, 0.0, 2.55), (-0.728, -1.3, 2.4),
    (-1.3, -0.728, 2.4), (-1.3, 0.0, 2.4), (-0.4, 0.224, 2.55), (-0.224, 0.4, 2.55),
    (0.0, 0.4, 2.55), (-1.3, 0.728, 2.55), (-0.728, 1.3, 2.55), (0.0, 1.3, 2.55),
    (-1.3, 0.728, 2.4), (-0.728, 1.3, 2.4), (0.0, 1.3, 2.4), (0.224, 0.4, 2.55),
    (0.4, 0.224, 2.55), (0.728, 1.3, 2.55), (1.3, 0.728, 2.55), (0.728, 1.3, 2.4),
    (1.3, 0.728, 2.4), (0.0, 0.0, 0.0), (1.5, 0.0, 0.15), (1.5, 0.84, 0.15),
    (0.84, 1.5, 0.15), (0.0, 1.5, 0.15), (1.5, 0.0, 0.075), (1.5, 0.84, 0.075),
    (0.84, 1.5, 0.075), (0.0, 1.5, 0.075), (1.425, 0.0, 0.0), (1.425, 0.798, 0.0),
    (0.798, 1.425, 0.0), (0.0, 1.425, 0.0), (-0.84, 1.5, 0.15), (-1.5, 0.84, 0.15),
    (-1.5, 0.0, 0.15), (-0.84, 1.5, 0.075), (-1.5, 0.84, 0.075), (-1.5, 0.0, 0.075),
    (-0.798, 1.425, 0.0), (-1.425, 0.798, 0.0), (-1.425, 0.0, 0.0), (-1.5, -0.84, 0.15),
    (-0.84, -1.5, 0.15), (0.0, -1.5, 0.15), (-1.5, -0.84, 0.075), (-0.84, -1.5, 0.075),
    (0.0, -1.5, 0.075), (-1.425, -0.798, 0.0), (-0.798, -1.425, 0.0),
    (0.0, -1.425, 0.0), (0.84, -1.5, 0.15), (1.5, -0.84, 0.15), (0.84, -1.5, 0.075),
    (1.5, -0.84, 0.075), (0.798, -1.425, 0.0), (1.425, -0.798, 0.0),
)

#: The 32 bicubic patches: 16 one-based indices into TEAPOT_VERTICES each,
#: row-major 4x4 (index 4 * row + column), exactly as in the source.
TEAPOT_PATCHES: tuple[tuple[int, ...], ...] = (
    # rim
    (1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16),
    (4, 17, 18, 19, 8, 20, 21, 22, 12, 23, 24, 25, 16, 26, 27, 28),
    (19, 29, 30, 31, 22, 32, 33, 34, 25, 35, 36, 37, 28, 38, 39, 40),
    (31, 41, 42, 1, 34, 43, 44, 5, 37, 45, 46, 9, 40, 47, 48, 13),
    # body
    (13, 14, 15, 16, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60),
    (16, 26, 27, 28, 52, 61, 62, 63, 56, 64, 65, 66, 60, 67, 68, 69),
    (28, 38, 39, 40, 63, 70, 71, 72, 66, 73, 74, 75, 69, 76, 77, 78),
    (40, 47, 48, 13, 72, 79, 80, 49, 75, 81, 82, 53, 78, 83, 84, 57),
    (57, 58, 59, 60, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95, 96),
    (60, 67, 68, 69, 88, 97, 98, 99, 92, 100, 101, 102, 96, 103, 104, 105),
    (69, 76, 77, 78, 99, 106, 107, 108, 102, 109, 110, 111, 105, 112, 113, 114),
    (78, 83, 84, 57, 108, 115, 116, 85, 111, 117, 118, 89, 114, 119, 120, 93),
    # handle
    (121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135, 136),
    (124, 137, 138, 121, 128, 139, 140, 125, 132, 141, 142, 129, 136, 143, 144, 133),
    (133, 134, 135, 136, 145, 146, 147, 148, 149, 150, 151, 152, 69, 153, 154, 155),
    (136, 143, 144, 133, 148, 156, 157, 145, 152, 158, 159, 149, 155, 160, 161, 69),
    # spout
    (162, 163, 164, 165, 166, 167, 168, 169, 170, 171, 172, 173, 174, 175, 176, 177),
    (165, 178, 179, 162, 169, 180, 181, 166, 173, 182, 183, 170, 177, 184, 185, 174),
    (174, 175, 176, 177, 186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196, 197),
    (177, 184, 185, 174, 189, 198, 199, 186, 193, 200, 201, 190, 197, 202, 203, 194),
    # lid
    (204, 204, 204, 204, 207, 208, 209, 210, 211, 211, 211, 211, 212, 213, 214, 215),
    (204, 204, 204, 204, 210, 217, 218, 219, 211, 211, 211, 211, 215, 220, 221, 222),
    (204, 204, 204, 204, 219, 224, 225, 226, 211, 211, 211, 211, 222, 227, 228, 229),
    (204, 204, 204, 204, 226, 230, 231, 207, 211, 211, 211, 211, 229, 232, 233, 212),
    (212, 213, 214, 215, 234, 235, 236, 237, 238, 239, 240, 241, 242, 243, 244, 245),
    (215, 220, 221, 222, 237, 246, 247, 248, 241, 249, 250, 251, 245, 252, 253, 254),
    (222, 227, 228, 229, 248, 255, 256, 257, 251, 258, 259, 260, 254, 261, 262, 263),
    (229, 232, 233, 212, 257, 264, 265, 234, 260, 266, 267, 238, 263, 268, 269, 242),
    # bottom (not on the original 1975 teapot)
    (270, 270, 270, 270, 279, 280, 281, 282, 275, 276, 277, 278, 271, 272, 273, 274),
    (270, 270, 270, 270, 282, 289, 290, 291, 278, 286, 287, 288, 274, 283, 284, 285),
    (270, 270, 270, 270, 291, 298, 299, 300, 288, 295, 296, 297, 285, 292, 293, 294),
    (270, 270, 270, 270, 300, 305, 306, 279, 297, 303, 304, 275, 294, 301, 302, 271),
)
# fmt: on

#: Patch index ranges (zero-based, into TEAPOT_PATCHES) of the teapot's parts.
TEAPOT_PARTS: dict[str, range] = {
    "rim": range(4),
    "body": range(4, 12),
    "handle": range(12, 16),
    "spout": range(16, 20),
    "lid": range(20, 28),
    "bottom": range(28, 32),
}

#: Patches stitched into one surface each: a chain of rings along ``v`` (``v = 1``
#: of one ring is ``v = 0`` of the next, patch by patch), each ring listing its
#: patches in ``u`` order around (``u = 1`` of one is ``u = 0`` of the next, the
#: last closing up on the first).
TEAPOT_SURFACES: dict[str, tuple[tuple[int, ...], ...]] = {
    "vessel": ((0, 1, 2, 3), (4, 5, 6, 7), (8, 9, 10, 11), (31, 30, 29, 28)),  # rim, body, bottom
    "lid": ((20, 21, 22, 23), (24, 25, 26, 27)),
    "handle": ((12, 13), (14, 15)),
    "spout": ((16, 17), (18, 19)),
}

#: World length of one UV unit (one repeat of the stroke texture), about a body
#: patch's quarter circumference.
UV_UNIT_LENGTH = 3.0

# Samples per patch side used to measure arc lengths for the UV scales.
_ARC_SAMPLES = 33

# Parameter step used to step off a degenerate point (a patch edge collapsed
# to a pole) when its normal is evaluated; grown until the normal is defined.
_NORMAL_EPS = (1e-4, 1e-3, 1e-2, 1e-1)

# z-up -> y-up: (x, y, z) -> (x, z, -y); a proper rotation (det = +1).
_Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]], dtype=np.float64)


def control_points(y_up: bool = True) -> np.ndarray:
    """Control points of the 32 patches, shape ``(32, 4, 4, 3)``.

    Axis 1 is the control-point row (parameter ``v``), axis 2 the column
    (parameter ``u``). The bottom patches come reparametrised as described in
    the module docstring. With ``y_up=False`` the points are in the data's own
    z-up frame.
    """
    verts = np.asarray(TEAPOT_VERTICES, dtype=np.float64)
    idx = np.asarray(TEAPOT_PATCHES, dtype=np.intp) - 1  # the data are one-based
    ctrl = verts[idx].reshape(32, 4, 4, 3)
    bottom = TEAPOT_PARTS["bottom"]
    ctrl[bottom.start : bottom.stop] = ctrl[bottom.start : bottom.stop, ::-1, ::-1]
    if y_up:
        ctrl = ctrl @ _Z_UP_TO_Y_UP.T
    return ctrl


def _bernstein(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Bernstein basis and its derivative at ``t``, each ``t.shape + (4,)``."""
    s = 1.0 - t
    b = np.stack([s**3, 3.0 * t * s**2, 3.0 * t**2 * s, t**3], axis=-1)
    db = np.stack(
        [-3.0 * s**2, 3.0 * s**2 - 6.0 * t * s, 6.0 * t * s - 3.0 * t**2, 3.0 * t**2],
        axis=-1,
    )
    return b, db


def _evaluate(
    ctrl: np.ndarray, patch: np.ndarray, u: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, dP/du and dP/dv of ``patch`` at ``(u, v)`` (1-D arrays)."""
    bu, dbu = _bernstein(u)
    bv, dbv = _bernstein(v)
    c = ctrl[patch]  # (m, 4 rows (v), 4 columns (u), 3)
    p = np.einsum("mi,mj,mijk->mk", bv, bu, c)
    pu = np.einsum("mi,mj,mijk->mk", bv, dbu, c)
    pv = np.einsum("mi,mj,mijk->mk", dbv, bu, c)
    return p, pu, pv


def _normals(ctrl: np.ndarray, patch: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit normals ``dP/du x dP/dv``; degenerate points step into the patch."""
    _, pu, pv = _evaluate(ctrl, patch, u, v)
    n = np.cross(pu, pv)
    length = np.linalg.norm(n, axis=1)
    for eps in _NORMAL_EPS:
        bad = length <= 1e-9
        if not bad.any():
            break
        uu = np.clip(u[bad], eps, 1.0 - eps)
        vv = np.clip(v[bad], eps, 1.0 - eps)
        _, pu_b, pv_b = _evaluate(ctrl, patch[bad], uu, vv)
        n[bad] = np.cross(pu_b, pv_b)
        length[bad] = np.linalg.norm(n[bad], axis=1)
    if (length <= 1e-9).any():  # pragma: no cover - not reached with this data
        raise ValueError("teapot: could not find a normal at a degenerate point")
    return n / length[:, None]


def _patch_lengths(ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per patch: the arc length along ``u`` averaged over ``v`` weighted by area
    (so the rows of larger radius, which carry more surface, count more), the
    arc length along ``v`` averaged over ``u``, and the area; measured on a fixed
    sampling (not on the tessellation)."""
    m = _ARC_SAMPLES
    t = np.linspace(0.0, 1.0, m)
    vv, uu = np.meshgrid(t, t, indexing="ij")
    n_patches = ctrl.shape[0]
    patch = np.repeat(np.arange(n_patches), m * m)
    p, _, _ = _evaluate(ctrl, patch, np.tile(uu.ravel(), n_patches), np.tile(vv.ravel(), n_patches))
    grid = p.reshape(n_patches, m, m, 3)  # (patch, v row, u column, xyz)
    row_u = np.linalg.norm(np.diff(grid, axis=2), axis=3).sum(axis=2)  # (patch, row)
    col_v = np.linalg.norm(np.diff(grid, axis=1), axis=3).sum(axis=1)  # (patch, column)
    # Strips between consecutive rows: their u length times their v width ~ area.
    strip_u = 0.5 * (row_u[:, 1:] + row_u[:, :-1])
    strip_v = np.linalg.norm(np.diff(grid, axis=1), axis=3).mean(axis=2)
    area = strip_u * strip_v
    weighted_u = (area * strip_u).sum(axis=1) / area.sum(axis=1)
    return weighted_u, col_v.mean(axis=1), area.sum(axis=1)


@cache
def _uv_transforms() -> np.ndarray:
    """Per patch ``(u0, su, v0, sv)``: ``U = u0 + su * u``, ``V = v0 + sv * v``."""
    ctrl = control_points(y_up=True)
    arc_u, arc_v, area = _patch_lengths(ctrl)
    out = np.zeros((ctrl.shape[0], 4))
    for rings in TEAPOT_SURFACES.values():
        patches = [p for ring in rings for p in ring]
        around = float(np.sum(area[patches] * arc_u[patches]) / np.sum(area[patches]))
        per_patch = around / UV_UNIT_LENGTH
        su = float(round(per_patch))
        if su < 1.0:  # a whole number per turn instead, at least one
            count = len(rings[0])
            su = max(1.0, float(round(per_patch * count))) / count
        v0 = 0.0
        for ring in rings:
            sv = float(np.mean(arc_v[list(ring)])) / UV_UNIT_LENGTH
            for k, p in enumerate(ring):
                out[p] = (k * su, su, v0, sv)
            v0 += sv
    out.setflags(write=False)
    return out


def teapot(subdivisions: int = 12) -> trimesh.Trimesh:
    """The Utah teapot as a triangle mesh, y-up, with patch UVs and normals.

    Each of the 32 patches is sampled on a ``(subdivisions + 1) ** 2`` grid of
    ``(u, v)`` in ``[0, 1] ** 2`` (vertices are shared within a patch, never
    between patches) and each grid cell split into two triangles, so there are
    ``32 * (subdivisions + 1) ** 2`` vertices and ``64 * subdivisions ** 2``
    faces, patch after patch (faces ``2 * subdivisions ** 2 * k`` onward belong
    to patch ``k``). Cells next to a pole (lid knob top, bottom centre) give
    one zero-area triangle each; they are kept so the face count is regular.

    Vertex normals are the analytic ``dP/du x dP/dv``, outward, unit length;
    faces wind counter-clockwise seen from outside. ``visual.uv`` holds the
    patch parameters scaled to about :data:`UV_UNIT_LENGTH` world units per UV
    unit and continuous across shared patch edges (see the module docstring);
    ``metadata["face_patch"]`` the patch of each face. The mesh is built with ``process=False``, so nothing is merged.
    """
    n = int(subdivisions)
    if n < 1:
        raise ValueError(f"subdivisions must be >= 1, got {subdivisions!r}")
    ctrl = control_points(y_up=True)
    n_patches = ctrl.shape[0]
    side = n + 1

    t = np.linspace(0.0, 1.0, side)
    vv, uu = np.meshgrid(t, t, indexing="ij")  # vertex (row iv, column iu)
    u = np.tile(uu.ravel(), n_patches)
    v = np.tile(vv.ravel(), n_patches)
    patch = np.repeat(np.arange(n_patches), side * side)

    positions, _, _ = _evaluate(ctrl, patch, u, v)
    normals = _normals(ctrl, patch, u, v)

    # Cell corners: a = (u0, v0), b = (u1, v0), c = (u1, v1), d = (u0, v1).
    # (a, b, c) and (a, c, d) wind like dP/du x dP/dv, i.e. outward.
    iv, iu = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (iv * side + iu).ravel()
    b = a + 1
    c = a + side + 1
    d = a + side
    cell = np.stack([np.stack([a, b, c], 1), np.stack([a, c, d], 1)], 1).reshape(-1, 3)
    offsets = (np.arange(n_patches) * side * side)[:, None, None]
    faces = (cell[None, :, :] + offsets).reshape(-1, 3)

    xf = _uv_transforms()[patch]
    uv = np.stack([xf[:, 0] + xf[:, 1] * u, xf[:, 2] + xf[:, 3] * v], axis=1)
    mesh = trimesh.Trimesh(
        vertices=positions,
        faces=faces,
        vertex_normals=normals,
        visual=trimesh.visual.TextureVisuals(uv=uv),
        process=False,
        validate=False,
    )
    mesh.metadata["name"] = "utah_teapot"
    mesh.metadata["face_patch"] = np.repeat(np.arange(n_patches), 2 * n * n)
    return mesh
