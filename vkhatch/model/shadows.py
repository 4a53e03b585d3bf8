"""Cast shadows: the numbers the shadow-map pass (vkhatch/rendering/shadows.py), the lighting
shaders (glsl/include/shadows.glsl) and the plan share, defined once below all of them.

A light that casts (`Light(shadows=True)`) gets shadow-map tiles, layers of one D32 array
image: a directional light one (an orthographic depth render from the light), a point light
six (the faces of a cube around it, each a 90-degree perspective render from POINT_NEAR
times its far distance). A tile stores the depth of the nearest caster per texel: d / far
for a directional light, d the distance from its near plane; the perspective depth for a
point light's face, d its distance from the light along the face's axis, turned back into
d / far by the lighting. Cleared to 1 where nothing is, so an empty texel never shadows.

The lighting reads a light's tiles where its diffuse term is positive: a receiver at
normalized depth d_r is lit by a tap holding occluder depth d_o when

    d_r - unit * (BIAS_CONSTANT + slope(r) * min(tan(theta), MAX_BIAS_TAN)) <= d_o

with theta the angle between the normal and the light (n.l = cos theta), `unit` the depth
one map texel spans (directional: texel width / far; point: 2 d_r / size), and
slope(r) = (r + 0.5) * sqrt(2): the farthest tap of a (2r+1)^2 percentage-closer kernel lies
(r + 0.5) sqrt(2) texels from the receiver, where a plane at angle theta is that many texels
times tan theta deeper. Hence the stated bounds (tests/test_shadows.py measures both):
- no self-shadowing ("acne") on a plane with tan theta <= MAX_BIAS_TAN (n.l >= 0.02); beyond,
  at most n.l < 0.02 of the light is lost there;
- light leaks at a contact ("peter panning") at most slope(r) + BIAS_CONSTANT / tan(theta)
  map texels along the receiver, plus the kernel's own r texels of soft edge.
The shadow of a pixel is the fraction of its (2r+1)^2 taps that are lit (PCF): visibility.
"""

from __future__ import annotations

import math

MAX_SHADOW_TILES = 8  # layers of the shadow map: eight directional lights, or one point light and two
POINT_FACES = 6
POINT_NEAR = 1e-3  # a point light's faces start at this fraction of their far distance
BIAS_CONSTANT = 1.0  # texels of depth: rasterization and float32 rounding
MAX_BIAS_TAN = 50.0  # the slope bias stops growing at n.l = 0.02
SHADOW_MAP_SIZES = (512, 1024, 2048, 4096)
SHADOW_KERNELS = (0, 1, 2)  # PCF radius r: 1, 3x3 or 5x5 taps


def slope_factor(radius: int) -> float:
    """Texels from the receiver to the farthest tap of the kernel of that radius."""
    return (radius + 0.5) * math.sqrt(2.0)


def leak_bound_texels(radius: int, n_dot_l: float) -> float:
    """How far, in map texels along the receiver, light may leak at a contact (peter panning)."""
    c = min(max(n_dot_l, 1e-6), 1.0)
    tan = min(math.sqrt(max(1.0 - c * c, 0.0)) / c, MAX_BIAS_TAN)
    return slope_factor(radius) + BIAS_CONSTANT / max(tan, 1e-6) + radius


def tiles_of(light) -> int:
    """Shadow-map tiles a light needs: 0 (it casts none), 1 (directional) or 6 (point)."""
    if not light.shadows:
        return 0
    return POINT_FACES if light.is_point else 1
