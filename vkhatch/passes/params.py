"""The passes' parameters as typed dataclasses (std140 uniform blocks, vkhatch/gpu/std140.py),
and the host-side `Lighting` they are made from."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vkhatch.errors import InputError
from vkhatch.gpu.std140 import uniform
from vkhatch.scene import Material
from vkhatch.style import MAX_APPLICATIONS, HatchingStyle

MAX_LIGHTS = 8
NO_SURFACE = -1.0  # the light image's intensity where no mesh is (real intensities are in [0, 1])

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
        try:
            lights = np.asarray(self.lights, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"view-space lights must be numbers, (L, 8), got {self.lights!r}") from None
        if lights.size % 8:
            raise InputError(
                f"view-space lights must be (L, 8) as Light.view_space gives them, got shape {lights.shape}"
            )
        lights = lights.reshape(-1, 8)
        if len(lights) > MAX_LIGHTS:
            raise InputError(f"at most {MAX_LIGHTS} lights, got {len(lights)}")
        if not np.isfinite(lights).all():
            raise InputError("view-space lights must be finite numbers")
        tan = tuple(float(v) for v in self.view_tan)
        if len(tan) != 2 or not all(np.isfinite(v) and v > 0 for v in tan):
            raise InputError(f"view_tan must be two positive numbers, got {self.view_tan!r}")
        # The passes get float32, and GPUs (lavapipe too) flush float32 denormals to zero:
        # keep the values they see, so the float64 twins light alike (a light of strength
        # 1e-104, or at z = 1e-45, is 0 there).
        seen = lights.astype(np.float32)
        seen[np.abs(seen) < np.finfo(np.float32).tiny] = 0.0
        object.__setattr__(self, "lights", seen.astype(np.float64))
        object.__setattr__(self, "view_tan", tuple(float(np.float32(v)) for v in tan))


@dataclass(frozen=True)
class LightingParams:
    """Blinn-Phong over the G-buffer (glsl/include/lighting.glsl)."""

    view_tan: tuple = uniform("vec2", (1.0, 1.0), doc="tan of half the field of view in x and y")
    ambient: float = uniform("float", 0.1)
    specular: float = uniform("float", 0.0, doc="specular strength")
    shininess: float = uniform("float", 32.0)
    light_count: int = uniform("int", 0)
    lights: np.ndarray = uniform("vec4", count=2 * MAX_LIGHTS, doc="per light: (xyz, intensity), (kind, 1/range^2)")


def lighting_params(style: HatchingStyle, lighting: Lighting) -> dict:
    material = lighting.material
    return dict(
        view_tan=lighting.view_tan,
        ambient=style.ambient,
        specular=material.specular,
        shininess=material.shininess,
        light_count=len(lighting.lights),
        lights=lighting.lights.reshape(-1, 4),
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
    flags = FLAG_SURFACE_FROM_BASE if style.surface == "base" else 0
    flags |= FLAG_SHADES_OF_BASE if style.stroke_colors == "shades" else 0
    flags |= FLAG_DARK_STROKES if style.dark_strokes else 0
    flags |= FLAG_LIGHT_STROKES if style.light_strokes else 0
    return flags


def stroke_params(
    style: HatchingStyle, lighting: Lighting, texture_size: int, level_count: int, footprint_scale: float = 1.0
) -> StrokeParams:
    """The stroke passes' parameters; `footprint_scale` (the supersampling factor) scales the
    UV derivatives the level of detail is chosen from, so that a supersampled frame draws the
    strokes of the output pixel's footprint, not finer ones."""
    apps = style.applications
    return StrokeParams(
        **lighting_params(style, lighting),
        paper=style.paper,
        uv_scale=style.uv_scale,
        ink=style.ink,
        texture_size=texture_size,
        highlight=style.highlight,
        level_count=level_count,
        dark_shade=style.dark_shade,
        light_shade=style.light_shade,
        flags=style_flags(style),
        application_count=len(apps),
        stroke_kinds=len(style.strokes),
        footprint_scale=footprint_scale,
        app_transform=np.array([(a.offset[0], a.offset[1], 1.0 if a.swap else 0.0, 0.0) for a in apps]),
        app_interval=np.array([(a.start, a.end, 0.0, 0.0) for a in apps]),
    )
