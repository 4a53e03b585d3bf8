"""The passes' parameters as typed dataclasses (std140 uniform blocks, vkhatch/gpu/std140.py),
and the host-side `Lighting` they are made from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vkhatch.gpu.std140 import uniform
from vkhatch.model.effects import MAX_LIGHTS
from vkhatch.model.light import Lighting
from vkhatch.model.shadows import MAX_SHADOW_TILES
from vkhatch.model.style import MAX_APPLICATIONS, HatchingStyle

FLAG_SURFACE_FROM_BASE, FLAG_SHADES_OF_BASE, FLAG_DARK_STROKES, FLAG_LIGHT_STROKES = 1, 2, 4, 8


@dataclass(frozen=True)
class LightingParams:
    """Blinn-Phong over the G-buffer (glsl/include/lighting.glsl)."""

    view_tan: tuple = uniform("vec2", (1.0, 1.0), doc="tan of half the field of view in x and y")
    depth_terms: tuple = uniform(
        "vec2", (1.0, 0.0), doc="the depth channel's (1/near - 1/far, 1/far): linear depth = 1 / (P d + Q)"
    )
    ambient: float = uniform("float", 0.1)
    specular: float = uniform("float", 0.0, doc="specular strength")
    shininess: float = uniform("float", 32.0)
    light_count: int = uniform("int", 0)
    lights: np.ndarray = uniform(
        "vec4",
        count=2 * MAX_LIGHTS,
        doc="per light: (xyz, intensity), (kind, 1/range^2, first shadow layer + 1, layers)",
    )
    shadow_size: int = uniform("int", 0, doc="shadow-map layers' texels per side (include/shadows.glsl)")
    shadow_view: np.ndarray = uniform("mat4", count=MAX_SHADOW_TILES, doc="view space -> each layer's light view")
    shadow_frame: np.ndarray = uniform(
        "vec4", count=MAX_SHADOW_TILES, doc="x, y scale to [-1, 1], 1 / far, 1 for a perspective face"
    )
    shadow_unit: np.ndarray = uniform(
        "vec4", count=MAX_SHADOW_TILES, doc="x: a texel's depth (over d if perspective), y: near / far"
    )


def lighting_params(style: HatchingStyle, lighting: Lighting) -> dict:
    material = lighting.material
    return dict(
        view_tan=lighting.view_tan,
        depth_terms=lighting.depth_terms,
        ambient=style.ambient,
        specular=material.specular,
        shininess=material.shininess,
        light_count=len(lighting.lights),
        lights=lighting.lights.reshape(-1, 4),
        shadow_size=lighting.shadow_size,
        shadow_view=lighting.shadow_tiles[:, :16],
        shadow_frame=lighting.shadow_tiles[:, 16:20],
        shadow_unit=lighting.shadow_tiles[:, 20:24],
    )


@dataclass(frozen=True)
class StrokeParams(LightingParams):
    """What both hatching schemes read; the lighting members serve their fused variant."""

    paper: tuple = uniform("vec3", (1.0, 1.0, 1.0), doc="the page, and the surface tone unless from base colour")
    uv_scale: float = uniform("float", 1.0, doc="stroke-texture repeats per unit of UV")
    ink: tuple = uniform("vec3", (0.0, 0.0, 0.0), doc="ink of single strokes (stroke lookup)")
    texture_size: int = uniform("int", 512, doc="stroke texture level 0, texels")
    highlight: tuple = uniform("vec3", (1.0, 1.0, 1.0), doc="colour of light strokes unless shades of base")
    level_count: int = uniform("int", 1)
    dark_shade: float = uniform("float", 0.3)
    light_shade: float = uniform("float", 0.7)
    flags: int = uniform("int", 0, doc="FLAG_* bits")
    application_count: int = uniform("int", 0)
    stroke_kinds: int = uniform("int", 1, doc="single strokes a lookup style mixes")
    footprint_scale: float = uniform("float", 1.0, doc="supersampling factor: a level of detail for the output pixel")
    app_transform: np.ndarray = uniform("vec4", count=MAX_APPLICATIONS, doc="xy: offset, z: 1 = swap u and v")
    app_interval: np.ndarray = uniform("vec4", count=MAX_APPLICATIONS, doc="x: start, y: end")


def style_flags(style: HatchingStyle) -> int:
    flags = FLAG_SURFACE_FROM_BASE if style.colours.surface == "base" else 0
    flags |= FLAG_SHADES_OF_BASE if style.colours.stroke_colors == "shades" else 0
    flags |= FLAG_DARK_STROKES if style.hatching.dark_strokes else 0
    flags |= FLAG_LIGHT_STROKES if style.highlights.draw else 0
    return flags


def stroke_params(
    style: HatchingStyle, lighting: Lighting, texture_size: int, level_count: int, footprint_scale: float = 1.0
) -> StrokeParams:
    """The stroke passes' parameters; `footprint_scale` (the supersampling factor) scales the
    UV derivatives the level of detail is chosen from, so that a supersampled frame draws the
    strokes of the output pixel's footprint, not finer ones."""
    apps = style.tone.applications
    return StrokeParams(
        **lighting_params(style, lighting),
        paper=style.colours.paper,
        uv_scale=style.uv_scale,
        ink=style.colours.ink,
        texture_size=texture_size,
        highlight=style.highlights.colour,
        level_count=level_count,
        dark_shade=style.colours.dark_shade,
        light_shade=style.colours.light_shade,
        flags=style_flags(style),
        application_count=len(apps),
        stroke_kinds=len(style.hatching.strokes),
        footprint_scale=footprint_scale,
        app_transform=np.array([(a.offset[0], a.offset[1], 1.0 if a.swap else 0.0, 0.0) for a in apps]),
        app_interval=np.array([(a.start, a.end, 0.0, 0.0) for a in apps]),
    )
