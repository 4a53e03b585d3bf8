"""G-buffer precision: the normal and UV-derivative channels as float16 or float32
(`Renderer(precision=...)`), every pass reading them compiled for both formats."""

from __future__ import annotations

import numpy as np
import pytest
from reference_bounds import check_exact

from vkhatch.errors import InputError
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.rendering.renderer import Renderer

SIZE = (64, 48)


def frame(gpu, precision: str, style=None):
    with Renderer(SIZE, context=gpu, precision=precision, style=style or HatchingStyle()) as renderer:
        renderer.set_mesh(None)
        picture = renderer.render()
        arrays = renderer.gbuffer_arrays()
        reference, _, margin = hatch(
            arrays, renderer.stroke_pass.texture, renderer.style, renderer.lighting, return_margin=True
        )
    return picture, arrays, reference, margin


@pytest.mark.parametrize("precision", ["float16", "float32"])
def test_each_precision_matches_the_twin_given_the_same_g_buffer(gpu, precision):
    picture, arrays, reference, margin = frame(gpu, precision)
    expected = np.float32 if precision == "float32" else np.float16
    assert arrays["normal"].dtype == expected and arrays["uv_deriv"].dtype == expected
    assert arrays["uv"].dtype == np.float32
    check_exact(f"teapot, {precision} G-buffer", picture, reference, margin)


def test_float32_channels_hold_more_than_float16(gpu):
    _, half, _, _ = frame(gpu, "float16")
    _, full, _, _ = frame(gpu, "float32")
    covered = full["normal"][..., 3] > 0.5
    assert np.array_equal(covered, half["normal"][..., 3] > 0.5)
    normal = full["normal"][covered, :3]
    assert np.any(normal.astype(np.float16).astype(np.float32) != normal)  # not float16 values
    difference = np.abs(normal - half["normal"][covered, :3].astype(np.float32))
    assert 0 < difference.max() < 1e-3  # float16 rounding, no more
    assert np.abs(np.linalg.norm(normal, axis=1) - 1).max() < 1e-5


def test_every_pass_runs_on_a_float32_g_buffer(gpu):
    """Outlines, lookup styles and brushes read the channels too: no validation message."""
    for style in ("ink", "pencil", "pointillism"):
        with Renderer(SIZE, context=gpu, precision="float32", style=style) as renderer:
            renderer.set_mesh(None)
            assert renderer.render().std() > 0


@pytest.mark.parametrize("value", ["float64", "half", 16, None])
def test_bad_precision_is_a_one_line_error(gpu, value):
    if value is None:
        with Renderer(SIZE, context=gpu, precision=None) as renderer:
            assert renderer.precision == "float16"
        return
    with pytest.raises(InputError, match="precision") as info:
        Renderer(SIZE, context=gpu, precision=value)
    assert "\n" not in str(info.value)


def test_the_plan_shows_the_precision_s_channel_formats():
    """explain / explain_scene list the float32 G-buffer's formats and bytes when asked."""
    from vkhatch import Scene, explain_scene, plan_scene
    from vkhatch.plan.frame import explain, plan_frame

    style = HatchingStyle()
    for precision, fmt, texel in (("float16", "rgba16f", 8), ("float32", "rgba32f", 16)):
        rows = {r.name: r for r in explain(plan_frame(style), style, (64, 48), precision) if r.kind == "channel"}
        assert rows["normal"].detail == f"G-buffer {fmt}" and rows["normal"].bytes == 64 * 48 * texel
        assert rows["uv_deriv"].detail == f"G-buffer {fmt}" and rows["uv"].detail == "G-buffer rg32f"
        scene_rows = {r.name: r for r in explain_scene(plan_scene(Scene.single(load_mesh(None)), (64, 48)), precision)}
        assert scene_rows["normal"].bytes == rows["normal"].bytes
