"""Passes plan themselves: a pass written as one new module and one shader, outside the
package (tests/plugin_pass.py writes both to a temporary folder), is turned on by a style key
(`effects`, in Python or in a style file) and runs in the frame, with its own shared
constant in the generated constants header; the planner and the renderer name no pass, so
nothing else is edited."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from plugin_pass import dim_twin, plugin_pass

from vkhatch.errors import InputError
from vkhatch.graph.registry import pass_class
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.style_file import load_style_file
from vkhatch.model.presets import PRESETS
from vkhatch.plan.frame import explain, plan_frame
from vkhatch.reference.tiles import tile_mask
from vkhatch.rendering.renderer import Renderer
from vkhatch.rendering.shader_interface import constants_header

SIZE = (96, 64)


@pytest.fixture
def plugin(tmp_path):
    with plugin_pass(tmp_path) as cls:
        yield cls


def test_a_pass_of_ones_own_is_turned_on_by_a_style_key(gpu, plugin, tmp_path):
    assert pass_class("plugin_dim") is plugin and "const float PLUGIN_DIM = 0.5;" in constants_header()
    style = PRESETS["hatch"]
    dimmed_style = dataclasses.replace(style, effects=("plugin_dim",))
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
