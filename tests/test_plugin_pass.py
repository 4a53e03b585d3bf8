"""Passes plan themselves: a pass written as one new module and one shader, outside the
package, is turned on by a style key (`effects`, in Python or in a style file) and runs in
the frame, with its own shared constant in the generated constants header; the planner and
the renderer name no pass, so nothing else is edited."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys

import numpy as np
import pytest

from vkhatch.errors import InputError
from vkhatch.graph.registry import pass_class, unregister_pass
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.style_file import load_style_file
from vkhatch.model.presets import PRESETS
from vkhatch.plan.frame import explain, plan_frame
from vkhatch.reference.tiles import tile_mask
from vkhatch.rendering.renderer import Renderer
from vkhatch.rendering.shader_interface import constants_header, pass_header

GLSLANG = shutil.which("glslangValidator")
SIZE = (96, 64)
DIM = 0.5

MODULE = '''
"""A post effect of one's own: the picture dimmed over the covered tiles, in place."""
from pathlib import Path

from vkhatch.graph.pass_interface import OUTPUT, ComputePass, ImageSlot
from vkhatch.graph.registry import register_pass


@register_pass
class DimPass(ComputePass):
    name = "plugin_dim"
    shader = str(Path(__file__).with_name("plugin_dim"))  # spirv beside this module
    images = (ImageSlot(OUTPUT, "rgba8", "read_write"),)
    shared_constants = {"PLUGIN_DIM": ("float", KEEP, "how much of the picture the dimming keeps")}
    twin = "tests.test_plugin_pass:dim_twin"
'''.replace("KEEP", repr(DIM))

SHADER = """#version 450
#extension GL_GOOGLE_include_directive : require
#include "generated/plugin_dim.glsl"
void main() {
    ivec2 pixel = pass_pixel();
    if (any(greaterThanEqual(pixel, imageSize(color_image)))) return;
    vec4 c = imageLoad(color_image, pixel);
    imageStore(color_image, pixel, vec4(c.rgb * PLUGIN_DIM, 1.0));
}
"""


def dim_twin(picture: np.ndarray, covered_tiles: np.ndarray) -> np.ndarray:
    out = picture.astype(np.float64) / 255.0
    out[covered_tiles] *= DIM
    return out


@pytest.fixture
def plugin(tmp_path):
    """The module imported (it registers its pass), its header generated and its shader
    compiled, all under tmp_path."""
    if GLSLANG is None:
        pytest.fail("glslangValidator is part of the set-up (tools/setup.sh)")
    (tmp_path / "plugin_dim.py").write_text(MODULE)
    spec = importlib.util.spec_from_file_location("plugin_dim", tmp_path / "plugin_dim.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["plugin_dim"] = module
    spec.loader.exec_module(module)
    try:
        generated = tmp_path / "generated"
        generated.mkdir()
        (generated / "constants.glsl").write_text(constants_header())  # with the pass's own constant
        (generated / "plugin_dim.glsl").write_text(pass_header(module.DimPass))
        (tmp_path / "plugin_dim.comp").write_text(SHADER)
        subprocess.run(
            [GLSLANG, "-V", "--target-env", "vulkan1.2", "-I" + str(tmp_path), "-o",
             str(tmp_path / "plugin_dim.comp.spv"), str(tmp_path / "plugin_dim.comp")],
            check=True, capture_output=True,
        )  # fmt: skip
        yield module.DimPass
    finally:
        unregister_pass("plugin_dim")
        sys.modules.pop("plugin_dim", None)


def test_a_pass_of_ones_own_is_turned_on_by_a_style_key(gpu, plugin, tmp_path):
    assert pass_class("plugin_dim") is plugin and "const float PLUGIN_DIM = 0.5;" in constants_header()
    style = PRESETS["hatch"]
    dimmed_style = style.__class__(**{**style.__dict__, "effects": ("plugin_dim",)})
    file = tmp_path / "dim.toml"
    file.write_text('base = "hatch"\neffects = ["plugin_dim"]\n')
    assert load_style_file(file) == dimmed_style
    plan = plan_frame(dimmed_style)
    assert plan.passes.index("plugin_dim") > plan.passes.index("outline")  # a post effect: after the lines
    assert ("pass", "plugin_dim") in {(r.kind, r.name) for r in explain(plan, dimmed_style, SIZE)}
    assert "plugin_dim" not in plan_frame(style).passes
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_mesh(load_mesh(None))
        plain = renderer.render(style=style)
        dimmed = renderer.render(style=file)
        assert renderer.dispatched["plugin_dim"] == len(renderer.tiles.tiles("covered"))
        covered = tile_mask(renderer.tiles.tiles("covered"), *SIZE)
        again = renderer.render(style=style)  # and off again
    expected = dim_twin(plain, covered)
    assert np.abs(dimmed.astype(np.float64) / 255.0 - expected).max() <= 1.5 / 255
    assert np.array_equal(dimmed[~covered], plain[~covered]) and (dimmed[covered] < plain[covered]).any()
    assert np.array_equal(again, plain)


def test_an_unknown_effect_is_refused_in_one_line(gpu, tmp_path):
    file = tmp_path / "bad.toml"
    file.write_text('effects = ["no_such_pass"]\n')
    style = load_style_file(file)  # the style itself is names; the planner knows the passes
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_mesh(load_mesh(None))
        before = renderer.render()
        with pytest.raises(InputError, match="no pass named 'no_such_pass'") as info:
            renderer.set_style(style)
        assert "\n" not in str(info.value)
        assert np.array_equal(renderer.render(), before)  # refused before anything changed
