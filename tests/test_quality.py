"""Quality presets (vkhatch/model/quality.py): what each sets, where they are accepted, the
refusals, and that "high" is closer to the ground truth than "draft"."""

from __future__ import annotations

import re

import numpy as np
import pytest
from cli_harness import run_in_process
from conftest import TESTS

import vkhatch
from vkhatch.errors import InputError
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.style_file import load_style_file
from vkhatch.model.quality import QUALITIES, apply_quality
from vkhatch.model.style import QUALITY_NAMES, HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.reference.resolve import box_resolve
from vkhatch.rendering.renderer import Renderer

SIZE = (48, 36)


def test_the_presets_are_what_the_docs_say():
    """docs/accuracy.md's preset table (Quality presets) lists each preset's
    configuration: supersampling, filter, antialiasing."""
    text = (TESTS.parent / "docs" / "accuracy.md").read_text()
    pattern = r"^\| `(\w+)` \| (\d)x\d \| (\w+) \| (\w+) \|"
    rows = {m[0]: m[1:] for m in re.findall(pattern, text, re.M)}
    assert tuple(rows) == QUALITY_NAMES == tuple(QUALITIES)
    for name, preset in QUALITIES.items():
        assert rows[name] == (str(preset.supersample), preset.filter, preset.antialias), name


@pytest.mark.parametrize("name", list(QUALITIES))
def test_a_preset_configures_the_renderer(gpu, name):
    preset = QUALITIES[name]
    with Renderer(SIZE, context=gpu, quality=name, style=HatchingStyle()) as renderer:
        assert renderer.supersample == preset.supersample
        assert (renderer.style.filter, renderer.style.antialias) == (preset.filter, preset.antialias)
        assert renderer.render_size == (SIZE[0] * preset.supersample, SIZE[1] * preset.supersample)
        renderer.set_mesh(None)
        assert renderer.render().shape == (SIZE[1], SIZE[0], 3)


def test_a_style_file_asks_for_a_quality(tmp_path, gpu):
    path = tmp_path / "q.toml"
    path.write_text('quality = "high"\n')
    style = load_style_file(path)
    assert (style.quality, style.filter, style.antialias) == ("high", QUALITIES["high"].filter,
                                                               QUALITIES["high"].antialias)  # fmt: skip
    with Renderer(SIZE, context=gpu, style=style) as renderer:
        assert renderer.supersample == QUALITIES["high"].supersample
    path.write_text('quality = "high"\nfilter = "bilinear"\n')  # the file's own keys win
    assert load_style_file(path).filter == "bilinear"
    path.write_text('quality = "best"\n')
    with pytest.raises(InputError, match="quality") as info:
        load_style_file(path)
    assert "\n" not in str(info.value)


def test_lookup_styles_take_only_the_supersampling():
    style = apply_quality(vkhatch.PRESETS["pencil"], "high")
    assert style.filter == "exact" and style.antialias == "none" and style.quality == "high"


@pytest.mark.parametrize("value", ["best", "", 2, ["high"]])
def test_bad_quality_values_are_one_line_errors(gpu, value):
    for make in (
        lambda: Renderer(SIZE, context=gpu, quality=value),
        lambda: vkhatch.render(None, size=SIZE, quality=value),
        lambda: HatchingStyle(quality=value),
    ):
        with pytest.raises(InputError, match="quality") as info:
            make()
        assert "\n" not in str(info.value)


def test_the_cli_takes_a_quality(tmp_path):
    out = tmp_path / "q.png"
    result = run_in_process(["render", "-o", str(out), "--size", "40x30", "--quality", "draft"], tmp_path)
    assert result.returncode == 0 and out.exists()
    bad = tmp_path / "bad.png"
    result = run_in_process(["render", "-o", str(bad), "--size", "40x30", "--quality", "best"], tmp_path)
    assert result.returncode == 2 and not bad.exists()
    assert len(result.stderr.strip().splitlines()) == 1 and "--quality" in result.stderr


def luminance(picture: np.ndarray) -> np.ndarray:
    values = picture.astype(np.float64)
    if picture.dtype == np.uint8:
        values = values / 255.0
    return values[..., :3] @ np.array([0.2126, 0.7152, 0.0722])


def test_high_is_closer_to_the_ground_truth_than_draft(gpu):
    """The teapot at a small size against the float64 twin at 8x8 supersampling (as
    tools/accuracy.py makes it): "high" errs less than "draft", in luminance and in tone."""
    from scipy.ndimage import gaussian_filter

    style = HatchingStyle()
    camera = None
    with Renderer((SIZE[0] * 8, SIZE[1] * 8), context=gpu, style=style) as renderer:
        renderer.set_mesh(None)
        camera = renderer.camera
        renderer.render()
        truth = hatch(renderer.gbuffer_arrays(), renderer.stroke_pass.texture, style, renderer.lighting,
                      footprint_scale=8.0)  # fmt: skip
    truth = luminance(box_resolve(truth, 8))
    errors = {}
    for name in ("draft", "high"):
        with Renderer(SIZE, context=gpu, style=style, quality=name) as renderer:
            renderer.set_mesh(None)
            renderer.set_camera(camera)
            picture = luminance(renderer.render())
        errors[name] = (
            np.mean(np.abs(picture - truth)),
            np.mean(np.abs(gaussian_filter(picture, 1.5) - gaussian_filter(truth, 1.5))),
        )
    print(errors)
    assert errors["high"][0] < 0.7 * errors["draft"][0]
    assert errors["high"][1] < errors["draft"][1]


@pytest.mark.parametrize("uv", ["box", "triplanar"])
def test_projections_refuse_what_needs_the_uv_derivatives(uv, monkeypatch):
    """The aniso filter and the smooth step read the mesh UVs' derivatives, which box and
    triplanar projections do not have: refused in one line; a quality preset with the
    smooth step (none has it today) keeps the hard step there."""
    from vkhatch.model.quality import Quality

    with pytest.raises(InputError, match="needs uv = 'mesh'"):
        HatchingStyle(uv=uv, antialias="smooth")
    with pytest.raises(InputError, match="needs uv = 'mesh'"):
        HatchingStyle(uv=uv, filter="aniso")
    monkeypatch.setitem(QUALITIES, "high", Quality(supersample=2, filter="hardware", antialias="smooth"))
    high = apply_quality(HatchingStyle(uv=uv), "high")
    assert (high.antialias, high.filter, high.quality) == ("none", "hardware", "high")
    assert apply_quality(HatchingStyle(), "high").antialias == "smooth"


def test_a_scene_takes_the_renderer_s_supersampling(gpu):
    """A scene frame is supersampled once for all its objects (tests/test_scene.py holds the
    pictures to the single-mesh API's); its quality is the most accurate one an object names."""
    from vkhatch.plan.scene import scene_quality

    teapot = vkhatch.load_mesh(None)
    scene = vkhatch.Scene(
        (vkhatch.SceneObject(teapot, style=apply_quality(HatchingStyle(), "draft"), name="a"),
         vkhatch.SceneObject(teapot, style=apply_quality(HatchingStyle(), "reference"), name="b"))
    )  # fmt: skip
    assert scene_quality(scene) == "reference" and scene_quality(vkhatch.Scene.single(load_mesh(None))) is None
    with Renderer((32, 24), context=gpu, quality="high") as renderer:
        renderer.set_scene(vkhatch.Scene.single(load_mesh(None), "hatch"))
        picture = renderer.render()
        assert picture.shape == (24, 32, 3) and renderer.render_size == (64, 48)
        assert renderer.timings_ms["resolve"] > 0
