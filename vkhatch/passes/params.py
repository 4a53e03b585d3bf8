"""The std140 `Params` uniform block the hatching shaders share.

Rows (vec4 each): paper, settings (ambient, uv scale, texture size, level count),
counts (lights, applications, single-stroke kinds), then the pass's own rows, then
MAX_LIGHTS lights, MAX_APPLICATIONS transforms and MAX_APPLICATIONS intervals.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vkhatch.errors import InputError
from vkhatch.style import MAX_APPLICATIONS, HatchingStyle

MAX_LIGHTS = 8  # glsl/include/lighting.glsl


def view_lights(lights: np.ndarray) -> np.ndarray:
    """Check a (L, 4) array of view-space light directions (xyz) and intensities (w)."""
    lights = np.asarray(lights, dtype=np.float64).reshape(-1, 4)
    if len(lights) > MAX_LIGHTS:
        raise InputError(f"at most {MAX_LIGHTS} lights, got {len(lights)}")
    return lights


def params_vec4s(extra_rows: int = 0) -> int:
    return 3 + extra_rows + MAX_LIGHTS + 2 * MAX_APPLICATIONS


def pack_params(
    style: HatchingStyle,
    texture_size: int,
    level_count: int,
    lights: np.ndarray,
    extra_rows: Sequence[Sequence[float]] = (),
) -> np.ndarray:
    """The block as float32 words (the counts row bit-cast as int32)."""
    block = np.zeros((params_vec4s(len(extra_rows)), 4), dtype=np.float32)
    block[0, :3] = style.paper
    block[1] = (style.ambient, style.uv_scale, texture_size, level_count)
    block[2].view(np.int32)[:3] = (len(lights), len(style.applications), len(style.strokes))
    for i, row in enumerate(extra_rows):
        block[3 + i, : len(row)] = row
    first_light = 3 + len(extra_rows)
    block[first_light : first_light + len(lights)] = lights
    first_transform = first_light + MAX_LIGHTS
    first_interval = first_transform + MAX_APPLICATIONS
    for k, app in enumerate(style.applications):
        block[first_transform + k] = (app.offset[0], app.offset[1], 1.0 if app.swap else 0.0, 0.0)
        block[first_interval + k, :2] = (app.start, app.end)
    return block.reshape(-1)
