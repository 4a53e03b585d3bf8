"""One style schema: the style-file keys and the command line's style options are made from
the style fields' metadata (vkhatch.model.style.setting), and every documented key loads."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import vkhatch.io.style_file as style_file
from vkhatch.app.cli import STYLE_OPTIONS, build_parser, restyle_from_args
from vkhatch.io.style_file import BRUSH_KEYS, FILE_FIELDS, FILE_KEYS, load_style_file
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import STYLE_FIELDS, BrushStyle, HatchingStyle, schema

ROOT = Path(__file__).resolve().parents[1]
READ_ON_THEIR_OWN = {"scheme", "strokes", "applications", "brush"}  # by the loader's own code


def documented_example() -> str:
    """The style file the loader's docstring documents, every key in it, made loadable
    (built-in strokes for the example's own PNGs, no effect passes)."""
    block = style_file.__doc__.split("A style file (all keys optional):", 1)[1]
    text = "\n".join(line[4:] if line.startswith("    ") else line for line in block.splitlines())
    return (
        text.replace('"my_stroke.png"', '"short_pencil"')
        .replace(', "my_brush.png"', "")
        .replace('effects = ["my_pass"]', "effects = []")
    )


def keys_of(text: str, table: str | None) -> set[str]:
    """The keys of the top level (table None) or of one [table] of a TOML text."""
    import tomllib

    data = tomllib.loads(text)
    return set(data if table is None else data[table])


def test_every_style_field_has_a_schema_or_is_read_on_its_own():
    hatching = {name for name, _ in schema(HatchingStyle)}
    assert hatching | READ_ON_THEIR_OWN == {entry.name for entry in STYLE_FIELDS}
    assert {name for name, _ in schema(BrushStyle)} | {"shapes"} == {f.name for f in dataclasses.fields(BrushStyle)}


def test_every_documented_key_loads(tmp_path):
    text = documented_example()
    assert keys_of(text, None) - {"applications", "brush"} == FILE_KEYS - {"applications", "brush"}
    assert keys_of(text, "brush") == BRUSH_KEYS  # every key is documented, and no other
    path = tmp_path / "every_key.toml"
    path.write_text(text)
    style = load_style_file(path)
    data = __import__("tomllib").loads(text)
    for key, (name, kind) in FILE_FIELDS.items():
        if key not in ("tone_floor", "tone_curve", "quality", "filter", "antialias"):  # rebuild what they set
            assert getattr(style, name) == style_file._typed(key, data[key], kind), key
    docs = (ROOT / "docs" / "styles.md").read_text()
    for key in FILE_KEYS | BRUSH_KEYS:
        assert f"{key} =" in docs or f"[{key}]" in docs, f"docs/styles.md does not show the style-file key {key}"


@pytest.mark.parametrize(("name", "option", "kwargs"), STYLE_OPTIONS, ids=[o for _, o, _ in STYLE_OPTIONS])
def test_each_style_option_sets_its_field(name, option, kwargs):
    base = PRESETS["hatch"]
    if "choices" in kwargs:
        value = next(v for v in kwargs["choices"] if v != getattr(base, name))
        argv = [option, value]
    elif kwargs.get("type") is int:
        value, argv = 7, [option, "7"]
    elif kwargs.get("type") is float:
        value, argv = 0.25, [option, "0.25"]
    else:  # a flag: --outline / --no-outline
        value = not getattr(base, name)
        argv = [option if value else f"--no-{option[2:]}"]
    args = build_parser().parse_args(["render", *argv])
    assert getattr(restyle_from_args(args, base), name) == value
    assert option in build_parser()._subparsers._group_actions[0].choices["render"].format_help()
