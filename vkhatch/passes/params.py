"""The std140 `Params` uniform block both hatching shaders read (glsl/include/params.glsl)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vkhatch.errors import InputError
from vkhatch.scene import Material
from vkhatch.style import MAX_APPLICATIONS, HatchingStyle

MAX_LIGHTS = 8
PARAMS_BINDING = 5
HEADER_ROWS = 7  # paper, settings, counts, material, highlight, view, ink
LIGHT_ROWS = 2  # per light

FLAG_SURFACE_FROM_BASE, FLAG_SHADES_OF_BASE, FLAG_DARK_STROKES, FLAG_LIGHT_STROKES = 1, 2, 4, 8


@dataclass(frozen=True, eq=False)
class Lighting:
    """What the passes need to light a G-buffer: lights in view space (L, 8) as
    `Light.view_space` gives them, the material, and tan(fov/2) in x and y (to place
    pixels in view space from their depth)."""

    lights: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))
    material: Material = field(default_factory=Material)
    view_tan: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        lights = np.asarray(self.lights, dtype=np.float64).reshape(-1, 8)
        if len(lights) > MAX_LIGHTS:
            raise InputError(f"at most {MAX_LIGHTS} lights, got {len(lights)}")
        object.__setattr__(self, "lights", lights)


def params_vec4s() -> int:
    return HEADER_ROWS + LIGHT_ROWS * MAX_LIGHTS + 2 * MAX_APPLICATIONS


def style_flags(style: HatchingStyle) -> int:
    flags = FLAG_SURFACE_FROM_BASE if style.surface == "base" else 0
    flags |= FLAG_SHADES_OF_BASE if style.stroke_colors == "shades" else 0
    flags |= FLAG_DARK_STROKES if style.dark_strokes else 0
    flags |= FLAG_LIGHT_STROKES if style.light_strokes else 0
    return flags


def pack_params(style: HatchingStyle, lighting: Lighting, texture_size: int, level_count: int) -> np.ndarray:
    """The block as float32 words (the counts row bit-cast as int32)."""
    block = np.zeros((params_vec4s(), 4), dtype=np.float32)
    material = lighting.material
    block[0, :3] = style.paper
    block[1] = (style.ambient, style.uv_scale, texture_size, level_count)
    block[2].view(np.int32)[:] = (len(lighting.lights), len(style.applications), len(style.strokes), style_flags(style))
    block[3] = (material.specular, material.shininess, style.dark_shade, style.light_shade)
    block[4, :3] = style.highlight
    block[5, :2] = lighting.view_tan
    block[6, :3] = style.ink
    first_light = HEADER_ROWS
    block[first_light : first_light + LIGHT_ROWS * len(lighting.lights)] = lighting.lights.reshape(-1, 4)
    first_transform = first_light + LIGHT_ROWS * MAX_LIGHTS
    first_interval = first_transform + MAX_APPLICATIONS
    for k, app in enumerate(style.applications):
        block[first_transform + k] = (app.offset[0], app.offset[1], 1.0 if app.swap else 0.0, 0.0)
        block[first_interval + k, :2] = (app.start, app.end)
    return block.reshape(-1)
