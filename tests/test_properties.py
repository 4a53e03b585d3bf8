"""Property-based: random G-buffers (with the special values of tests/test_hard_cases.py
mixed in), random valid styles and lights; the lighting and thresholding passes against
their twins, with the excused tie fraction bounded as everywhere (tests/reference_bounds.py).
Shrunk failures are kept below as @example regression cases."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from reference_bounds import check_exact

from vkhatch.model.style import Application, HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.reference.lighting import light_image
from vkhatch.reference.packing import as_packed
from vkhatch.rendering.renderer import Renderer

# Special values mixed into each channel: those whose meaning in the passes is fixed and
# checked one by one in tests/test_hard_cases.py. Infinite or float16-maximal normal
# components and non-finite UVs are checked there alone, not mixed: combined with point
# lights and highlights they reach float32 overflow paths that the twins do not follow
# operation for operation (a known limit, in docs/accuracy.md, Numerical stability).
NORMAL_SPECIALS = (np.nan, 0.0)
RANDOM_MAX_TIES = 0.5
DERIV_SPECIALS = (np.nan, np.inf, 0.0, 65504.0, 1e-7)
DEPTH_SPECIALS = (0.0, np.inf)


@st.composite
def gbuffers(draw):
    width, height = draw(st.integers(8, 24)), draw(st.integers(8, 24))  # odd sizes: partial tiles
    seed = draw(st.integers(0, 2**32 - 1))
    special_rate = draw(st.sampled_from([0.0, 0.03, 0.1]))
    rng = np.random.default_rng(seed)
    shape = (height, width)

    def sprinkle(values: np.ndarray, specials) -> np.ndarray:
        mask = rng.random(values.shape) < special_rate
        return np.where(mask, rng.choice(specials, size=values.shape), values)

    n = rng.normal(size=(*shape, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    n[..., 2] = np.abs(n[..., 2])  # the raster pass turns normals to the camera
    normal = np.concatenate([sprinkle(n, NORMAL_SPECIALS), (rng.random((*shape, 1)) < 0.8).astype(float)], axis=-1)
    uv = rng.uniform(-3, 3, size=(*shape, 2)) + rng.choice([0.0, 100.0, 1e4])
    deriv = sprinkle(np.exp(rng.uniform(-9, 0, size=(*shape, 4))), DERIV_SPECIALS)
    depth = sprinkle(rng.uniform(0.5, 20.0, size=(*shape, 1)), DEPTH_SPECIALS)
    return {
        "normal": normal.astype(np.float16),
        "uv": uv.astype(np.float32),
        "uv_deriv": deriv.astype(np.float16),
        "depth": depth.astype(np.float32),
    }


@st.composite
def styles(draw):
    count = draw(st.integers(1, 4))
    applications = []
    for _ in range(count):
        start = draw(st.floats(0.0, 0.9))
        end = draw(st.floats(start + 0.05, 1.0))
        # An end within a hair of 1 puts every unlit highlight (0) a hair from 1 - end: one
        # designed tie for the whole picture, not a property; snap it to 1 (a sign test).
        end = 1.0 if end > 0.995 else end
        offset = (draw(st.floats(-2, 2)), draw(st.floats(-2, 2)))
        applications.append(Application(start, end, swap=draw(st.booleans()), offset=offset))
    return HatchingStyle(
        applications=tuple(applications),
        ambient=draw(st.floats(0.0, 0.6)),
        uv_scale=draw(st.floats(0.25, 4.0)),
        light_strokes=draw(st.booleans()),
        paper=(0.7, 0.7, 0.7),
    )


@st.composite
def light_sets(draw):
    rows = []
    for _ in range(draw(st.integers(1, 3))):  # without lights every pixel has one intensity: see below
        point = draw(st.booleans())
        xyz = [draw(st.floats(-3, 3)) for _ in range(3)]
        if not point and np.linalg.norm(xyz) < 1e-3:
            xyz = [0.0, 0.0, 1.0]
        if not point:
            xyz = list(np.asarray(xyz) / np.linalg.norm(xyz))
        rows.append([*xyz, draw(st.floats(0.05, 1.5)), 1.0 if point else 0.0, draw(st.floats(0.0, 0.5)), 0, 0])
    return np.array(rows, dtype=np.float64).reshape(-1, 8)


def regression_gbuffer(normal) -> dict:
    """One covered pixel with the given normal (shrunk from a failure)."""
    return {
        "normal": np.array([[[*normal, 1.0]]], np.float16),
        "uv": np.array([[[0.3, 0.7]]], np.float32),
        "uv_deriv": np.full((1, 1, 4), 0.01, np.float16),
        "depth": np.full((1, 1, 1), 3.0, np.float32),
    }


# Derandomized: the same 40 examples on every run and machine (a property found false is
# kept below as an @example); no example database, so a stale local one cannot differ from CI.
@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(gbuffer=gbuffers(), style=styles(), lights=light_sets(), specular=st.sampled_from([0.0, 0.8]))
# Shrunk failures, kept: a light of strength 0 (or one float32 flushes to 0) on an infinite n.l
# made NaN in one and not the other.
@example(regression_gbuffer((np.inf, 0.0, 1.0)), HatchingStyle(), np.array([[0.0, 0.0, 1.0, 0.0, 0, 0, 0, 0]]), 0.0)
@example(regression_gbuffer((0.0, 0.0, np.inf)), HatchingStyle(), np.array([[0, 0, 1.0, 4.7e-104, 0, 0, 0, 0]]), 0.0)
def test_random_gbuffers_match_the_twins(gpu, gbuffer, style, lights, specular):
    from vkhatch.model.light import Material

    # Where no light reaches, every pixel has the intensity `ambient`: one designed tie for
    # the whole picture when that sits on a threshold (tests/test_hard_cases.py has those).
    ends = [v for a in style.applications for v in (a.start, a.end)]
    assume(len(lights) or min(abs(style.ambient - v) for v in ends) > 1e-3)
    gbuffer = as_packed(gbuffer)  # the normal as the G-buffer holds it (broken ones: facing the camera)
    height, width = gbuffer["depth"].shape[:2]
    with Renderer((width, height), context=gpu, style=style, fuse_lighting=False) as renderer:
        renderer.set_material(Material(specular=specular, shininess=20.0))
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(lights, (0.7, 0.5))
        picture = renderer.render()
        light = renderer.image_arrays("light").astype(np.float64)
        texture, lighting = renderer.stroke_pass.texture, renderer.lighting
    covered = gbuffer["normal"][..., 3].astype(np.float64) > 0.5
    twin = light_image(gbuffer, style.ambient, lighting)
    assert np.array_equal(np.isnan(light[covered]), np.isnan(twin[covered]))
    finite = covered[..., None] & ~np.isnan(twin)
    assert np.all(np.abs(light - twin)[finite] <= 1e-5)
    intensities = twin[..., 0][covered & np.isfinite(twin[..., 0])]
    assume(intensities.size > 1 and np.ptp(intensities) > 1e-3)  # see above: lit, not uniform
    reference, _, margin = hatch(gbuffer, texture, style, lighting, return_margin=True)
    # Random G-buffers are small (8 to 24 pixels a side) and their special values sit on decisions
    # (an ambient-only pixel's intensity against a threshold): half of the pixels may be excused
    # and differ, never one away from a decision; a twin that excuses every pixel still fails.
    check_exact("random G-buffer", picture, reference, margin, max_ties=RANDOM_MAX_TIES, max_off=RANDOM_MAX_TIES)
