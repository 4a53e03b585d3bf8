"""Typed options: every mode of a style is a Literal type checked at construction, and a pass
that declares an unknown tile kind is refused when its class is defined."""

from __future__ import annotations

import dataclasses
import typing

import pytest

from vkhatch.errors import InputError
from vkhatch.graph.pass_interface import TILE_KINDS, ComputePass
from vkhatch.model import style as style_module
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import STYLE_FIELDS, BrushStyle, HatchingStyle

SPECIAL_BASES = {"antialias": "hatch", "filter": "hatch"}  # fields checked on a threshold style


def literal_fields(cls) -> dict[str, tuple[str, ...]]:
    """The fields whose type is a Literal (or a Literal or None), with their values (a
    HatchingStyle's by their flat names, from its parts and its own fields)."""
    if cls is HatchingStyle:
        hints = {entry.name: entry.hint for entry in STYLE_FIELDS}
    else:
        hints = typing.get_type_hints(cls, vars(style_module))
    fields = {}
    for name, hint in hints.items():
        args = (
            [a for a in typing.get_args(hint) if a is not type(None)] if typing.get_origin(hint) is typing.Union else []
        )
        literal = hint if typing.get_origin(hint) is typing.Literal else (args[0] if len(args) == 1 else None)
        if literal is not None and typing.get_origin(literal) is typing.Literal:
            fields[name] = typing.get_args(literal)
    return fields


def test_the_modes_are_literal_types():
    hatching, brush = literal_fields(HatchingStyle), literal_fields(BrushStyle)
    assert {"scheme", "surface", "stroke_colors", "uv", "filter", "antialias", "quality"} <= set(hatching)
    assert {"colors", "ground"} <= set(brush)


@pytest.mark.parametrize("name", sorted(literal_fields(HatchingStyle)))
def test_a_hatching_mode_takes_its_values_and_refuses_others(name):
    base = PRESETS["hatch"]
    for value in literal_fields(HatchingStyle)[name]:
        assert getattr(dataclasses.replace(base, **{name: value}), name) == value
    with pytest.raises(InputError, match=name) as info:
        dataclasses.replace(base, **{name: "bogus"})
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", sorted(literal_fields(BrushStyle)))
def test_a_brush_mode_takes_its_values_and_refuses_others(name):
    base = PRESETS["pointillism"].brush
    for value in literal_fields(BrushStyle)[name]:
        assert getattr(dataclasses.replace(base, **{name: value}), name) == value
    with pytest.raises(InputError, match=name):
        dataclasses.replace(base, **{name: "bogus"})


def test_a_pass_with_an_unknown_tile_kind_is_refused_when_defined():
    with pytest.raises(ValueError, match="tiles must be one of"):

        class Everywhere(ComputePass):  # noqa: F841 - defining it is the test
            name = "everywhere"
            tiles = "everywhere"

    class Fine(ComputePass):
        name = "fine"
        tiles = "all"

    assert Fine.tiles == "all" and set(TILE_KINDS) == {"covered", "background", "all", "near_edge"}
