"""Hatching styles: how the stroke texture is applied, as data that changes at run time."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from operator import attrgetter
from typing import Literal, get_args, get_type_hints

import numpy as np

from vkhatch.checks import choice, colour, finite, flag, integer, positive, real, vector
from vkhatch.errors import InputError
from vkhatch.model.effects import MIN_CREASE_ANGLE
from vkhatch.textures.brush_texture import check_brush_arguments
from vkhatch.textures.brushes import check_text
from vkhatch.textures.stroke_texture import (
    MAX_TEXTURE_SIZE,
    MIN_TEXTURE_SIZE,
    check_stroke_arguments,  # the generator's own argument rules
)

MAX_APPLICATIONS = 16
MAX_OUTLINE_WIDTH = 64.0  # pixels at 1080p (lines are capped at MAX_LINE_PIXELS on screen)
MAX_STROKE_KINDS = 8  # single strokes one lookup style may mix
# Stroke-texture filters (glsl/include/stroke_sampling.glsl, twins in vkhatch/reference/sampling.py):
# "exact" trilinear by hand (the default), "hardware" the sampler, "nearest" the nearest texel of the
# nearest level, "bilinear" in the nearest level, "aniso" trilinear taps along the footprint's major axis.
Filter = Literal["exact", "hardware", "nearest", "bilinear", "aniso"]
FILTERS: tuple[str, ...] = get_args(Filter)
# Threshold antialiasing: "none" the hard step, "smooth" a ramp as wide as the threshold's
# screen-space change (glsl/hatch.comp, after Freudenberg et al. 2002).
Antialias = Literal["none", "smooth"]
ANTIALIAS: tuple[str, ...] = get_args(Antialias)
QualityName = Literal["draft", "default", "high", "reference"]  # vkhatch/model/quality.py QUALITIES
QUALITY_NAMES: tuple[str, ...] = get_args(QualityName)
Scheme = Literal["threshold", "lookup"]  # strokes by thresholds of one texture, or by stroke lookup
SCHEMES: tuple[str, ...] = get_args(Scheme)
Surface = Literal["paper", "base"]  # what the strokes are drawn on: the paper or the base colour
SURFACES: tuple[str, ...] = get_args(Surface)
StrokeColors = Literal["ink", "shades"]  # the ink colour, or darker / lighter shades of the surface
STROKE_COLORS: tuple[str, ...] = get_args(StrokeColors)
BrushColors = Literal["auto", "texture", "screen"]
BRUSH_COLORS: tuple[str, ...] = get_args(BrushColors)
BrushGround = Literal["paper", "surface"]
BRUSH_GROUNDS: tuple[str, ...] = get_args(BrushGround)
# Surface parametrizations the hatching draws with (glsl/include/surface_uv.glsl): the mesh's
# UVs (the box projection for meshes without), the object-space box projection, triplanar,
# and UVs made on the host along the mesh's direction field (vkhatch/geometry/field_uv.py),
# which the raster pass draws in place of the mesh's own and the shaders read as mesh UVs.
UVMode = Literal["mesh", "box", "triplanar", "field"]
UV_MODES: tuple[str, ...] = get_args(UVMode)
SHADER_UV_MODES: tuple[str, ...] = ("mesh", "box", "triplanar")  # what the shaders tell apart (UV_MODE)
MESH_UV_MODES: tuple[str, ...] = ("mesh", "field")  # drawn from the uv and uv_deriv channels


def shader_uv_mode(mode: str) -> str:
    """The shaders' parametrization for a style's `uv`: field UVs are read as mesh UVs."""
    return "mesh" if mode == "field" else mode


def setting(default, kind: str, file: str | None = "", cli: str | None = None, help: str = "", flat: str | None = None):
    """A style field with its schema, the one place the style-file keys and the command
    line's style options are made from (vkhatch/io/style_file.py, vkhatch/app/cli.py): the
    style-file key (`file`; "" the setting's flat name; None: not a plain key) and the `kind` of
    value it holds there, the option --`cli` that sets it (None: none) with its `help`, and
    for a part's field its `flat` name (the HatchingStyle keyword; None: the field's own name)."""
    metadata = {"kind": kind, "file": file, "cli": cli, "help": help}
    if flat is not None:
        metadata["flat"] = flat
    return field(default=default, metadata=metadata)


def schema(cls) -> list[tuple[str, dict]]:
    """(flat name, its schema) of every setting of a style class declared with `setting`; a
    HatchingStyle's come from its parts and its own fields (see STYLE_FIELDS)."""
    entries = STYLE_FIELDS if cls is HatchingStyle else _part_fields(None, cls)
    return [(e.name, e.meta) for e in entries if "kind" in e.meta]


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
        start, end = real("application start", self.start), real("application end", self.end)
        if not (math.isfinite(start) and math.isfinite(end) and 0.0 <= start < end <= 1.0):
            raise InputError(f"application interval must satisfy 0 <= start < end <= 1, got [{self.start}, {self.end}]")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "swap", flag("application swap", self.swap))
        object.__setattr__(self, "offset", vector("application offset", self.offset, 2))

    def threshold(self, t: float) -> float:
        """The intensity below which a stroke of threshold t is drawn (stays in [start, end]).
        Elementwise on numpy arrays too (the reference passes them)."""
        return self.start + t * (self.end - self.start)


MAX_REPEATS = 1e6  # texture repeats per UV unit: beyond it (or below its inverse) the float32 UVs lose the strokes


def repeats(name: str, value: object) -> float:
    """A texture's repeats per UV unit: a number from 1 / MAX_REPEATS to MAX_REPEATS."""
    number = positive(name, value)
    if not 1.0 / MAX_REPEATS <= number <= MAX_REPEATS:
        raise InputError(
            f"{name} must be from {1.0 / MAX_REPEATS:g} to {MAX_REPEATS:g} repeats per UV unit, got {number:g}"
        )
    return number


@dataclass(frozen=True)
class BrushStyle:
    """Uni-coloured strokes from an offset brush texture (Buchin & Walther, "Stroke Colors &
    Pointillism"; glsl/brush.comp, vkhatch/textures/brush_texture.py).

    Every texel of a stroke reads the base colour at the stroke's anchor,
    ``newTex = Tex + (offset_texture(Tex * scale).xy - 0.5) * offset_scale / scale``, so
    each stroke is one colour however the base colour varies under it.

    - `shapes`: brushes (built-in "dot", "tile", "oil", "daub", or PNG paths); each stroke
      draws one. `text`: a word brush instead (the word rendered with Pillow's font).
    - `sizes`: relative sizes in (0, 1] of `offset_scale`, the brushes' maximal relative
      width and height (in repeats of the brush texture); `scale`: brush-texture repeats per
      unit of mesh UV (the seed's `scale`).
    - `layout` "scatter" (random points, up to `coverage`, each stroke at most `overlap`
      under earlier ones) or "grid" (a jittered grid: mosaics); `angle`: largest rotation.
    - `colors`: "texture" (the seed's: the mesh's own texture at newTex x the material
      colour: colours stay on the surface), "screen" (the lit base colour at the anchor's
      pixel: vertex colours, lighting) or "auto" (texture when the mesh has one).
    - `light`: 0 paints the colour as it is, 1 shades it by the light at the anchor
      (intensity, plus the highlight); `tone`: a stroke is painted only where the intensity
      at its anchor is below its threshold (fewer strokes where lit); `jitter`: each stroke's
      colour varied at random by up to +-jitter/2 per channel.
    - `ground`: what shows between strokes: the paper (or the hatching) or the surface's own
      colour, unquantized; `hatching`: draw the style's hatching too and multiply the paint
      onto it (otherwise the brush pass alone paints the mesh).
    """

    shapes: tuple[str, ...] = ("dot",)
    text: str = setting("", "text")
    sizes: tuple[float, ...] = setting((1.0,), "numbers")
    offset_scale: tuple[float, float] = setting((0.08, 0.08), "pair")
    scale: float = setting(4.0, "number")
    layout: str = setting("scatter", "text")
    coverage: float = setting(0.6, "number")
    overlap: float = setting(0.2, "number")
    angle: float = setting(0.0, "number")
    colors: BrushColors = setting("auto", "text")
    light: float = setting(0.0, "number")
    tone: bool = setting(False, "boolean")
    jitter: float = setting(0.0, "number")
    ground: BrushGround = setting("paper", "text")
    hatching: bool = setting(False, "boolean")
    texture_size: int = setting(512, "integer")
    texture_levels: int = setting(5, "integer")
    seed: int = setting(0, "integer")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        shapes = (self.shapes,) if isinstance(self.shapes, str) else self.shapes
        if not isinstance(shapes, (tuple, list)) or not 1 <= len(shapes) <= MAX_STROKE_KINDS:
            shapes = None
        if shapes is None or not all(isinstance(k, str) and k and not k.startswith("text:") for k in shapes):
            raise InputError(f"a brush needs 1 to {MAX_STROKE_KINDS} shapes (names or PNG paths), got {self.shapes!r}")
        set_(self, "shapes", tuple(shapes))
        if self.text != "":
            check_text(self.text)
        sizes = (self.sizes,) if isinstance(self.sizes, (int, float)) else self.sizes
        args = check_brush_arguments(self.texture_size, self.texture_levels, sizes, self.offset_scale, self.layout,
                         self.coverage, self.overlap, self.angle, self.seed)  # fmt: skip
        for name, value in zip(
            ("texture_size", "texture_levels", "sizes", "offset_scale", "layout", "coverage", "overlap", "angle",
             "seed"), args, strict=True
        ):  # fmt: skip
            set_(self, name, value)
        set_(self, "scale", repeats("brush scale", self.scale))
        choice("brush colors", self.colors, BRUSH_COLORS)
        choice("brush ground", self.ground, BRUSH_GROUNDS)
        set_(self, "light", finite("brush light", self.light, 0.0, 1.0))
        set_(self, "jitter", finite("brush jitter", self.jitter, 0.0, 1.0))
        set_(self, "tone", flag("brush tone", self.tone))
        set_(self, "hatching", flag("brush hatching", self.hatching))

    @property
    def brush_entries(self) -> tuple[str, ...]:
        """What the texture generator is given: the shapes, or the word brush."""
        return (f"text:{self.text}",) if self.text else self.shapes

    def texture_params(self) -> dict:
        """The brush-texture generator's arguments; equal params give the same texture."""
        return dict(
            shapes=self.brush_entries,
            sizes=self.sizes,
            offset_scale=self.offset_scale,
            size=self.texture_size,
            n_levels=self.texture_levels,
            layout=self.layout,
            coverage=self.coverage,
            overlap=self.overlap,
            angle=self.angle,
            seed=self.seed,
        )

    @property
    def needs_base_color(self) -> bool:
        """Screen-space colours (and "auto", for meshes without a texture) read the G-buffer's base colour."""
        return self.colors != "texture"


def as_brush(value: object) -> BrushStyle | None:
    if value is None or isinstance(value, BrushStyle):
        return value
    if isinstance(value, dict):
        unknown = set(value) - {f.name for f in dataclasses.fields(BrushStyle)}
        if not unknown:
            return BrushStyle(**value)
    raise InputError(f"brush must be a BrushStyle, a dict of its fields or None, got {value!r}")


# Offsets of the applications tone_applications makes: every layer of strokes in a direction
# shifted against the others, so their strokes fall independently of one another. Layers of
# one direction (even k: along u, odd k: swapped) lie at least 0.09 apart across their
# strokes (v, circularly): the last eight were chosen greedily to be as far as they can.
TONE_OFFSETS = (
    (0.0, 0.0), (0.0, 0.0), (0.37, 0.61), (0.71, 0.23), (0.13, 0.47), (0.53, 0.89), (0.29, 0.17), (0.83, 0.41),
    (0.69, 0.8), (0.2, 0.65), (0.7, 0.32), (0.51, 0.53), (0.41, 0.9), (0.81, 0.77), (0.97, 0.71), (0.3, 0.12),
)  # fmt: skip


def tone_intervals(n: int, floor: float, curve: str | float = "linear") -> tuple[tuple[float, float], ...]:
    """Intensity intervals (start, end), lightest first, of `n` applications that each darken
    by the same factor r = floor ** (1 / n): application k ends where the target tone
    floor + (1 - floor) * g(I) is r ** k. With strokes that cover each interval's texels
    linearly in the threshold, every application then takes the tone linearly from r ** k
    to r ** (k + 1) (layers falling independently multiply), so the tone follows the target:
    on the intervals' ends exactly, in between linearly (exactly for a linear target)."""
    tones = floor ** (np.arange(n + 1) / n)
    g = (tones - floor) / (1.0 - floor)
    ends = g if curve == "linear" else g ** (1.0 / float(curve))
    ends[0], ends[-1] = 1.0, 0.0
    return tuple((float(ends[k + 1]), float(ends[k])) for k in range(n))


def tone_applications(n: int, floor: float, curve: str | float = "linear") -> tuple[Application, ...]:
    """`n` applications on `tone_intervals`, alternately horizontal and vertical (light tones:
    one layer of horizontal strokes; then cross-hatching; dark tones add shifted layers)."""
    if not 1 <= n <= MAX_APPLICATIONS:
        raise InputError(f"a style needs 1 to {MAX_APPLICATIONS} applications, got {n}")
    return tuple(
        Application(start, end, swap=bool(k % 2), offset=TONE_OFFSETS[k])
        for k, (start, end) in enumerate(tone_intervals(n, floor, curve))
    )


#: The default tone target's darkest tone (the thresholding scheme's four layers reach it).
DEFAULT_TONE_FLOOR = 0.12
DEFAULT_APPLICATIONS = tone_applications(4, DEFAULT_TONE_FLOOR)


def as_names(what: str, value: object) -> tuple[str, ...]:
    """A tuple of distinct non-empty names (a list or tuple of strings)."""
    if isinstance(value, str) or not isinstance(value, (tuple, list)):
        raise InputError(f"{what} must be a list of names, got {value!r}")
    if not all(isinstance(v, str) and v for v in value) or len(set(value)) != len(value):
        raise InputError(f"{what} must be distinct non-empty names, got {list(value)!r}")
    return tuple(value)


def as_application(value: object, argument: str = "application") -> Application:
    """An Application, a (start, end[, swap[, offset]]) tuple or list, or a dict of those fields."""
    if isinstance(value, Application):
        return value
    if isinstance(value, dict):
        unknown = set(value) - {"start", "end", "swap", "offset"}
        missing = {"start", "end"} - set(value)
        if not unknown and not missing:
            return Application(**value)
    elif isinstance(value, (tuple, list)) and 2 <= len(value) <= 4:
        return Application(*value)
    raise InputError(
        f"{argument} must be an Application, a (start, end[, swap[, offset]]) tuple or a dict of those, got {value!r}"
    )


@dataclass(frozen=True)
class Hatching:
    """How the strokes are drawn. scheme "threshold": one prioritized stroke texture, ink
    baked in (glsl/hatch.comp), read through `filter` with `antialias` at each threshold.
    scheme "lookup": a stroke-lookup texture whose strokes draw the single strokes named in
    `strokes` (built-in kinds or PNG paths) (glsl/lookup_hatch.comp; it filters by hand).
    `dark_strokes`: draw the strokes where the intensity falls below the thresholds."""

    scheme: Scheme = "threshold"
    strokes: tuple[str, ...] = ("long_pencil",)
    filter: Filter = setting(
        "exact", "text", cli="filter", help="stroke texture filtering"
    )  # "exact": hand-written trilinear; "hardware": the sampler
    antialias: Antialias = setting(
        "none", "text", cli="antialias", help="threshold antialiasing: the hard step or a smooth one"
    )  # the hard step at each threshold, or a smooth one
    dark_strokes: bool = setting(True, "boolean")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        choice("scheme", self.scheme, SCHEMES)
        strokes = (self.strokes,) if isinstance(self.strokes, str) else self.strokes
        if not isinstance(strokes, (tuple, list)) or not 1 <= len(strokes) <= MAX_STROKE_KINDS:
            strokes = None
        if strokes is None or not all(isinstance(k, str) and k for k in strokes):
            raise InputError(
                f"a style needs 1 to {MAX_STROKE_KINDS} single strokes (names or PNG paths), got {self.strokes!r}"
            )
        set_(self, "strokes", tuple(strokes))
        set_(self, "dark_strokes", flag("dark_strokes", self.dark_strokes))
        choice("filter", self.filter, FILTERS)
        if self.filter != "exact" and self.scheme == "lookup":
            raise InputError(
                f"filter {self.filter!r} applies to the threshold scheme only (lookup styles filter by hand)"
            )
        choice("antialias", self.antialias, ANTIALIAS)
        if self.antialias != "none" and self.scheme == "lookup":
            raise InputError("antialias applies to the threshold scheme only")


@dataclass(frozen=True)
class StrokeTexture:
    """The prioritized stroke texture both schemes draw from (vkhatch/textures/stroke_texture.py):
    `size` texels at level 0 in `levels` mip levels (512 down to 16), strokes `stroke_width`
    texels wide on every level (hence roughly pixels on screen), one application covering
    `coverage` of the texture at its darkest (tone.needed_coverage), from `seed`."""

    size: int = setting(512, "integer", flat="texture_size")
    levels: int = setting(6, "integer", flat="texture_levels")
    stroke_width: float = setting(2.0, "number")
    coverage: float = setting(0.48, "number")
    seed: int = setting(0, "integer", cli="seed", help="stroke texture seed (default 0)")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        size, levels = integer("texture_size", self.size), integer("texture_levels", self.levels)
        if not MIN_TEXTURE_SIZE <= size <= MAX_TEXTURE_SIZE or size & (size - 1):
            raise InputError(
                f"texture_size must be a power of two from {MIN_TEXTURE_SIZE} to {MAX_TEXTURE_SIZE}, got {size}"
            )
        most_levels = (size // MIN_TEXTURE_SIZE).bit_length()  # the coarsest level keeps 16 texels
        if not 1 <= levels <= most_levels:
            raise InputError(f"texture_levels must be 1 to {most_levels} for texture_size {size}, got {levels}")
        set_(self, "size", size)
        set_(self, "levels", levels)
        set_(self, "stroke_width", real("stroke_width", self.stroke_width))
        set_(self, "coverage", real("coverage", self.coverage))
        set_(self, "seed", integer("seed", self.seed))
        try:
            check_stroke_arguments(self.size, self.levels, self.stroke_width, self.seed, self.coverage)
        except ValueError as exc:
            raise InputError(f"style: {str(exc).replace('max_coverage', 'coverage')}") from None

    def texture_params(self) -> dict:
        """The stroke-texture generator's arguments; equal params give the same texture."""
        return dict(
            size=self.size,
            n_levels=self.levels,
            stroke_width=self.stroke_width,
            seed=self.seed,
            max_coverage=self.coverage,
        )


@dataclass(frozen=True)
class Tone:
    """The tone the hatching draws: the applications of the stroke texture (Buchin &
    Walther's Tex0..Tex3, lightest first), built for the target tone at intensity I
    floor + (1 - floor) * g(I), g(I) = I ("linear") or I ** curve (a gamma); vkhatch/app/tone.py
    measures it."""

    applications: tuple[Application, ...] = DEFAULT_APPLICATIONS
    curve: str | float = setting("linear", "curve", flat="tone_curve")
    floor: float = setting(DEFAULT_TONE_FLOOR, "number", flat="tone_floor")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        applications = self.applications
        if isinstance(applications, (Application, dict)):
            applications = (applications,)
        if not isinstance(applications, (tuple, list)):
            raise InputError(f"applications must be a list of Application, got {applications!r}")
        set_(self, "applications", tuple(as_application(a, f"applications[{i}]") for i, a in enumerate(applications)))
        if not 1 <= len(self.applications) <= MAX_APPLICATIONS:
            raise InputError(f"a style needs 1 to {MAX_APPLICATIONS} applications, got {len(self.applications)}")
        set_(self, "floor", finite("tone_floor", self.floor, 0.0, 0.9))
        if self.curve != "linear":
            if isinstance(self.curve, str):
                raise InputError(f'tone_curve must be "linear" or a gamma number, got {self.curve!r}')
            set_(self, "curve", finite("tone_curve", self.curve, 0.2, 5.0))


@dataclass(frozen=True)
class Colours:
    """The surface tone under the strokes: the paper colour, or the mesh's base colour
    (material x vertex colours x texture). Stroke colours: the texture's ink / `ink`, or
    darker and lighter shades of the surface tone (dark_shade x tone; tone mixed toward
    white by light_shade)."""

    ink: tuple[float, float, float] = setting((0.0, 0.0, 0.0), "colour")
    paper: tuple[float, float, float] = setting((1.0, 1.0, 1.0), "colour")
    surface: Surface = setting("paper", "text")
    stroke_colors: StrokeColors = setting("ink", "text")
    dark_shade: float = setting(0.3, "number")
    light_shade: float = setting(0.7, "number")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("paper", "ink"):
            set_(self, name, colour(f"{name} colour", getattr(self, name)))
        choice("surface", self.surface, SURFACES)
        choice("stroke_colors", self.stroke_colors, STROKE_COLORS)
        for name in ("dark_shade", "light_shade"):
            set_(self, name, finite(name, getattr(self, name), 0.0, 1.0))


@dataclass(frozen=True)
class Highlights:
    """Light strokes (Buchin & Walther's highlights): drawn where the specular highlight
    rises above one minus the thresholds, in `colour` (with stroke_colors "ink")."""

    draw: bool = setting(False, "boolean", flat="light_strokes")
    colour: tuple[float, float, float] = setting((1.0, 1.0, 1.0), "colour", flat="highlight")

    def __post_init__(self) -> None:
        object.__setattr__(self, "draw", flag("light_strokes", self.draw))
        object.__setattr__(self, "colour", colour("highlight colour", self.colour))


@dataclass(frozen=True)
class Lines:
    """Outlines (glsl/outline.comp): silhouettes where depth jumps, creases where the normal
    turns by more than crease_angle degrees; lines `width` pixels wide at 1080p (scaled with
    the image height), thinner on lit sides, varied by `wobble` (0: even lines)."""

    draw: bool = setting(
        False,
        "boolean",
        flat="outline",
        cli="outline",
        help="draw silhouette and crease lines (default: as the style says; hatch and ink do)",
    )
    width: float = setting(
        3.0, "number", flat="outline_width", cli="outline-width", help="line width in pixels at 1080p (default 3)"
    )
    crease_angle: float = setting(60.0, "number")
    wobble: float = setting(0.0, "number", flat="outline_wobble")

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "draw", flag("outline", self.draw))
        set_(self, "width", finite("outline_width", self.width, 0.25, MAX_OUTLINE_WIDTH))
        set_(self, "crease_angle", finite("crease_angle", self.crease_angle, MIN_CREASE_ANGLE, 179.0))
        set_(self, "wobble", finite("outline_wobble", self.wobble, 0.0, 1.0))


# The parts a HatchingStyle is composed of, by the name of the style's field that holds each.
PARTS: dict[str, type] = {
    "hatching": Hatching,
    "texture": StrokeTexture,
    "tone": Tone,
    "colours": Colours,
    "highlights": Highlights,
    "lines": Lines,
}


@dataclass(frozen=True)
class StyleField:
    """One setting of a style as a style file and the flat keywords name it (`name`), where
    it lives (the part's field `part`, None for the style's own fields, and its `attribute`
    there), its type hint and its schema (vkhatch.model.style.setting; {} if none)."""

    name: str
    part: str | None
    attribute: str
    hint: object
    meta: dict


def _part_fields(part: str | None, cls: type) -> list[StyleField]:
    hints = get_type_hints(cls)
    return [
        StyleField(f.metadata.get("flat") or f.name, part, f.name, hints[f.name], dict(f.metadata)) for f in fields(cls)
    ]


@dataclass(frozen=True, init=False)
class HatchingStyle:
    """Everything the hatching passes need besides the G-buffer and the lights, composed of
    parts: `hatching` (the scheme: thresholds or stroke lookup), `texture` (the stroke
    texture), `tone` (the applications and the target tone), `colours` (paper, ink, surface),
    `highlights` (light strokes), `lines` (outlines) and `brush` (uni-coloured strokes, or
    None); and its own `ambient`, `uv`, `uv_scale`, `quality` and `effects`.

    A style is made from parts, from flat keywords (every setting of every part by its
    style-file name: `HatchingStyle(scheme="lookup", outline=True, outline_width=2)`), or
    both (flat keywords change the parts given); `dataclasses.replace` takes either too.
    Every flat name reads back as an attribute (`style.outline_width` is
    `style.lines.width`); `STYLE_FIELDS` lists them.
    """

    hatching: Hatching = Hatching()
    texture: StrokeTexture = StrokeTexture()
    tone: Tone = Tone()
    colours: Colours = Colours()
    highlights: Highlights = Highlights()
    lines: Lines = Lines()
    # Uni-coloured strokes (glsl/brush.comp): None draws none; a BrushStyle paints the mesh
    # with them, alone or over the hatching (BrushStyle.hatching).
    brush: BrushStyle | None = None
    ambient: float = setting(0.1, "number", cli="ambient", help="ambient intensity in [0, 1] (default 0.1)")
    uv_scale: float = setting(
        1.0, "number", file="scale", cli="scale", help="stroke-texture repeats per mesh UV unit (default 1)"
    )  # stroke-texture repeats per unit of mesh UV (of box units, for box / triplanar)
    uv: UVMode = setting(
        "mesh",
        "text",
        cli="uv",
        help="surface parametrization: the mesh's UVs (box projection without), box projection, triplanar, "
        "or field (along the surface's curvature directions)",
    )  # parametrization
    # A quality preset (vkhatch/model/quality.py) the style asks for: its supersampling applies where
    # the style is rendered (its filter and antialias are set with it by apply_quality); None: none.
    quality: QualityName | None = setting(None, "text")
    # Registered passes (vkhatch.graph.registry) this style asks for by name, e.g. a post
    # effect of one's own; the planner refuses a name no frame can run.
    effects: tuple[str, ...] = setting((), "names")

    def __init__(self, **values) -> None:
        changes: dict[str, dict] = {}
        for key, value in values.items():
            if key in OWN_FIELDS:
                continue
            where = FLAT_FIELDS.get(key)
            if where is None:
                raise TypeError(f"HatchingStyle() got an unexpected keyword argument {key!r}")
            changes.setdefault(where.part, {})[where.attribute] = value
        for f in fields(HatchingStyle):
            value = values.get(f.name, f.default)
            cls = PARTS.get(f.name)
            if cls is not None:
                if not isinstance(value, cls):
                    raise InputError(f"{f.name} must be a vkhatch.model.style.{cls.__name__}, got {value!r}")
                if f.name in changes:
                    value = dataclasses.replace(value, **changes[f.name])
            object.__setattr__(self, f.name, value)
        self.__post_init__()

    def texture_params(self) -> dict:
        """The stroke-texture generator's arguments; equal params give the same texture."""
        return self.texture.texture_params()

    @property
    def needs_base_color(self) -> bool:
        """Whether the G-buffer must carry the base colour for this style."""
        if self.brush is not None and self.brush.needs_base_color:
            return True
        return self.colours.surface == "base"  # shades of the paper need no base colour

    @property
    def draws_hatching(self) -> bool:
        """Whether the scheme's hatching pass runs (a brush style paints alone unless it asks for it)."""
        return self.brush is None or self.brush.hatching

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # frozen: normalized values (floats, tuples) are stored once, here
        set_(self, "ambient", finite("ambient", self.ambient, 0.0, 1.0))
        set_(self, "brush", as_brush(self.brush))
        set_(self, "effects", as_names("effects", self.effects))
        set_(self, "uv_scale", repeats("uv_scale", self.uv_scale))
        choice("uv", self.uv, UV_MODES)
        if self.quality is not None:
            choice("quality", self.quality, QUALITY_NAMES)
        # Both read the mesh UVs' derivatives; the projections carry only their rates.
        if self.uv not in MESH_UV_MODES and self.hatching.antialias != "none":
            raise InputError(
                f"antialias = {self.hatching.antialias!r} needs uv = 'mesh' or 'field' (the UV derivatives), got uv = {self.uv!r}"
            )
        if self.uv not in MESH_UV_MODES and self.hatching.filter == "aniso":
            raise InputError(
                f"filter = 'aniso' needs uv = 'mesh' or 'field' (the UV derivatives), got uv = {self.uv!r}"
            )


OWN_FIELDS = {f.name for f in fields(HatchingStyle)}
#: Every setting of a style by its flat name, in declaration order: each part's, then the style's own.
STYLE_FIELDS: tuple[StyleField, ...] = (
    *(entry for name, cls in PARTS.items() for entry in _part_fields(name, cls)),
    *(entry for entry in _part_fields(None, HatchingStyle) if entry.attribute not in PARTS),
)
FLAT_FIELDS: dict[str, StyleField] = {entry.name: entry for entry in STYLE_FIELDS if entry.part is not None}
# Each part's setting reads back by its flat name too (style.outline_width is style.lines.width).
for _entry in FLAT_FIELDS.values():
    setattr(HatchingStyle, _entry.name, property(attrgetter(f"{_entry.part}.{_entry.attribute}")))
