"""Strokes keep their on-screen width however the UVs stretch.

A camera-facing plane (a synthetic G-buffer) whose UVs change STRETCHES times faster along
u or along v than the unstretched 1 texel per pixel: each application takes its level of
detail from the rate across its strokes, so the measured stroke width (the median run of
ink across the strokes) stays within 1.5x of the unstretched width, and the tone (mean
luminance) stays near the unstretched tone. The GPU is held to the float64 twins as usual.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from reference_bounds import check_exact

from vkhatch.model.light import Lighting
from vkhatch.model.style import Application, HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.reference.lookup import lookup_hatch
from vkhatch.rendering.renderer import Renderer

SIZE = 160  # pixels, square
TEXTURE = 256  # texels at level 0; 5 levels reach 16x minification
STYLE = HatchingStyle(texture_size=TEXTURE, texture_levels=5, ambient=0.0)
STRETCHES = [(1, 1), (4, 1), (16, 1), (1, 4), (1, 16)]  # (u, v) factors
VIEW_TAN = (0.5, 0.5)
WIDTH_RATIO = 1.5
TONE_MAE = 0.03  # the goal, over the intensities below
INKED = 0.75  # luminance below which a pixel counts as on a stroke


def stretched_plane(su: float, sv: float) -> dict[str, np.ndarray]:
    """A camera-facing plane whose u grows su and v sv texels (of level 0) per pixel."""
    ys, xs = np.mgrid[0:SIZE, 0:SIZE].astype(np.float64)
    rate_u, rate_v = su / TEXTURE, sv / TEXTURE
    normal = np.zeros((SIZE, SIZE, 4))
    normal[..., 2] = normal[..., 3] = 1.0
    uv = np.stack([(xs + 0.5) * rate_u + 0.13, (ys + 0.5) * rate_v + 0.29], axis=-1)
    deriv = np.zeros((SIZE, SIZE, 4))
    deriv[..., 0], deriv[..., 3] = rate_u, rate_v
    return {
        "normal": normal.astype(np.float16),
        "uv": uv.astype(np.float32),
        "uv_deriv": deriv.astype(np.float16),
        "depth": np.full((SIZE, SIZE, 1), 4.0, np.float32),
    }


def light(intensity: float) -> np.ndarray:
    return np.array([[0.0, 0.0, 1.0, intensity, 0, 0, 0, 0]])


def render(gpu, style: HatchingStyle, gbuffer: dict, intensities) -> list[np.ndarray]:
    with Renderer((SIZE, SIZE), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        pictures = []
        for intensity in intensities:
            renderer.set_view_lighting(light(intensity), VIEW_TAN)
            pictures.append(renderer.render())
    return pictures


def stroke_width(picture: np.ndarray, across_rows: bool) -> float:
    """Mean on-screen width of the strokes in pixels: the darkness (1 - luminance) summed
    across the strokes, over the number of strokes crossed (runs of pixels darker than
    INKED), down the columns for horizontal strokes (`across_rows`), along the rows for
    vertical ones. Summed darkness does not depend on where the pixel grid cuts a stroke."""
    darkness = 1.0 - picture[..., :3].mean(axis=2) / 255.0
    lines = darkness.T if across_rows else darkness
    inked = np.pad(lines > 1.0 - INKED, ((0, 0), (1, 1))).astype(np.int8)
    crossings = np.count_nonzero(np.diff(inked, axis=1) == 1)
    assert crossings > 50 * SIZE // 10, "too few strokes to measure"
    return float(lines.sum() / crossings)


@pytest.mark.parametrize("swap", [False, True], ids=["horizontal", "vertical"])
def test_stroke_width_holds_under_stretch(gpu, swap):
    """One application (strokes along u, or along v when swapped) at mid intensity."""
    style = dataclasses.replace(STYLE, applications=(Application(0.0, 1.0, swap=swap),))
    widths = {}
    for su, sv in STRETCHES:
        (picture,) = render(gpu, style, stretched_plane(su, sv), [0.5])
        widths[su, sv] = stroke_width(picture, across_rows=not swap)
    base = widths[1, 1]
    print("stroke widths (px):", {f"{su}:{sv}": round(w, 2) for (su, sv), w in widths.items()})
    for key, width in widths.items():
        assert base / WIDTH_RATIO <= width <= base * WIDTH_RATIO, f"stretch {key}: width {width} vs {base}"


def test_the_old_rule_would_thicken_strokes_stretched_along_their_length():
    """The measurement can fail: with the largest derivative choosing the level (the rule
    before), 16:1 along the strokes gives strokes far wider than 1.5x."""
    from vkhatch.reference.sampling import stroke_lod

    deriv = stretched_plane(16, 1)["uv_deriv"][:1, :1].astype(np.float64)
    old_level = float(stroke_lod(deriv, TEXTURE, 5)[0, 0])
    assert 2**old_level > 4 * WIDTH_RATIO  # the old level widened strokes 16x on screen


def test_tone_holds_under_stretch(gpu):
    intensities = np.linspace(0.05, 0.95, 7)
    tones = {}
    for su, sv in STRETCHES:
        pictures = render(gpu, STYLE, stretched_plane(su, sv), intensities)
        tones[su, sv] = np.array([p[..., :3].mean() / 255.0 for p in pictures])
    base = tones[1, 1]
    errors = {f"{su}:{sv}": float(np.abs(t - base).mean()) for (su, sv), t in tones.items()}
    print("tone MAE against the unstretched plane:", errors)
    assert np.all(np.diff(base) > 0), "tone must rise with intensity"
    for key, error in errors.items():
        assert error <= TONE_MAE, f"stretch {key}: tone MAE {error:.3f}"


@pytest.mark.parametrize("scheme", ["threshold", "lookup"])
@pytest.mark.parametrize(
    "stretch", [(16, 1), (1, 16), (0.1, 0.1), (0.3, 16)], ids=["along_u", "along_v", "magnified", "magnified_u"]
)
def test_stretched_gpu_matches_twin(gpu, scheme, stretch):
    # The lookup scheme's stencil gap fits about 0.3 of 2-texel strokes (more would warn that the texture is full).
    lookup = {"coverage": 0.3} if scheme == "lookup" else {}
    style = dataclasses.replace(STYLE, scheme=scheme, texture_size=128, texture_levels=4, **lookup)
    gbuffer = stretched_plane(*stretch)
    (picture,) = render(gpu, style, gbuffer, [0.4])
    lighting = Lighting(light(0.4), view_tan=VIEW_TAN)
    if scheme == "threshold":
        from vkhatch.passes.hatching import stroke_texture_for

        reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    else:
        from vkhatch.passes.lookup import lookup_texture_for, single_strokes_for

        texture, singles = lookup_texture_for(style), single_strokes_for(style)
        reference, _, margin = lookup_hatch(gbuffer, texture, singles, style, lighting, return_margin=True)
    check_exact(f"{scheme} {stretch}", picture[..., :3], reference, margin)


def test_a_twin_with_the_old_level_rule_is_caught(gpu, monkeypatch):
    """Held to a twin that takes every application's level from the largest derivative
    (the rule before), the stretched plane fails."""
    import vkhatch.reference.surface as surface
    from vkhatch.passes.hatching import stroke_texture_for
    from vkhatch.reference.sampling import across_lod

    style = dataclasses.replace(STYLE, texture_size=128, texture_levels=4)
    gbuffer = stretched_plane(16, 1)
    (picture,) = render(gpu, style, gbuffer, [0.4])
    largest = 16 / TEXTURE  # the old rule: the longer derivative vector, repeats per pixel
    monkeypatch.setattr(surface, "across_lod", lambda rate, size, levels: across_lod(rate * 0 + largest, size, levels))
    lighting = Lighting(light(0.4), view_tan=VIEW_TAN)
    reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    with pytest.raises(AssertionError, match="differ from the reference"):
        check_exact("old rule", picture[..., :3], reference, margin)


def test_across_lod_special_values():
    from vkhatch.reference.sampling import across_lod

    # Magnified, the levels go on below 0, to -MAGNIFY_LEVELS (-6); NaN, zero, negative rates and
    # footprints under DEGENERATE_FOOTPRINT (1/1024 texel per pixel: derivative noise) pick 0.
    rates = np.array([np.nan, 0.0, -1.0, 1e-9, 1 / 2**19, 1 / 2**17, 1 / 1024, 1 / 256, 4 / 256, np.inf, 1e300])
    levels = across_lod(rates, 256, 5)
    assert levels.tolist() == [0.0, 0.0, 0.0, 0.0, 0.0, -6.0, -2.0, 0.0, 2.0, 4.0, 4.0]


@pytest.mark.parametrize(
    "filter_name, antialias", [("nearest", "none"), ("bilinear", "none"), ("aniso", "none"), ("exact", "smooth")]
)
def test_magnified_filters_match_twin(gpu, filter_name, antialias):
    """Below level 0 (0.07 and 0.3 texels per pixel across the two directions' strokes: levels
    -3.8 and -1.7) every filter of the thresholding pass reads level 0 at the frequency its
    twin does (sampling.level_uv)."""
    from vkhatch.passes.hatching import stroke_texture_for

    style = dataclasses.replace(STYLE, texture_size=128, texture_levels=4, filter=filter_name, antialias=antialias)
    gbuffer = stretched_plane(0.3, 0.07)
    (picture,) = render(gpu, style, gbuffer, [0.4])
    lighting = Lighting(light(0.4), view_tan=VIEW_TAN)
    reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    if filter_name == "nearest":  # a texel boundary may fall either side in float32 (tests/test_filters.py)
        from reference_bounds import MAX_OFF, differing

        assert differing(picture[..., :3], reference).mean() <= MAX_OFF
    else:
        check_exact(f"magnified {filter_name}/{antialias}", picture[..., :3], reference, margin)


@pytest.mark.parametrize("scheme", ["threshold", "lookup"])
def test_a_twin_without_the_levels_below_0_is_caught(gpu, monkeypatch, scheme):
    """Held to a twin that reads every level below 0 at the unscaled uv (level 0 itself), the
    magnified plane fails: the GPU draws level 0 at 2, 4, ... times the frequency there."""
    import vkhatch.reference.lookup as lookup
    import vkhatch.reference.sampling as sampling

    original = sampling.level_uv
    unscaled = lambda uv, offset, level: original(uv, offset, max(level, 0))  # noqa: E731
    lookup_args = {"coverage": 0.3} if scheme == "lookup" else {}
    style = dataclasses.replace(STYLE, scheme=scheme, texture_size=128, texture_levels=4, **lookup_args)
    gbuffer = stretched_plane(0.1, 0.1)
    (picture,) = render(gpu, style, gbuffer, [0.4])
    lighting = Lighting(light(0.4), view_tan=VIEW_TAN)
    monkeypatch.setattr(sampling, "level_uv", unscaled)
    monkeypatch.setattr(lookup, "level_uv", unscaled)
    if scheme == "threshold":
        from vkhatch.passes.hatching import stroke_texture_for

        reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    else:
        from vkhatch.passes.lookup import lookup_texture_for, single_strokes_for

        texture, singles = lookup_texture_for(style), single_strokes_for(style)
        reference, _, margin = lookup_hatch(gbuffer, texture, singles, style, lighting, return_margin=True)
    with pytest.raises(AssertionError, match="differ from the reference"):
        check_exact(f"unscaled {scheme}", picture[..., :3], reference, margin)
