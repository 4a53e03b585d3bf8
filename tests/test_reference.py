"""The GPU hatching pass held to its NumPy float64 twin (vkhatch/reference/hatching.py).

Tolerance (filter "exact", the default; tests/reference_bounds.py): every pixel equal after
8-bit rounding (at most 1 level apart), except pixels where one of the comparisons the
shader makes (intensity or highlight against a threshold or an interval end) is decided by
less than EPSILON, where float32 vs float64 rounding may flip it. At most 2 % of the pixels
may be excused so (the stored scenes need at most 0.5 %), and at most 0.5 % may differ at all.
The tests print those fractions.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import DATA
from reference_bounds import check_exact, differing
from snapshot_scenes import BY_NAME, SNAPSHOT_STYLES, stored_material, use_stored

from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.model.light import Lighting
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.reference.surface import lit_surface
from vkhatch.rendering.renderer import Renderer

# The "hardware" filter lets the sampler filter with the driver's own precision (lavapipe:
# 8-bit weights), so stroke colours and thresholds move by a few 1/256: no per-pixel
# guarantee, only a bound on the fraction of pixels that differ.
HARDWARE_MAX_OFF = 0.01

CASES = [(scene, style) for scene, styles in SNAPSHOT_STYLES.items() for style in styles]


def gpu_and_reference(gpu, scene_name: str, style: HatchingStyle, lighting_override=None):
    """The thresholding pass alone against its twin (outlines, a pass of their own, are off:
    tests/test_outline.py holds them to theirs)."""
    style = dataclasses.replace(style, outline=False)
    scene = BY_NAME[scene_name]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    with Renderer(scene.size, context=gpu, style=style) as renderer:
        use_stored(renderer, stored)
        if lighting_override is not None:
            renderer.set_view_lighting(lighting_override, stored["view_tan"])
        picture = renderer.render()
        texture, lighting = renderer.stroke_pass.texture, renderer.lighting
    reference, intensity, margin = hatch(stored, texture, style, lighting, return_margin=True)
    return picture, reference, intensity, margin


@pytest.mark.parametrize("scene_name, style_name", CASES, ids=[f"{a}-{b}" for a, b in CASES])
@pytest.mark.parametrize("filter_name", ["exact", "hardware"])
def test_gpu_matches_reference(gpu, scene_name, style_name, filter_name):
    style = dataclasses.replace(SNAPSHOT_STYLES[scene_name][style_name], filter=filter_name)
    picture, reference, _, margin = gpu_and_reference(gpu, scene_name, style)
    label = f"{scene_name}/{style_name}/{filter_name}"
    if filter_name == "exact":
        check_exact(label, picture, reference, margin)
    else:
        off = differing(picture, reference)
        print(f"{label}: {off.mean():.4%} of pixels differ from the reference (bound {HARDWARE_MAX_OFF:.0%})")
        assert off.mean() <= HARDWARE_MAX_OFF


def test_reference_agrees_with_gpu_under_a_style_change(gpu):
    """Data-only changes (intervals, paper, offsets, lights) reach the shader correctly."""
    base = HatchingStyle()
    apps = tuple(dataclasses.replace(a, offset=(a.offset[0] + 0.13, a.offset[1] - 0.29)) for a in base.applications)
    style = dataclasses.replace(base, applications=apps[:3], paper=(0.95, 0.9, 0.8), ambient=0.25, uv_scale=1.7)
    lights = np.array([[0.0, 0.6, 0.8, 0.7, 0, 0, 0, 0], [0.8, 0.0, 0.6, 0.3, 0, 0, 0, 0]])
    picture, reference, intensity, margin = gpu_and_reference(gpu, "teapot", style, lighting_override=lights)
    check_exact("teapot/changed style", picture, reference, margin)
    assert np.all(picture[~np.isfinite(intensity)] == np.round(np.array(style.paper) * 255))


def test_light_strokes_appear_exactly_where_the_highlight_is_high(gpu):
    """Toned paper, light strokes only: every pixel lighter than the paper has a highlight
    above 1 - end of some application, and the brightest highlights carry light strokes."""
    style = SNAPSHOT_STYLES["teapot_side"]["highlights_only"]
    picture, reference, _, _ = gpu_and_reference(gpu, "teapot_side", style)
    scene = BY_NAME["teapot_side"]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    lighting = Lighting(stored["lights"], stored_material(stored), tuple(stored["view_tan"]))
    surface = lit_surface(stored, style, lighting)
    highlight = np.zeros(picture.shape[:2])
    highlight[surface.covered] = surface.highlight
    paper = np.round(np.array(style.paper) * 255)
    lighter = np.any(picture > paper + 2, axis=2)
    darker = np.any(picture < paper - 2, axis=2)
    reach = 1.0 - max(app.end for app in style.applications)  # light strokes need highlight above this
    assert lighter.any() and not darker[surface.covered].any()
    assert np.all(highlight[lighter] > reach)
    strong = highlight > 0.8 * highlight.max()
    assert strong.sum() > 20 and lighter[strong].mean() > 0.3
