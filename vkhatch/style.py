"""Hatching styles: how the stroke texture is applied, as data that changes at run time."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vkhatch.errors import InputError

MAX_APPLICATIONS = 8  # glsl/hatch.comp: MAX_APPLICATIONS
MAX_STROKE_KINDS = 8  # single strokes one lookup style may mix
FILTERS = ("exact", "hardware")
SCHEMES = ("threshold", "lookup")
SURFACES = ("paper", "base")
STROKE_COLORS = ("ink", "shades")


@dataclass(frozen=True)
class Application:
    """One application of the stroke texture (Buchin & Walther's Tex0..Tex3).

    Its coordinates are the surface UV, swapped (u <-> v, turning horizontal strokes
    vertical) if `swap`, then translated by `offset`. It owns the intensity interval
    [start, end]: a stroke with threshold t is drawn where
    intensity < start + t * (end - start).
    """

    start: float
    end: float
    swap: bool = False
    offset: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and math.isfinite(self.end) and 0.0 <= self.start < self.end <= 1.0):
            raise InputError(f"application interval must satisfy 0 <= start < end <= 1, got [{self.start}, {self.end}]")
        if len(self.offset) != 2 or not all(math.isfinite(v) for v in self.offset):
            raise InputError(f"application offset must be two finite numbers, got {self.offset!r}")

    def threshold(self, t: float) -> float:
        """The intensity below which a stroke of threshold t is drawn (stays in [start, end]).
        Elementwise on numpy arrays too (the reference passes them)."""
        return self.start + t * (self.end - self.start)


# Light tones: one layer of horizontal strokes; mid tones add a vertical layer (cross-hatching);
# dark tones add a second, shifted layer in each direction.
DEFAULT_APPLICATIONS = (
    Application(0.75, 1.0),
    Application(0.5, 0.75, swap=True),
    Application(0.25, 0.5, offset=(0.37, 0.61)),
    Application(0.0, 0.25, swap=True, offset=(0.71, 0.23)),
)


@dataclass(frozen=True)
class HatchingStyle:
    """Everything the hatching passes need besides the G-buffer and the lights.

    scheme "threshold": one prioritized stroke texture, ink baked in (glsl/hatch.comp).
    scheme "lookup": a stroke-lookup texture whose strokes draw the single strokes named
    in `strokes` (built-in kinds or PNG paths) in colour `ink` (glsl/lookup_hatch.comp).
    """

    scheme: str = "threshold"
    strokes: tuple[str, ...] = ("long_pencil",)
    ink: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # Surface tone under the strokes: the paper colour, or the mesh's base colour
    # (material x vertex colours x texture). Stroke colours: the texture's ink / `ink`, or
    # darker and lighter shades of the surface tone (dark_shade x tone; tone mixed toward
    # white by light_shade).
    surface: str = "paper"
    stroke_colors: str = "ink"
    dark_shade: float = 0.3
    light_shade: float = 0.7
    dark_strokes: bool = True  # where intensity falls below the thresholds
    light_strokes: bool = False  # where the specular highlight rises above one minus them
    highlight: tuple[float, float, float] = (1.0, 1.0, 1.0)  # light-stroke colour, with stroke_colors "ink"
    applications: tuple[Application, ...] = DEFAULT_APPLICATIONS
    paper: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.1
    uv_scale: float = 1.0  # stroke-texture repeats per unit of mesh UV
    texture_size: int = 512
    texture_levels: int = 6  # 512 down to 16 texels
    stroke_width: float = 2.0  # texels, on every mip level, hence roughly pixels on screen
    coverage: float = 0.35  # fraction of the texture one application covers at its darkest
    seed: int = 0
    filter: str = "exact"  # "exact": hand-written trilinear (matches the reference); "hardware": the sampler

    def texture_params(self) -> dict:
        """The stroke-texture generator's arguments; equal params give the same texture."""
        return dict(
            size=self.texture_size,
            n_levels=self.texture_levels,
            stroke_width=self.stroke_width,
            seed=self.seed,
            max_coverage=self.coverage,
        )

    @property
    def needs_base_color(self) -> bool:
        """Whether the G-buffer must carry the base colour for this style."""
        return self.surface == "base"  # shades of the paper need no base colour

    def __post_init__(self) -> None:
        if not 1 <= len(self.applications) <= MAX_APPLICATIONS:
            raise InputError(f"a style needs 1 to {MAX_APPLICATIONS} applications, got {len(self.applications)}")
        if len(self.paper) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in self.paper):
            raise InputError(f"paper colour must be three numbers in [0, 1], got {self.paper!r}")
        if not (math.isfinite(self.ambient) and 0.0 <= self.ambient <= 1.0):
            raise InputError(f"ambient must be in [0, 1], got {self.ambient!r}")
        if not (math.isfinite(self.uv_scale) and self.uv_scale > 0):
            raise InputError(f"uv_scale must be a positive number, got {self.uv_scale!r}")
        if self.scheme not in SCHEMES:
            raise InputError(f"scheme must be one of {', '.join(SCHEMES)}, got {self.scheme!r}")
        if not 1 <= len(self.strokes) <= MAX_STROKE_KINDS or not all(isinstance(k, str) and k for k in self.strokes):
            raise InputError(
                f"a style needs 1 to {MAX_STROKE_KINDS} single strokes (names or PNG paths), got {self.strokes!r}"
            )
        if len(self.ink) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in self.ink):
            raise InputError(f"ink colour must be three numbers in [0, 1], got {self.ink!r}")
        if self.surface not in SURFACES:
            raise InputError(f"surface must be one of {', '.join(SURFACES)}, got {self.surface!r}")
        if self.stroke_colors not in STROKE_COLORS:
            raise InputError(f"stroke_colors must be one of {', '.join(STROKE_COLORS)}, got {self.stroke_colors!r}")
        for name in ("dark_shade", "light_shade"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise InputError(f"{name} must be in [0, 1], got {value!r}")
        if len(self.highlight) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in self.highlight):
            raise InputError(f"highlight colour must be three numbers in [0, 1], got {self.highlight!r}")
        if self.filter not in FILTERS:
            raise InputError(f"filter must be one of {', '.join(FILTERS)}, got {self.filter!r}")
        if self.filter == "hardware" and self.scheme == "lookup":
            raise InputError("the hardware filter applies to the threshold scheme only (lookup styles filter by hand)")
        from vkhatch.textures.stroke_texture import _validate  # the generator's own argument rules

        try:
            _validate(self.texture_size, self.texture_levels, self.stroke_width, self.seed, self.coverage)
        except ValueError as exc:
            raise InputError(f"style: {exc}") from None
