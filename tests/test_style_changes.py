"""The graph detects what a style change rebuilds: every style field, changed one at a time on
a renderer that has drawn frames already, gives the picture a fresh renderer draws in that
style. A pass whose pipeline, descriptors or recorded clear went stale would differ."""

from __future__ import annotations

import contextlib
import dataclasses

import numpy as np
import pytest
from plugin_pass import plugin_pass

from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import STYLE_FIELDS, BrushStyle, HatchingStyle
from vkhatch.rendering.renderer import Renderer

SIZE = (64, 48)
LIGHT = (0.6, 0.8, 0.5)

# (base preset, field, new value): each field where it shows (lookup-only fields on a lookup
# style, brush fields on a brush style).
HATCHING_CHANGES = [
    ("pencil", "scheme", "threshold"),
    ("ink", "strokes", ("short_pencil", "tapered_ink")),
    ("hatch", "ink", (0.2, 0.1, 0.5)),
    ("hatch", "surface", "base"),
    ("hatch", "stroke_colors", "shades"),
    ("hatch", "dark_shade", 0.6),
    ("hatch", "light_shade", 0.9),
    ("hatch", "dark_strokes", False),
    ("hatch", "light_strokes", True),
    ("hatch", "highlight", (1.0, 0.2, 0.2)),
    ("hatch", "applications", PRESETS["hatch"].applications[:2]),
    ("hatch", "paper", (1.0, 0.9, 0.8)),
    ("hatch", "ambient", 0.3),
    ("hatch", "uv_scale", 2.0),
    ("hatch", "uv", "box"),
    ("ink", "uv", "triplanar"),
    ("hatch", "texture_size", 1024),
    ("hatch", "texture_levels", 5),
    ("hatch", "stroke_width", 1.5),
    ("hatch", "coverage", 0.3),
    ("hatch", "seed", 5),
    ("hatch", "filter", "hardware"),
    ("hatch", "filter", "aniso"),
    ("hatch", "antialias", "smooth"),
    ("hatch", "quality", "draft"),
    ("hatch", "outline", False),
    ("pencil", "outline", True),
    ("hatch", "outline_width", 6.0),
    ("hatch", "crease_angle", 30.0),
    ("hatch", "outline_wobble", 0.5),
    ("hatch", "brush", PRESETS["pointillism"].brush),
    ("pointillism", "brush", None),
    ("hatch", "tone_curve", 1.5),
    ("hatch", "tone_floor", 0.3),
    ("hatch", "effects", ("plugin_dim",)),  # a pass of one's own (tests/plugin_pass.py)
]
BRUSH_CHANGES = [
    ("shapes", ("tile",)),
    ("text", "ab"),
    ("sizes", (1.0, 0.5)),
    ("offset_scale", (0.12, 0.12)),
    ("scale", 3.0),
    ("layout", "grid"),
    ("coverage", 0.4),
    ("overlap", 0.0),
    ("angle", 30.0),
    ("colors", "screen"),
    ("light", 0.5),
    ("tone", True),
    ("jitter", 0.2),
    ("ground", "surface"),
    ("hatching", True),
    ("texture_size", 1024),
    ("texture_levels", 4),
    ("seed", 3),
]
CASES = [(base, name, value) for base, name, value in HATCHING_CHANGES] + [
    ("pointillism", f"brush.{name}", value) for name, value in BRUSH_CHANGES
]


def changed(base: str, field: str, value) -> HatchingStyle:
    style = PRESETS[base]
    if field.startswith("brush."):
        return dataclasses.replace(style, brush=dataclasses.replace(style.brush, **{field[6:]: value}))
    return dataclasses.replace(style, **{field: value})


def test_every_style_field_is_changed_by_a_case():
    """A field added to a style without a case here fails: its change would go untested."""
    hatching = {name for _, name, _ in HATCHING_CHANGES}
    brush = {name for name, _ in BRUSH_CHANGES}
    assert hatching == {entry.name for entry in STYLE_FIELDS}
    assert brush == {f.name for f in dataclasses.fields(BrushStyle)}


@pytest.fixture(scope="module")
def used(gpu):
    """One renderer for every case: each starts from the frames the cases before it drew."""
    with Renderer(SIZE, context=gpu, supersample=1) as renderer:
        renderer.set_mesh(load_mesh(None))
        yield renderer


@pytest.mark.parametrize(("base", "field", "value"), CASES, ids=[f"{b}-{f}" for b, f, _ in CASES])
def test_a_style_change_draws_what_a_fresh_renderer_draws(gpu, used, base, field, value, tmp_path):
    with plugin_pass(tmp_path) if field == "effects" else contextlib.nullcontext():
        check_change(gpu, used, base, field, value)


def check_change(gpu, used: Renderer, base: str, field: str, value) -> None:
    style = changed(base, field, value)
    assert style != PRESETS[base]
    used.set_style(base)
    before = used.render(light=LIGHT)
    used.set_style(style)
    after = used.render(light=LIGHT)
    with Renderer(SIZE, context=gpu, style=style, supersample=1) as fresh:
        fresh.set_mesh(load_mesh(None))
        expected = fresh.render(light=LIGHT)
    np.testing.assert_array_equal(after, expected, err_msg=f"{base} with {field} = {value!r}")
    used.set_style(base)  # and back: the base's own picture again
    np.testing.assert_array_equal(used.render(light=LIGHT), before)
