"""The GPU hatching pass held to its NumPy float64 twin (vkhatch/reference/hatching.py).

Tolerance (filter "exact", the default): every pixel equal after 8-bit rounding (at
most 1 level apart), except pixels whose intensity lies within EPSILON of one of the
thresholds it is compared with: there float32 vs float64 rounding may flip the
comparison. The tests print that fraction.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import DATA
from snapshot_scenes import SCENES

from vkhatch.gbuffer import load_gbuffer
from vkhatch.reference.hatching import hatch
from vkhatch.renderer import Renderer
from vkhatch.style import HatchingStyle

EPSILON = 1e-4  # exact filter: float32 shader vs float64 reference
# The "hardware" filter lets the sampler filter with the driver's own precision (lavapipe:
# 8-bit weights), so stroke colours and thresholds move by a few 1/256: no per-pixel
# guarantee, only a bound on the fraction of pixels that differ.
HARDWARE_EPSILON = 1.0 / 64
HARDWARE_MAX_OFF = 0.01


def compare(picture: np.ndarray, reference: np.ndarray, intensity: np.ndarray, thresholds: np.ndarray, eps: float):
    expected = np.round(reference * 255).astype(np.int16)
    off = np.abs(picture.astype(np.int16) - expected).max(axis=2) > 1
    near = np.nanmin(np.abs(intensity[..., None] - thresholds), axis=2, initial=np.inf) < eps
    near &= np.isfinite(intensity)
    return off, near


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: s.name)
@pytest.mark.parametrize("filter_name", ["exact", "hardware"])
def test_gpu_matches_reference(gpu, scene, filter_name):
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    style = HatchingStyle(filter=filter_name)
    with Renderer(scene.size, context=gpu, style=style) as renderer:
        renderer.load_gbuffer(stored)
        renderer.set_view_lights(stored["lights"])
        picture = renderer.render()
        texture = renderer.passes[0].texture
    reference, intensity, thresholds = hatch(stored, texture, style, stored["lights"], return_intensity=True)
    eps = EPSILON if filter_name == "exact" else HARDWARE_EPSILON
    off, near = compare(picture, reference, intensity, thresholds, eps)
    print(
        f"{scene.name}/{filter_name}: {near.mean():.4%} of pixels within {eps:g} of a threshold; "
        f"{off.mean():.4%} differ from the reference, {np.mean(off & ~near):.4%} of them away from a threshold"
    )
    if filter_name == "exact":
        assert not np.any(off & ~near), "GPU differs from the reference away from any threshold"
    else:
        assert off.mean() <= HARDWARE_MAX_OFF


def test_reference_agrees_with_gpu_under_a_style_change(gpu):
    """Data-only changes (intervals, paper, offsets, lights) reach the shader correctly."""
    stored = load_gbuffer(DATA / "gbuffer_teapot.npz")
    base = HatchingStyle()
    apps = tuple(dataclasses.replace(a, offset=(a.offset[0] + 0.13, a.offset[1] - 0.29)) for a in base.applications)
    style = dataclasses.replace(base, applications=apps[:3], paper=(0.95, 0.9, 0.8), ambient=0.25, uv_scale=1.7)
    lights = np.array([[0.0, 0.6, 0.8, 0.7], [0.8, 0.0, 0.6, 0.3]])
    with Renderer((256, 256), context=gpu) as renderer:
        renderer.load_gbuffer(stored)
        renderer.render()
        renderer.set_style(style)
        renderer.set_view_lights(lights)
        picture = renderer.render()
        texture = renderer.passes[0].texture
    reference, intensity, thresholds = hatch(stored, texture, style, lights, return_intensity=True)
    off, near = compare(picture, reference, intensity, thresholds, EPSILON)
    assert not np.any(off & ~near)
    assert np.all(picture[~np.isfinite(intensity)] == np.round(np.array(style.paper) * 255))
