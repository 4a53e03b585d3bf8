"""A style is composed of parts (hatching scheme, stroke texture, tone, colours, highlights,
outlines, brush), and every setting keeps its flat name: both ways of making a style give
the same style, and every flat name reads back its part's value."""

from __future__ import annotations

import dataclasses
import pickle

import pytest

from vkhatch.errors import InputError
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import (
    PARTS,
    STYLE_FIELDS,
    Colours,
    Hatching,
    HatchingStyle,
    Highlights,
    Lines,
    StrokeTexture,
    Tone,
)


def test_flat_keywords_and_parts_make_the_same_style():
    flat = HatchingStyle(scheme="lookup", strokes=("tapered_ink",), outline=True, outline_width=2, seed=5,
                         light_strokes=True, highlight=(1, 0.9, 0.8), paper=(0.9, 0.9, 0.8), tone_floor=0.2)  # fmt: skip
    parts = HatchingStyle(
        hatching=Hatching(scheme="lookup", strokes=("tapered_ink",)),
        texture=StrokeTexture(seed=5),
        tone=Tone(floor=0.2),
        colours=Colours(paper=(0.9, 0.9, 0.8)),
        highlights=Highlights(draw=True, colour=(1, 0.9, 0.8)),
        lines=Lines(draw=True, width=2),
    )
    assert flat == parts and hash(flat) == hash(parts)
    assert flat.lines == Lines(draw=True, width=2.0) and flat.texture.seed == 5


def test_flat_keywords_change_the_parts_given():
    style = HatchingStyle(lines=Lines(draw=True, width=5), outline_width=2)
    assert style.lines == Lines(draw=True, width=2.0)
    assert dataclasses.replace(style, outline=False).lines == Lines(draw=False, width=2.0)  # the width stays


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_every_flat_name_reads_its_part_and_replaces_it(preset):
    style = PRESETS[preset]
    for entry in STYLE_FIELDS:
        holder = style if entry.part is None else getattr(style, entry.part)
        assert getattr(style, entry.name) == getattr(holder, entry.attribute), entry.name
        assert dataclasses.replace(style, **{entry.name: getattr(style, entry.name)}) == style, entry.name
    assert pickle.loads(pickle.dumps(style)) == style  # batch workers receive styles pickled


def test_every_part_is_a_field_of_the_style_and_its_settings_have_distinct_flat_names():
    assert set(PARTS) <= {f.name for f in dataclasses.fields(HatchingStyle)}
    names = [entry.name for entry in STYLE_FIELDS]
    assert len(names) == len(set(names))
    assert {entry.part for entry in STYLE_FIELDS} == {*PARTS, None}


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Lines(width=0), "outline_width"),
        (lambda: StrokeTexture(size=500), "texture_size must be a power of two"),
        (lambda: Hatching(scheme="lookup", filter="hardware"), "applies to the threshold scheme only"),
        (lambda: Tone(curve="steep"), "tone_curve"),
        (lambda: Colours(surface="wood"), "surface"),
        (lambda: Highlights(colour=(2, 0, 0)), "highlight colour"),
        (lambda: HatchingStyle(lines=True), "lines must be a vkhatch.model.style.Lines"),
        (lambda: HatchingStyle(uv="box", filter="aniso"), "needs uv = 'mesh'"),  # across parts
    ],
)
def test_each_part_checks_its_settings_in_one_line(make, message):
    with pytest.raises(InputError, match=message) as info:
        make()
    assert "\n" not in str(info.value)


def test_an_unknown_keyword_is_refused():
    with pytest.raises(TypeError, match="unexpected keyword argument 'outline_colour'"):
        HatchingStyle(outline_colour=(1, 0, 0))
