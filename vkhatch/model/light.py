"""Lights and materials: what lights a scene, and how the compute passes receive them
(`Lighting`: the lights in view space with the material's specular terms)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vkhatch.checks import FLOAT32_MAX, colour, flag, real, vector, world_length, world_vector
from vkhatch.errors import InputError
from vkhatch.model.depth import DEFAULT_DEPTH_TERMS
from vkhatch.model.effects import MAX_LIGHTS


def _unit(v, what: str) -> np.ndarray:
    """Three finite numbers, not all zero, scaled to length 1 (without overflow for huge ones)."""
    a = np.array(vector(what, v), dtype=np.float64)
    largest = float(np.max(np.abs(a)))
    if largest == 0:
        raise InputError(f"{what} must not be the zero vector")
    a /= largest
    return a / np.linalg.norm(a)


@dataclass(frozen=True)
class Light:
    """A directional light (`direction` points from the surface toward the light, world
    space) or, when `position` is given, a point light there. A point light with a
    `range` fades as intensity / (1 + (distance / range)^2); without one it does not fade.
    `shadows`: the light casts shadows (a shadow map is rendered from it, vkhatch/rendering/
    shadows.py); without, it lights every point by n.l alone and no map is allocated.
    """

    direction: tuple[float, float, float] = (-0.55, 0.7, 0.45)
    intensity: float = 0.9
    position: tuple[float, float, float] | None = None
    range: float | None = None
    shadows: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "shadows", flag("light shadows", self.shadows))
        object.__setattr__(self, "direction", tuple(float(c) for c in _unit(self.direction, "light direction")))
        intensity = real("light intensity", self.intensity)
        if not (math.isfinite(intensity) and intensity >= 0):
            raise InputError(f"light intensity must be a finite number >= 0, got {self.intensity!r}")
        if intensity > FLOAT32_MAX:
            raise InputError(f"light intensity {intensity:g} is beyond the float32 range the GPU uses")
        object.__setattr__(self, "intensity", intensity)
        if self.position is not None:
            object.__setattr__(self, "position", world_vector("light position", self.position))
        if self.range is not None:  # 1 / range^2 goes to the GPU
            object.__setattr__(self, "range", world_length("light range", self.range))

    @property
    def is_point(self) -> bool:
        return self.position is not None

    def view_space(self, view: np.ndarray) -> np.ndarray:
        """The 8 floats the shaders read: xyz (direction or position, view space), intensity,
        kind (0 directional, 1 point), 1 / range^2 (0: no fade), 0, 0."""
        if self.is_point:
            xyz = (view @ np.array([*self.position, 1.0]))[:3]
            inverse_range2 = 0.0 if self.range is None else 1.0 / self.range**2
            return np.array([*xyz, self.intensity, 1.0, inverse_range2, 0.0, 0.0])
        xyz = view[:3, :3] @ np.asarray(self.direction)
        return np.array([*xyz, self.intensity, 0.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Material:
    """The mesh's surface: base colour (times vertex colours and texture, if any) and a
    Blinn-Phong specular term of strength `specular` and exponent `shininess`."""

    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    specular: float = 0.0
    shininess: float = 32.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "color", colour("material colour", self.color))
        specular = real("specular strength", self.specular)
        if not (math.isfinite(specular) and specular >= 0):
            raise InputError(f"specular strength must be a finite number >= 0, got {self.specular!r}")
        if specular > FLOAT32_MAX:
            raise InputError(f"specular strength {specular:g} is beyond the float32 range the GPU uses")
        shininess = real("shininess", self.shininess)
        if not (math.isfinite(shininess) and 1.0 <= shininess <= 4096.0):
            raise InputError(f"shininess must be in [1, 4096], got {self.shininess!r}")
        object.__setattr__(self, "specular", specular)
        object.__setattr__(self, "shininess", shininess)


def as_material(value: object, argument: str = "material") -> Material:
    """A Material, or None for the default one; anything else is refused naming `argument`."""
    if value is None:
        return Material()
    if isinstance(value, Material):
        return value
    raise InputError(f"{argument} must be a vkhatch.Material, got {type(value).__name__} {value!r}")


@dataclass(frozen=True, eq=False)
class Lighting:
    """What the passes need to light a G-buffer: lights in view space (L, 8) as
    `Light.view_space` gives them, the material, and tan(fov/2) in x and y (to place
    pixels in view space from their depth).

    Shadows (vkhatch/model/shadows.py): a casting light's row holds its first shadow-map
    layer + 1 and its layer count in columns 6 and 7 (0 and 0: it casts none);
    `shadow_tiles` (T, 24) holds each layer's view -> light view matrix (16, row-major), its
    frame (x, y scale, 1 / far, 1 for a perspective face) and its depth unit (a texel's depth,
    near / far of a perspective face, 0, 0); `shadow_size` the layers' texels per side (the PCF kernel is a pass variant, SHADOW_RADIUS)."""

    lights: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))
    material: Material = field(default_factory=Material)
    view_tan: tuple[float, float] = (1.0, 1.0)
    shadow_tiles: np.ndarray = field(default_factory=lambda: np.zeros((0, 24)))
    shadow_size: int = 0
    depth_terms: tuple[float, float] = DEFAULT_DEPTH_TERMS  # the G-buffer's (vkhatch/model/depth.py)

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
        terms = tuple(float(np.float32(v)) for v in self.depth_terms)
        if len(terms) != 2 or not all(np.isfinite(v) and v > 0 for v in terms):
            raise InputError(f"depth_terms must be two positive numbers, got {self.depth_terms!r}")
        object.__setattr__(self, "depth_terms", terms)
