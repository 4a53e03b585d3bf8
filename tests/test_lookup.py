"""Stroke styles switched at run time: the stroke-lookup pass, its presets and style files.

The lookup pass is held to its float64 twin with the exact-filter tolerance of
tests/reference_bounds.py: at most 2 % of the pixels excused as ties (a comparison decided
by less than EPSILON), at most 0.5 % differing at all, none differing away from a tie."""

from __future__ import annotations

import dataclasses

import imageio.v3 as iio
import numpy as np
import pytest
from conftest import DATA, assert_matches_snapshot
from reference_bounds import check_exact
from snapshot_scenes import SCENES, TONED, use_stored

from vkhatch.errors import InputError
from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.io.style_file import load_style_file, style_named
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import Application
from vkhatch.reference.lookup import lookup_hatch
from vkhatch.rendering.renderer import Renderer
from vkhatch.textures import load_stroke_image

LOOKUP_PRESETS = [name for name, style in PRESETS.items() if style.scheme == "lookup"]


def render_stored(gpu, scene, style):
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    with Renderer(scene.size, context=gpu, style=style) as renderer:
        use_stored(renderer, stored)
        picture = renderer.render()
        compute_pass = renderer.stroke_pass
        return stored, picture, compute_pass.texture, compute_pass.singles, renderer.lighting


LOOKUP_CASES = [(p, s, None) for p in LOOKUP_PRESETS for s in SCENES[:2]]
LOOKUP_CASES += [
    ("ink", SCENES[1], {"paper": TONED, "light_strokes": True}),  # light strokes, every decision
    ("pencil", SCENES[2], {"surface": "base", "stroke_colors": "shades", "light_strokes": True}),
]


@pytest.mark.parametrize(
    "preset, scene, changes", LOOKUP_CASES, ids=[f"{p}-{s.name}-{'x' if c else ''}" for p, s, c in LOOKUP_CASES]
)
def test_lookup_pass_matches_reference(gpu, preset, scene, changes):
    # The stroke-lookup pass alone: outlines are a pass of their own (tests/test_outline.py).
    style = dataclasses.replace(PRESETS[preset], **(changes or {}), outline=False)
    stored, picture, texture, singles, lighting = render_stored(gpu, scene, style)
    reference, _, margin = lookup_hatch(stored, texture, singles, style, lighting, return_margin=True)
    check_exact(f"{scene.name}/{preset}", picture, reference, margin)


@pytest.mark.parametrize("preset", LOOKUP_PRESETS)
def test_preset_snapshots(gpu, preset, update_snapshots):
    _, picture, _, _, _ = render_stored(gpu, SCENES[0], PRESETS[preset])
    assert_matches_snapshot(f"style_{preset}", picture, update_snapshots)


def test_style_change_reruns_only_compute_passes(gpu):
    # Stroke looks only (outlines, a pass of their own, are made the first time a style asks for them).
    styles = {name: dataclasses.replace(PRESETS[name], outline=False) for name in ["pencil", "ink", "charcoal", "dots"]}
    with Renderer((96, 72), context=gpu, style=styles["pencil"]) as renderer:
        renderer.set_mesh(None)
        pictures = [renderer.render()]
        created = dict(gpu.created)
        for name in ["ink", "charcoal", "dots", "pencil"]:
            pictures.append(renderer.render(style=styles[name]))
        assert renderer.stats["raster_passes"] == 1
        assert gpu.created["pipeline"] == created["pipeline"], "a style change rebuilt a pipeline"
        assert gpu.created["image"] == created["image"], "a style change made a new image"
        assert gpu.created["command_buffer"] - created["command_buffer"] == gpu.created["fence"] - created["fence"]
        assert all(not np.array_equal(a, b) for a, b in zip(pictures[:-2], pictures[1:-1], strict=True))
        assert np.array_equal(pictures[0], pictures[-1])  # back to pencil: the same picture


def _plane(size: int, texels_per_pixel: float, texture_size: int, offset: float = 0.0) -> dict:
    step = texels_per_pixel / texture_size
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float64)
    normal = np.zeros((size, size, 4), np.float32)
    normal[..., 2], normal[..., 3] = 1.0, 1.0
    uv = np.stack([(xs + 0.5 + offset) * step, (ys + 0.5 + offset) * step], axis=-1).astype(np.float32)
    deriv = np.zeros((size, size, 4), np.float32)
    deriv[..., 0], deriv[..., 3] = step, step
    return {"normal": normal, "uv": uv, "uv_deriv": deriv, "depth": np.ones(normal.shape[:2] + (1,), np.float32)}


def _render_plane(gpu, style, gbuffer, intensity: float) -> np.ndarray:
    size = gbuffer["normal"].shape[0]
    with Renderer((size, size), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, intensity - style.ambient, 0, 0, 0, 0]]))
        return renderer.render()


def test_stencil_keeps_lookups_outside_strokes_from_sampling(gpu, tmp_path):
    """A single stroke that is ink everywhere: only pixels whose four texels are all stroke
    (bilinear stencil > 0.99) may be inked, even half a texel off the texel centres."""
    solid = tmp_path / "solid.png"
    iio.imwrite(solid, np.zeros((32, 128), np.uint8))
    style = dataclasses.replace(
        PRESETS["ink"], strokes=(str(solid),), applications=(Application(0.5, 1.0),), texture_size=64, texture_levels=2
    )
    with Renderer((8, 8), context=gpu, style=style) as renderer:
        texture = renderer.stroke_pass.texture
    stencil = texture.levels[0][..., 3] > 0.5
    for offset in (0.0, 0.5):
        picture = _render_plane(gpu, style, _plane(64, 1.0, 64, offset), intensity=0.1)
        inked = picture[..., 0] < 250
        if offset == 0.0:
            allowed = stencil
        else:  # pixel centres sit on texel corners: all four texels around must be stroke
            allowed = (
                stencil & np.roll(stencil, -1, 0) & np.roll(stencil, -1, 1) & np.roll(np.roll(stencil, -1, 0), -1, 1)
            )
        assert inked.any()
        assert not np.any(inked & ~allowed)


def test_no_tone_jump_where_the_mip_level_changes(gpu):
    """Mean tone over a plane as its texels-per-pixel sweeps through several levels:
    it changes by at most 0.03 per 0.1 of level of detail, including across integers."""
    style = dataclasses.replace(PRESETS["ink"], applications=(Application(0.0, 1.0),))
    tones = []
    lods = np.arange(0.0, 3.01, 0.1)
    for lod in lods:
        picture = _render_plane(gpu, style, _plane(96, 2.0**lod, style.texture_size), intensity=0.2)
        tones.append(1.0 - picture[..., 0].mean() / 255.0)
    tones = np.array(tones)
    print("tone by level of detail:", np.round(tones, 3))
    assert tones.min() > 0.02  # strokes are drawn at all
    assert np.abs(np.diff(tones)).max() < 0.03
    assert tones.max() - tones.min() < 0.12


def test_user_stroke_image_round_trips(gpu, tmp_path):
    ys, xs = np.mgrid[0:40, 0:160]
    ellipse = (((xs - 80) / 70.0) ** 2 + ((ys - 20) / 14.0) ** 2 < 1).astype(np.uint8)
    rgba = np.zeros((40, 160, 4), np.uint8)
    rgba[..., 3] = ellipse * 255
    path = tmp_path / "ellipse.png"
    iio.imwrite(path, rgba)
    style = dataclasses.replace(PRESETS["ink"], strokes=(str(path),))
    with Renderer((64, 48), context=gpu, style=style) as renderer:
        np.testing.assert_array_equal(renderer.stroke_pass.singles[0], load_stroke_image(path))
        renderer.set_mesh(None)
        picture = renderer.render()
    assert (picture < 128).any()


def test_style_files_and_names(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(
        'base = "ink"\nstrokes = ["dotted", "stroke.png"]\nink = [0.1, 0.2, 0.3]\nscale = 2\n'
        "[[applications]]\nstart = 0.5\nend = 1.0\nswap = true\n"
    )
    style = load_style_file(path)
    assert style.scheme == "lookup" and style.ink == (0.1, 0.2, 0.3) and style.uv_scale == 2.0
    assert style.strokes == ("dotted", str((tmp_path / "stroke.png").resolve()))
    assert style.applications == (Application(0.5, 1.0, swap=True),)
    assert style_named(str(path)) == style
    for text, message in [
        ("colour = 1\n", "unknown keys: colour"),
        ('base = "nope"\n', "unknown base preset"),
        ("ink = [1, 2\n", "not valid TOML"),
        ("[[applications]]\nstart = 0.9\nend = 0.1\n", "start < end"),
    ]:
        path.write_text(text)
        with pytest.raises(InputError, match=message):
            load_style_file(path)
    with pytest.raises(InputError, match="unknown style 'nope'"):
        style_named("nope")
    with pytest.raises(InputError, match="unknown stroke 'nope'"):
        Renderer((8, 8), style=dataclasses.replace(PRESETS["ink"], strokes=("nope",)))


def test_threshold_and_lookup_schemes_switch_in_one_renderer(gpu):
    with Renderer((64, 48), context=gpu) as renderer:
        renderer.set_mesh(None)
        hatched = renderer.render()
        inked = renderer.render(style=PRESETS["ink"])
        again = renderer.render(style=PRESETS["hatch"])
        assert renderer.stats["raster_passes"] == 1
    assert np.array_equal(hatched, again) and not np.array_equal(hatched, inked)


@pytest.mark.parametrize(
    "text, message",
    [
        ("[[applications]]\nend = 1.0\n", "needs start and end"),
        ('[[applications]]\nstart = 0.1\nend = 1.0\nswap = "false"\n', "swap must be true or false"),
        ("seed = 1.7\n", "seed must be a whole number"),
        ("scale = true\n", "scale must be a number"),
        ("applications = 3\n", "array of tables"),
        ('strokes = "dotted"\n', "strokes must be a list"),
    ],
)
def test_style_file_values_are_checked_not_coerced(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as info:
        load_style_file(path)
    assert str(info.value).count("style file") == 1


def test_style_file_sets_lighting_and_colour_fields(tmp_path):
    path = tmp_path / "lit.toml"
    path.write_text(
        'surface = "base"\nstroke_colors = "shades"\nlight_strokes = true\ndark_shade = 0.2\n'
        "highlight = [1.0, 0.9, 0.8]\ntexture_size = 256\ntexture_levels = 4\n"
    )
    style = load_style_file(path)
    assert (style.surface, style.stroke_colors, style.light_strokes, style.dark_shade) == ("base", "shades", True, 0.2)
    assert style.highlight == (1.0, 0.9, 0.8) and (style.texture_size, style.texture_levels) == (256, 4)


def test_a_failed_style_change_leaves_the_renderer_working(gpu):
    with Renderer((48, 32), context=gpu) as renderer:
        renderer.set_mesh(None)
        before = renderer.render()
        created = dict(gpu.created)
        bad = dataclasses.replace(PRESETS["ink"], strokes=("/nonexistent/stroke.png",), surface="base")
        with pytest.raises(InputError, match="unknown stroke"):
            renderer.set_style(bad)
        assert renderer.style == PRESETS["hatch"] and dict(gpu.created) == created
        assert np.array_equal(renderer.render(), before)
