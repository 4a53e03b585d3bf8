"""The G-buffer's channel formats: what the raster pass stores, what the plan says it
allocates, and what the twins read back (normal and UV derivatives as float16, UVs as
float32: tools/accuracy.py measured float32 normals and derivatives no more accurate)."""

from __future__ import annotations

import numpy as np
from reference_bounds import check_exact

from vkhatch import Scene, explain_scene, plan_scene
from vkhatch.graph.gbuffer import CHANNELS
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.style import HatchingStyle
from vkhatch.plan.frame import explain, plan_frame
from vkhatch.reference.hatching import hatch
from vkhatch.rendering.renderer import Renderer

SIZE = (64, 48)


def test_the_channels_read_back_in_their_formats_and_match_the_twin(gpu):
    with Renderer(SIZE, context=gpu, style=HatchingStyle()) as renderer:
        renderer.set_mesh(None)
        picture = renderer.render()
        arrays = renderer.gbuffer_arrays()
        reference, _, margin = hatch(
            arrays, renderer.stroke_pass.texture, renderer.style, renderer.lighting, return_margin=True
        )
    assert arrays["normal"].dtype == np.float16 and arrays["uv_deriv"].dtype == np.float16
    assert arrays["uv"].dtype == np.float32
    covered = arrays["normal"][..., 3] > 0.5
    normal = arrays["normal"][covered, :3].astype(np.float64)
    assert np.abs(np.linalg.norm(normal, axis=1) - 1).max() < 2e-3  # unit normals to float16 rounding
    check_exact("teapot", picture, reference, margin)


def test_the_plan_shows_each_channel_s_format_and_bytes():
    """explain and explain_scene list every channel with its format and bytes."""
    style = HatchingStyle()
    rows = {r.name: r for r in explain(plan_frame(style), style, (64, 48)) if r.kind == "channel"}
    assert rows["normal"].detail == "G-buffer rgba16f" and rows["normal"].bytes == 64 * 48 * 8
    assert rows["uv_deriv"].detail == "G-buffer rgba16f" and rows["uv"].detail == "G-buffer rg32f"
    assert all(row.detail == f"G-buffer {CHANNELS[name].format}" for name, row in rows.items())
    scene_rows = {r.name: r for r in explain_scene(plan_scene(Scene.single(load_mesh(None)), (64, 48)))}
    assert scene_rows["normal"].bytes == rows["normal"].bytes
