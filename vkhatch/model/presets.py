"""The named drawing styles (presets), each toned to its darkest-tone goal."""

from __future__ import annotations

import dataclasses

from vkhatch.errors import InputError
from vkhatch.model.style import BrushStyle, HatchingStyle
from vkhatch.model.tone import lookup_band, stroke_darkening, toned_style

# Lookup strokes have wider bands (3-4 texels) so the single stroke's shape shows; the coarsest
# level must stay at least 8 bands wide, hence 5 levels (512 down to 32). stroke_width is the
# drawn width (vkhatch.model.tone.lookup_band): the pencils are drawn 2.6 pixels wide in a
# 3-texel band, tapered ink 3.0 and charcoal 3.9 in 4, the dry brush's bristles 1.9 in 4 and
# the dots 1.9 in 3.
_LOOKUP = dict(scheme="lookup", stroke_width=2.6, texture_levels=5)
#: Goals for the darkest tone: dark styles and light ones.
DARK_GOAL, LIGHT_GOAL = 0.15, 0.35
#: The presets held to DARK_GOAL; the others that hatch are held to LIGHT_GOAL.
DARK_PRESETS = ("hatch", "ink", "charcoal")


def darkest_goal(name: str) -> float:
    """The darkest tone preset `name` must reach (tests/test_tone.py, tools/tone_figure.py)."""
    return DARK_GOAL if name in DARK_PRESETS else LIGHT_GOAL


#: Most coverage a lookup texture reaches on all its levels with its 3-texel stencil gap
#: (the coarsest 32-texel level fills least), by band (texels).
LOOKUP_MOST = {3: 0.32, 4: 0.40}


def _toned(goal: float, n: int = 4, **fields) -> HatchingStyle:
    """A preset built to its tone (vkhatch.model.tone.toned_style): `n` applications on the
    intervals of the tone target and the coverage they need to reach the `goal` floor, or,
    for a lookup style whose strokes cannot reach it, the darkest floor the most coverage
    allows (the style then declares that lighter floor; docs/styles.md (Tone) and tests/test_tone.py
    report it against the goal)."""
    style = HatchingStyle(**fields)
    floor = goal
    if style.hatching.scheme == "lookup":
        most = LOOKUP_MOST[lookup_band(style)]
        floor = max(goal, (1.0 - most * stroke_darkening(style)) ** n + 0.005)
    return toned_style(style, n, round(floor, 2))


PRESETS: dict[str, HatchingStyle] = {
    "hatch": _toned(DARK_GOAL - 0.03, outline=True),
    # 0.03 below the goal: at 0.02 one interval would end on the ambient 0.1, where every shadowed
    # pixel's intensity sits (a comparison float32 and float64 may decide differently).
    "pencil": _toned(LIGHT_GOAL - 0.03, 12, **_LOOKUP, strokes=("long_pencil", "short_pencil"), ink=(0.18, 0.18, 0.21)),
    "ink": _toned(DARK_GOAL - 0.02, 8, **{**_LOOKUP, "stroke_width": 3.0}, strokes=("tapered_ink",), outline=True),
    "charcoal": _toned(
        DARK_GOAL - 0.02, 8, **{**_LOOKUP, "stroke_width": 3.9}, strokes=("charcoal",), ink=(0.05, 0.04, 0.04)
    ),
    "brush": _toned(
        LIGHT_GOAL - 0.02, 8, **{**_LOOKUP, "stroke_width": 1.9}, strokes=("dry_brush",), ink=(0.1, 0.08, 0.12)
    ),
    "dots": _toned(LIGHT_GOAL - 0.02, 8, **{**_LOOKUP, "stroke_width": 1.9}, strokes=("dotted",)),
    # Uni-coloured strokes (glsl/brush.comp) painting the mesh without hatching: round dots
    # at three sizes, square tiles on a jittered grid with grout in the paper colour, long
    # oil strokes at three sizes with the surface showing between them.
    "pointillism": HatchingStyle(
        brush=BrushStyle(
            shapes=("dot",),
            sizes=(1.0, 0.7, 0.45),
            offset_scale=(0.06, 0.06),
            scale=2.0,
            coverage=0.78,
            overlap=0.3,
            light=0.6,
            jitter=0.12,
        ),
    ),
    "mosaic": HatchingStyle(
        paper=(0.86, 0.85, 0.82),
        brush=BrushStyle(
            shapes=("tile",),
            sizes=(1.0, 0.5),
            offset_scale=(0.1, 0.1),
            scale=1.5,
            layout="grid",
            angle=6.0,
            light=0.5,
            jitter=0.06,
        ),
    ),
    "oil": HatchingStyle(
        brush=BrushStyle(
            shapes=("oil",),
            sizes=(1.0, 0.7, 0.45),
            offset_scale=(0.16, 0.16),
            scale=1.2,
            coverage=0.95,
            overlap=0.4,
            angle=35.0,
            light=0.8,
            jitter=0.12,
            ground="surface",
        ),
    ),
}
# --brush-text WORD: a word brush (the seed's Figure 8b) at two sizes, over whatever brush
# settings the style has (pointillism's if it has none).
WORD_BRUSH = dict(sizes=(1.0, 0.75), offset_scale=(0.36, 0.36), scale=0.5, coverage=0.8, overlap=0.3, angle=0.0)


def with_brush_text(style: HatchingStyle, text: str) -> HatchingStyle:
    """The style painting with a word brush."""
    brush = style.brush if style.brush is not None else PRESETS["pointillism"].brush
    return dataclasses.replace(style, brush=dataclasses.replace(brush, text=text, layout="scatter", **WORD_BRUSH))


def preset_style(value: object, argument: str = "style") -> HatchingStyle:
    """A HatchingStyle, a preset name, or None for the default preset; anything else is an
    InputError naming `argument` (style files are read by vkhatch.io.style_file.as_style)."""
    if value is None:
        return PRESETS["hatch"]
    if isinstance(value, HatchingStyle):
        return value
    if isinstance(value, str) and value in PRESETS:
        return PRESETS[value]
    raise InputError(
        f"{argument} must be a HatchingStyle or a preset name ({', '.join(PRESETS)}), got {type(value).__name__} "
        f"{value!r} (read a style file with vkhatch.load_style_file)"
    )
