"""Style files: a drawing style read from a small TOML file.

A style file (all keys optional):

    base = "ink"                      # a preset to start from (default "hatch")
    strokes = ["tapered_ink", "my_stroke.png"]   # built-in single strokes or PNGs (relative to the file)
    ink = [0.1, 0.1, 0.3]
    paper = [1.0, 0.98, 0.94]
    ambient = 0.1
    scale = 1.5                       # stroke-texture repeats per mesh UV unit
    seed = 3
    stroke_width = 3                  # drawn width: pixels at one texel per pixel, every mip level
    coverage = 0.3                    # fraction one application covers at its darkest
    filter = "exact"                  # threshold scheme only: exact, hardware, nearest, bilinear, aniso
    antialias = "none"                # threshold scheme only: none, smooth
    quality = "high"                  # draft, default, high, reference: supersampling, filter, antialias
    tone_floor = 0.2                  # the darkest tone; with tone_curve (a gamma, or "linear"),
    tone_curve = 1.5                  # the target tone_floor + (1 - tone_floor) * I ** gamma: the
                                      # applications and coverage are rebuilt for it
    texture_size = 512                # stroke texture edge (power of two) and mip level count
    texture_levels = 5
    surface = "base"                  # "paper" or "base" (the mesh's base colour)
    stroke_colors = "shades"          # "ink" or "shades" (darker / lighter shades of the surface)
    dark_shade = 0.3
    light_shade = 0.7
    dark_strokes = true
    light_strokes = true              # highlights as light strokes
    highlight = [1.0, 1.0, 1.0]       # light-stroke colour with stroke_colors = "ink"

    uv = "box"                        # "mesh", "box", "triplanar" or "field": what the strokes follow
    outline = true                    # silhouette and crease lines
    outline_width = 3                 # pixels at 1080p (scaled with the image height)
    crease_angle = 60                 # degrees the normal turns at a crease
    outline_wobble = 0.3              # 0: even lines; up to 1: varied by surface noise
    effects = ["my_pass"]             # registered passes asked for by name (vkhatch.graph.registry)
    [[applications]]                  # replaces the preset's applications
    start = 0.5
    end = 1.0
    swap = false
    offset = [0.0, 0.0]

    [brush]                           # uni-coloured strokes (over the base preset's brush, if any)
    shapes = ["dot", "my_brush.png"]  # built-in brushes (dot, tile, oil, daub) or PNGs
    text = "vkhatch"                  # or a word brush
    sizes = [1.0, 0.6]                # relative sizes of offset_scale
    offset_scale = [0.08, 0.08]       # the brushes' maximal relative width and height
    scale = 4.0                       # brush-texture repeats per mesh UV unit
    layout = "scatter"                # or "grid"
    coverage = 0.6
    overlap = 0.2
    angle = 0.0                       # largest rotation, degrees
    colors = "auto"                   # "texture", "screen" or "auto"
    light = 0.5                       # 0: unlit colours, 1: shaded at the anchor
    tone = false                      # strokes only where the anchor is darker than their threshold
    jitter = 0.1                      # per-stroke colour variation
    ground = "paper"                  # or "surface": the surface's own colour between strokes
    hatching = false                  # draw the style's hatching under the paint
    texture_size = 512                # the brush texture's edge and mip level count
    texture_levels = 5
    seed = 0                          # where the strokes fall
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from pathlib import Path

from vkhatch.checks import path_exists
from vkhatch.errors import InputError
from vkhatch.model.presets import PRESETS, preset_style
from vkhatch.model.quality import apply_quality
from vkhatch.model.style import Application, BrushStyle, HatchingStyle, schema
from vkhatch.model.tone import toned_style

# Style-file key -> (HatchingStyle field, kind), from the fields' schema (vkhatch.model.style.setting);
# kinds are checked, not coerced. "base", "strokes", "applications" and "brush" are read on their own.
FILE_FIELDS = {
    meta["file"] or name: (name, meta["kind"]) for name, meta in schema(HatchingStyle) if meta["file"] is not None
}
FILE_KEYS = {"base", "strokes", "applications", "brush", *FILE_FIELDS}
APPLICATION_KEYS = {"start", "end", "swap", "offset"}
# [brush] table key -> (BrushStyle field, kind); "shapes" are names or PNGs relative to the file.
BRUSH_FIELDS = {
    meta["file"] or name: (name, meta["kind"]) for name, meta in schema(BrushStyle) if meta["file"] is not None
}
BRUSH_KEYS = {"shapes", *BRUSH_FIELDS}


def _typed(key: str, value, kind: str):
    """The value of one style-file key, checked for its kind (a one-line error if not)."""
    is_number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind == "number" and is_number:
        return float(value)
    if kind == "integer" and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind == "boolean" and isinstance(value, bool):
        return value
    if kind == "text" and isinstance(value, str):
        return value
    if kind == "names" and isinstance(value, list) and all(isinstance(v, str) for v in value):
        return tuple(value)
    if kind == "curve" and (value == "linear" or is_number):
        return value if value == "linear" else float(value)
    lengths = {"colour": (3,), "pair": (2,), "numbers": range(1, 5)}
    if kind in lengths and isinstance(value, list) and len(value) in lengths[kind]:
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return tuple(float(v) for v in value)
    wanted = {"number": "a number", "integer": "a whole number", "boolean": "true or false", "text": "a string",
              "colour": "three numbers [r, g, b]", "pair": "two numbers [x, y]",
              "numbers": "a list of 1 to 4 numbers", "names": "a list of pass names", "curve": '"linear" or a gamma number'}[kind]  # fmt: skip
    raise InputError(f"{key} must be {wanted}, got {value!r}")


def style_named(name: str) -> HatchingStyle:
    """A preset by name, or a style file by path."""
    if name in PRESETS:
        return PRESETS[name]
    path = Path(name)
    if path.suffix.lower() == ".toml" or path_exists(path, "style file"):
        return load_style_file(path)
    raise InputError(f"unknown style {name!r}: presets are {', '.join(PRESETS)}, or give a .toml style file")


def as_style(value: object, argument: str = "style") -> HatchingStyle:
    """What users pass as a style: a HatchingStyle, a preset name, a style-file path (str or
    Path), or None for the default. Anything else is an InputError naming `argument`."""
    if value is None or isinstance(value, HatchingStyle):
        return preset_style(value, argument)
    if isinstance(value, (str, os.PathLike)):
        try:
            return style_named(os.fsdecode(value))
        except InputError as exc:
            raise InputError(f"{argument}: {exc}") from None
    raise InputError(
        f"{argument} must be a HatchingStyle, a preset name ({', '.join(PRESETS)}) or a .toml style file path, "
        f"got {type(value).__name__} {value!r}"
    )


def read_toml(path: Path, what: str) -> dict:
    """A TOML file's table; a missing, unreadable or malformed file is one line naming `what`."""
    try:
        return tomllib.loads(path.read_text())
    except RecursionError:
        raise InputError(f"{what} {str(path)!r} is nested too deeply to read") from None
    except FileNotFoundError:
        raise InputError(f"{what} {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {what} {str(path)!r}: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{what} {str(path)!r} is not valid TOML: {exc}") from None
    except ValueError as exc:  # a path with a NUL byte (from the API; argv cannot hold one)
        raise InputError(f"cannot read {what} {str(path)!r}: {exc}") from None


def load_style_file(path: str | Path) -> HatchingStyle:
    path = Path(path)
    data = read_toml(path, "style file")
    try:
        return style_from_table(data, path.parent)
    except InputError as exc:
        raise InputError(f"style file {str(path)!r}: {exc}") from None


def style_from_table(data: dict, folder: Path, base_key: str = "base") -> HatchingStyle:
    """A style from a style file's keys (checked, not coerced); stroke and brush PNGs are
    relative to `folder`. `base_key` names the key choosing the preset to start from."""
    unknown = set(data) - (FILE_KEYS - {"base"} | {base_key})
    if unknown:
        raise InputError(f"unknown keys: {', '.join(sorted(unknown))}")
    base_name = data.get(base_key, "hatch")
    if not isinstance(base_name, str) or base_name not in PRESETS:
        raise InputError(f"unknown {base_key} preset {base_name!r} ({', '.join(PRESETS)})")
    changes: dict = {}
    if "strokes" in data:
        strokes = data["strokes"]
        if not isinstance(strokes, list) or not all(isinstance(e, str) for e in strokes):
            raise InputError(f"strokes must be a list of names or PNG paths, got {strokes!r}")
        changes["strokes"] = tuple(_stroke_entry(e, folder) for e in strokes)
    for key, (field, kind) in FILE_FIELDS.items():
        if key in data:
            changes[field] = _typed(key, data[key], kind)
    if "applications" in data:
        entries = data["applications"]
        if not isinstance(entries, list):
            raise InputError("[[applications]] must be an array of tables")
        changes["applications"] = tuple(_application(entry) for entry in entries)
    if "brush" in data:
        changes["brush"] = _brush(data["brush"], PRESETS[base_name].brush, folder)
    style = dataclasses.replace(PRESETS[base_name], **changes)
    if {"tone_floor", "tone_curve"} & set(data) and "applications" not in data and style.draws_hatching:
        # A new tone target: the base's number of applications, rebuilt for it.
        toned = toned_style(style, len(style.tone.applications))
        style = toned if "coverage" not in data else dataclasses.replace(toned, coverage=style.texture.coverage)
    if style.quality is not None:  # the preset's filter and antialiasing, unless the table sets them
        own = {key: changes[key] for key in ("filter", "antialias") if key in changes}
        style = dataclasses.replace(apply_quality(style, style.quality), **own)
    return style


def _stroke_entry(entry: str, folder: Path) -> str:
    """Built-in names stay names; anything that looks like a file is resolved next to the style file."""
    if entry.lower().endswith(".png") or "/" in entry:
        path_exists(folder / entry, "stroke image")  # a name the system refuses (NUL, too long): one line here
        return str((folder / entry).resolve())
    return entry


def _brush(table, base: BrushStyle | None, folder: Path) -> BrushStyle:
    """A [brush] table over the base preset's brush (or the defaults)."""
    if not isinstance(table, dict):
        raise InputError("brush must be a [brush] table")
    unknown = set(table) - BRUSH_KEYS
    if unknown:
        raise InputError(f"unknown brush keys: {', '.join(sorted(unknown))}")
    changes: dict = {}
    if "shapes" in table:
        shapes = table["shapes"]
        if not isinstance(shapes, list) or not all(isinstance(e, str) for e in shapes):
            raise InputError(f"brush shapes must be a list of names or PNG paths, got {shapes!r}")
        changes["shapes"] = tuple(_stroke_entry(e, folder) for e in shapes)
    for key, (field, kind) in BRUSH_FIELDS.items():
        if key in table:
            changes[field] = _typed(f"brush {key}", table[key], kind)
    return dataclasses.replace(base if base is not None else BrushStyle(), **changes)


def _application(entry) -> Application:
    if not isinstance(entry, dict):
        raise InputError("each [[applications]] entry must be a table")
    unknown = set(entry) - APPLICATION_KEYS
    if unknown:
        raise InputError(f"unknown application keys: {', '.join(sorted(unknown))}")
    missing = {"start", "end"} - set(entry)
    if missing:
        raise InputError(f"each [[applications]] entry needs start and end (missing {', '.join(sorted(missing))})")
    offset = entry.get("offset", [0.0, 0.0])
    if not (isinstance(offset, list) and len(offset) == 2 and all(isinstance(v, (int, float)) for v in offset)):
        raise InputError(f"application offset must be two numbers, got {offset!r}")
    return Application(
        start=_typed("start", entry["start"], "number"),
        end=_typed("end", entry["end"], "number"),
        swap=_typed("swap", entry.get("swap", False), "boolean"),
        offset=(float(offset[0]), float(offset[1])),
    )
