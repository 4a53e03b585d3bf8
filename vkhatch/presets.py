"""Named drawing styles, and styles read from a small TOML file.

A style file (all keys optional):

    base = "ink"                      # a preset to start from (default "hatch")
    strokes = ["tapered_ink", "my_stroke.png"]   # built-in single strokes or PNGs (relative to the file)
    ink = [0.1, 0.1, 0.3]
    paper = [1.0, 0.98, 0.94]
    ambient = 0.1
    scale = 1.5                       # stroke-texture repeats per mesh UV unit
    seed = 3
    stroke_width = 3                  # texels on every mip level
    coverage = 0.3                    # fraction one application covers at its darkest
    filter = "exact"                  # threshold scheme only

    [[applications]]                  # replaces the preset's applications
    start = 0.5
    end = 1.0
    swap = false
    offset = [0.0, 0.0]
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

from vkhatch.errors import InputError
from vkhatch.style import Application, HatchingStyle

# Lookup strokes are wider (3-4 texels) so the single stroke's shape shows; the coarsest
# level must stay at least 8 stroke widths wide, hence 5 levels (512 down to 32).
_LOOKUP = dict(scheme="lookup", stroke_width=3.0, coverage=0.3, texture_levels=5)

PRESETS: dict[str, HatchingStyle] = {
    "hatch": HatchingStyle(),
    "pencil": HatchingStyle(**_LOOKUP, strokes=("long_pencil", "short_pencil"), ink=(0.22, 0.22, 0.25)),
    "ink": HatchingStyle(**_LOOKUP, strokes=("tapered_ink",)),
    "charcoal": HatchingStyle(**{**_LOOKUP, "stroke_width": 4.0}, strokes=("charcoal",), ink=(0.05, 0.04, 0.04)),
    "brush": HatchingStyle(**{**_LOOKUP, "stroke_width": 4.0}, strokes=("dry_brush",), ink=(0.1, 0.08, 0.12)),
    "dots": HatchingStyle(**_LOOKUP, strokes=("dotted",)),
}

FILE_KEYS = {
    "base", "strokes", "ink", "paper", "ambient", "scale", "seed", "stroke_width", "coverage", "filter", "applications",
}  # fmt: skip
APPLICATION_KEYS = {"start", "end", "swap", "offset"}


def style_named(name: str) -> HatchingStyle:
    """A preset by name, or a style file by path."""
    if name in PRESETS:
        return PRESETS[name]
    path = Path(name)
    if path.suffix.lower() == ".toml" or path.exists():
        return load_style_file(path)
    raise InputError(f"unknown style {name!r}: presets are {', '.join(PRESETS)}, or give a .toml style file")


def load_style_file(path: str | Path) -> HatchingStyle:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"style file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read style file {str(path)!r}: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"style file {str(path)!r} is not valid TOML: {exc}") from None
    unknown = set(data) - FILE_KEYS
    if unknown:
        raise InputError(f"style file {str(path)!r} has unknown keys: {', '.join(sorted(unknown))}")
    base_name = data.get("base", "hatch")
    if base_name not in PRESETS:
        raise InputError(f"style file {str(path)!r}: unknown base preset {base_name!r} ({', '.join(PRESETS)})")
    changes: dict = {}
    try:
        if "strokes" in data:
            changes["strokes"] = tuple(_stroke_entry(str(s), path.parent) for s in data["strokes"])
        for key in ("ink", "paper"):
            if key in data:
                changes[key] = tuple(float(v) for v in data[key])
        for key, field in (
            ("ambient", "ambient"),
            ("scale", "uv_scale"),
            ("stroke_width", "stroke_width"),
            ("coverage", "coverage"),
        ):
            if key in data:
                changes[field] = float(data[key])
        if "seed" in data:
            changes["seed"] = int(data["seed"])
        if "filter" in data:
            changes["filter"] = str(data["filter"])
        if "applications" in data:
            changes["applications"] = tuple(_application(entry, path) for entry in data["applications"])
        style = dataclasses.replace(PRESETS[base_name], **changes)
    except (TypeError, ValueError) as exc:
        raise InputError(f"style file {str(path)!r}: {str(exc).splitlines()[0]}") from None
    return style


def _stroke_entry(entry: str, folder: Path) -> str:
    """Built-in names stay names; anything that looks like a file is resolved next to the style file."""
    if entry.lower().endswith(".png") or "/" in entry:
        return str((folder / entry).resolve())
    return entry


def _application(entry: dict, path: Path) -> Application:
    if not isinstance(entry, dict):
        raise InputError(f"style file {str(path)!r}: each [[applications]] entry must be a table")
    unknown = set(entry) - APPLICATION_KEYS
    if unknown:
        raise InputError(f"style file {str(path)!r}: unknown application keys: {', '.join(sorted(unknown))}")
    return Application(
        start=float(entry["start"]),
        end=float(entry["end"]),
        swap=bool(entry.get("swap", False)),
        offset=tuple(float(v) for v in entry.get("offset", (0.0, 0.0))),
    )
