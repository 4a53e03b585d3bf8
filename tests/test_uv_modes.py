"""Surface parametrizations: uv = "mesh" | "box" | "triplanar".

The planner allocates the object-space channels only for box and triplanar; rasterized
meshes drawn with each are held to the float64 twins; the triplanar weights are
non-negative, sum to one and vary continuously with the normal, and the tone stays
continuous where the dominant axis changes.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from reference_bounds import check_exact

from vkhatch.errors import InputError
from vkhatch.io.mesh_file import prepare_mesh
from vkhatch.model.camera import Camera
from vkhatch.model.effects import TRIPLANAR_CUTOFF
from vkhatch.model.light import Light
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.hatching import stroke_texture_for
from vkhatch.passes.lookup import lookup_texture_for, single_strokes_for
from vkhatch.plan.frame import plan_frame
from vkhatch.reference.hatching import hatch
from vkhatch.reference.lookup import lookup_hatch
from vkhatch.reference.surface_uv import triplanar_weights
from vkhatch.rendering.renderer import Renderer

STYLE = HatchingStyle(texture_size=128, texture_levels=4, uv_scale=2.0)
OBJECT_CHANNELS = {"object_position", "object_rate"}


@pytest.mark.parametrize("mode", ["mesh", "box", "triplanar"])
def test_the_planner_allocates_object_channels_only_for_box_and_triplanar(mode):
    channels = set(plan_frame(dataclasses.replace(STYLE, uv=mode)).channels)
    if mode == "mesh":
        assert {"uv", "uv_deriv"} <= channels and not channels & OBJECT_CHANNELS
    else:
        assert OBJECT_CHANNELS <= channels and not channels & {"uv", "uv_deriv"}


def test_the_plan_says_why_object_channels_are_left_out():
    from vkhatch.plan.frame import explain

    rows = {(r.kind, r.name): r.detail for r in explain(plan_frame(STYLE), STYLE, (64, 48))}
    assert "'mesh'" in rows["left out", "object_position, object_rate"]
    triplanar = dataclasses.replace(STYLE, uv="triplanar")
    rows = {(r.kind, r.name) for r in explain(plan_frame(triplanar), triplanar, (64, 48))}
    assert ("channel", "object_position") in rows and ("left out", "object_position, object_rate") not in rows


def test_an_unknown_parametrization_is_refused():
    with pytest.raises(InputError, match="uv"):
        HatchingStyle(uv="sphere")


unit = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(unit, unit, unit)
def test_triplanar_weights_sum_to_one_and_are_continuous(x, y, z):
    n = np.array([[x, y, z]])
    if np.linalg.norm(n) < 1e-3:
        return
    n = n / np.linalg.norm(n)
    weights = triplanar_weights(n * n)
    assert np.all(weights >= 0.0) and abs(weights.sum() - 1.0) < 1e-12
    assert weights[0, np.argmax(np.abs(n))] >= 1.0 / 3.0
    nudged = n + 1e-4 * np.array([[1.0, -1.0, 0.5]])
    nudged /= np.linalg.norm(nudged)
    assert np.abs(triplanar_weights(nudged * nudged) - weights).max() < 1e-2  # Lipschitz-small, no jump


def test_triplanar_weights_below_the_cutoff_are_left_out():
    """A projection weighing less than TRIPLANAR_CUTOFF of the n^4 sum gets 0 (its reads are
    skipped), the others are renormalized; above the cutoff the weights are n^4 / sum."""
    n = np.array([[0.98, 0.19, 0.0], [0.9, 0.3, 0.3162]])  # 0.19^4 / 0.98^4 < 1/512 < 0.3^4 / 0.9^4
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    raw = n**4 / np.sum(n**4, axis=1, keepdims=True)
    weights = triplanar_weights(n * n)
    assert raw[0, 1] < TRIPLANAR_CUTOFF and weights[0, 1] == 0.0 and weights[0, 0] == 1.0
    assert np.all(raw[1] > TRIPLANAR_CUTOFF) and np.allclose(weights[1], raw[1], rtol=1e-12)


def test_the_triplanar_cutoff_moves_the_picture_by_at_most_a_level(gpu, monkeypatch):
    """Against the twin without the cutoff, the sphere's picture (float64) moves by at most
    the weights left out (two below the cutoff each: 1/256, an 8-bit level), and somewhere."""
    import vkhatch.reference.surface_uv as surface_uv

    style = dataclasses.replace(STYLE, uv="triplanar")
    _, gbuffer, lighting = sphere_gbuffer(gpu, style)
    texture = stroke_texture_for(style)
    with_cutoff = hatch(gbuffer, texture, style, lighting)
    monkeypatch.setattr(surface_uv, "TRIPLANAR_CUTOFF", 0.0)
    without = hatch(gbuffer, texture, style, lighting)
    change = np.abs(with_cutoff - without).max()
    assert 0.0 < change <= 2 * TRIPLANAR_CUTOFF


def sphere_gbuffer(gpu, style: HatchingStyle, size=(96, 72)):
    mesh = prepare_mesh(trimesh.creation.icosphere(subdivisions=3), name="sphere")
    camera = Camera(eye=(1.2, 1.6, 3.0), target=(0.0, 0.0, 0.0), fov_y_deg=40.0)
    with Renderer(size, context=gpu, style=style) as renderer:
        renderer.set_mesh(mesh)
        renderer.set_camera(camera)
        renderer.set_lights([Light(direction=(0.4, 0.6, 1.0), intensity=1.0)])
        picture = renderer.render()
        return picture, renderer.gbuffer_arrays(), renderer.lighting


@pytest.mark.parametrize("scheme", ["threshold", "lookup"])
@pytest.mark.parametrize("mode", ["box", "triplanar"])
def test_rasterized_parametrizations_match_the_twin(gpu, scheme, mode):
    lookup = {"coverage": 0.3} if scheme == "lookup" else {}  # what the stencil gap fits of 2-texel strokes
    style = dataclasses.replace(STYLE, uv=mode, scheme=scheme, **lookup)
    picture, gbuffer, lighting = sphere_gbuffer(gpu, style)
    assert OBJECT_CHANNELS <= set(gbuffer)
    covered = gbuffer["normal"][..., 3] > 0.5
    n_xy = np.stack([gbuffer["object_position"][..., 3], gbuffer["object_rate"][..., 3]], axis=-1)[covered]
    assert np.all(np.sum(n_xy.astype(np.float64) ** 2, axis=1) <= 1.0 + 2e-3)  # a unit normal's x and y
    if scheme == "threshold":
        reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    else:
        texture, singles = lookup_texture_for(style), single_strokes_for(style)
        reference, _, margin = lookup_hatch(gbuffer, texture, singles, style, lighting, return_margin=True)
    check_exact(f"{scheme} {mode}", picture, reference, margin)
    assert (picture[covered] < 128).any(), "no strokes drawn"


def turning_plane(size: int = 192) -> dict[str, np.ndarray]:
    """A camera-facing, evenly lit G-buffer whose object-space normal turns from +x (left)
    to +z (right), as on a rounded edge: the dominant axis changes in the middle. Every
    16-pixel band spans one whole repeat of the stroke texture in both projections (on its
    coarsest level, 16 texels at 1 texel per pixel), so a band's tone is the texture's, not
    the part of the pattern it happens to cut."""
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float64)
    angle = (xs + 0.5) / size * (np.pi / 2)  # 0: +x, pi/2: +z
    normal = np.zeros((size, size, 4))
    normal[..., 2] = normal[..., 3] = 1.0
    rate = 1.0 / 16
    position = np.zeros((size, size, 4))
    position[..., 0] = (xs + 0.5) * rate
    position[..., 1] = (ys + 0.5) * rate
    position[..., 2] = (xs + 0.5) * rate
    position[..., 3] = np.cos(angle)
    rates = np.zeros((size, size, 4))
    rates[..., :3] = rate
    rates[..., 3] = 0.0
    return {
        "normal": normal.astype(np.float16),
        "depth": np.full((size, size, 1), 4.0, np.float32),
        "object_position": position.astype(np.float32),
        "object_rate": rates.astype(np.float16),
    }


def test_triplanar_tone_is_continuous_where_the_dominant_axis_changes(gpu):
    """Mean luminance in 16-pixel column bands across the turn, each a whole texture repeat:
    no step between neighbours larger than 0.02 (the blend darkens or lightens nothing)."""
    style = dataclasses.replace(STYLE, uv="triplanar", uv_scale=1.0, ambient=0.0)
    gbuffer = turning_plane()
    size = gbuffer["depth"].shape[0]
    with Renderer((size, size), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        tones = []
        for intensity in (0.3, 0.6):
            renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, intensity, 0, 0, 0, 0]]), (0.5, 0.5))
            picture = renderer.render()
            bands = picture[..., :3].mean(axis=(0, 2)).reshape(-1, 16).mean(axis=1) / 255.0
            tones.append(bands)
    steps = [float(np.abs(np.diff(t)).max()) for t in tones]
    print("largest tone step between neighbouring bands:", steps)
    assert max(steps) < 0.02


def test_the_cli_takes_the_parametrization():
    from vkhatch.app.cli import build_parser, look_from_args

    args = build_parser().parse_args(["render", "--uv", "triplanar"])
    style, _, _ = look_from_args(args)
    assert style.uv == "triplanar"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["render", "--uv", "sphere"])


def test_a_style_file_takes_the_parametrization(tmp_path):
    from vkhatch.io.style_file import load_style_file

    path = tmp_path / "box.toml"
    path.write_text('base = "ink"\nuv = "box"\n')
    assert load_style_file(path).uv == "box"
    path.write_text('uv = "cylinder"\n')
    with pytest.raises(InputError, match="uv"):
        load_style_file(path)


def test_switching_the_parametrization_matches_fresh_renderers(gpu):
    """mesh -> triplanar -> mesh on one renderer (the first switch allocates the object
    channels and rasterizes again) draws what a fresh renderer draws for each."""
    mesh = prepare_mesh(trimesh.creation.icosphere(subdivisions=2), name="sphere")
    styles = [dataclasses.replace(STYLE, uv=mode) for mode in ("mesh", "triplanar", "mesh")]
    fresh = []
    for style in styles[:2]:
        with Renderer((64, 48), context=gpu, style=style) as renderer:
            renderer.set_mesh(mesh)
            fresh.append(renderer.render())
    assert not np.array_equal(fresh[0], fresh[1])
    with Renderer((64, 48), context=gpu, style=styles[0]) as renderer:
        renderer.set_mesh(mesh)
        switched = [renderer.render(style=style) for style in styles]
    for picture, expected in zip(switched, fresh + fresh[:1], strict=True):
        assert np.array_equal(picture, expected)


def test_a_twin_with_other_triplanar_weights_is_caught(gpu, monkeypatch):
    """Held to a twin that blends the three projections equally, the sphere fails."""
    import vkhatch.reference.surface_uv as surface_uv

    style = dataclasses.replace(STYLE, uv="triplanar")
    picture, gbuffer, lighting = sphere_gbuffer(gpu, style)
    monkeypatch.setattr(surface_uv, "triplanar_weights", lambda n2: np.full(n2.shape, 1.0 / 3.0))
    reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    with pytest.raises(AssertionError, match="differ from the reference"):
        check_exact("equal weights", picture, reference, margin)


SPECIAL = [
    ("rate_nan", "object_rate", 0, np.nan),
    ("rate_inf", "object_rate", 1, np.inf),
    ("rate_zero", "object_rate", slice(0, 3), 0.0),
    ("normal_nan", "object_position", 3, np.nan),
    ("normal_zero", "object_position", 3, 0.0),  # with normal y 0 below: along z
    ("normal_too_long", "object_rate", 3, 2.0),  # x^2 + y^2 > 1: n_z^2 clamps to 0
    ("position_nan", "object_position", 0, np.nan),
    ("position_huge", "object_position", 1, 1e30),
]


@pytest.mark.parametrize("mode", ["box", "triplanar"])
@pytest.mark.parametrize("case", SPECIAL, ids=[c[0] for c in SPECIAL])
def test_special_values_in_the_object_channels_match_the_twin(gpu, mode, case):
    """The left half of the turning plane gets a NaN, infinite, zero or out-of-range value
    in one object channel: the pass and its twin still agree (no undefined max/clamp)."""
    _, channel, component, value = case
    gbuffer = turning_plane(64)
    if case[0] == "normal_zero":
        gbuffer["object_rate"][:, :32, 3] = 0.0
    gbuffer[channel][:, :32, component] = value
    style = dataclasses.replace(STYLE, uv=mode, uv_scale=1.0, ambient=0.0)
    lights = np.array([[0.0, 0.0, 1.0, 0.45, 0, 0, 0, 0]])
    with Renderer((64, 64), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(lights, (0.5, 0.5))
        picture = renderer.render()
        lighting = renderer.lighting
    reference, _, margin = hatch(gbuffer, stroke_texture_for(style), style, lighting, return_margin=True)
    check_exact(f"{mode} {case[0]}", picture, reference, margin)
