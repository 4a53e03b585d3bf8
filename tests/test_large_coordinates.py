"""Large coordinates: stroke patterns survive large UVs and meshes far from the origin.

The shaders reduce the UV to one repeat (fract(uv * scale)) before adding the applications'
offsets, and the CPU re-centres, in float64 before the float32 upload, meshes far from the
origin (the raster pass puts the offset back into its model-view matrix) and UVs far from 0
(by a whole number). What is left: a stored G-buffer whose float32 UVs are already coarse
(from about 1e5 on, a UV step is several texels) keeps whatever the float32 values hold,
and the pass still agrees with its twin there.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from reference_bounds import check_exact

from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.rendering.renderer import Renderer

MAGNITUDES = [1e3, 1e4, 1e6, 1e7]


def plane(offset: float, width: int = 64, height: int = 48) -> dict[str, np.ndarray]:
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    normal = np.zeros((height, width, 4), np.float16)
    normal[..., 2] = normal[..., 3] = 1
    uv = np.stack([offset + (xs + 0.5) / 90.0, offset + (ys + 0.5) / 70.0], axis=-1).astype(np.float32)
    deriv = np.zeros((height, width, 4), np.float16)
    deriv[..., 0], deriv[..., 3] = 1 / 90.0, 1 / 70.0
    return {"normal": normal, "uv": uv, "uv_deriv": deriv, "depth": np.full((height, width, 1), 3.0, np.float32)}


@pytest.mark.parametrize("offset", MAGNITUDES)
def test_stored_uvs_far_from_zero_still_match_the_twin(gpu, offset):
    style = HatchingStyle(ambient=0.35, uv_scale=1.7)
    gbuffer = plane(offset)
    with Renderer((64, 48), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(np.zeros((0, 8)))
        picture = renderer.render()
        texture, lighting = renderer.stroke_pass.texture, renderer.lighting
    reference, _, margin = hatch(gbuffer, texture, style, lighting, return_margin=True)
    check_exact(f"uv + {offset:g}", picture, reference, margin)


def textured_box(uv_offset: float = 0.0, position_offset: float = 0.0) -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=(2.0, 1.4, 1.0))
    box = box.subdivide().subdivide()
    uv = np.stack([box.vertices[:, 0] * 0.7 + box.vertices[:, 2] * 0.3, box.vertices[:, 1] * 0.8], axis=1)
    box.visual = trimesh.visual.TextureVisuals(uv=uv + uv_offset)
    box.apply_translation((position_offset, 0.0, 0.0))
    return box


def render_box(gpu, mesh) -> np.ndarray:
    with Renderer((96, 72), context=gpu, style=dataclasses.replace(PRESETS["hatch"], outline=False)) as renderer:
        renderer.set_mesh(mesh)
        return renderer.render(light=(0.4, 0.8, 0.6))


@pytest.mark.parametrize("offset", MAGNITUDES)
def test_mesh_uvs_far_from_zero_draw_the_same_strokes(gpu, offset):
    """A whole-number UV offset changes nothing at a whole number of repeats per UV unit."""
    at_zero = render_box(gpu, textured_box())
    data = load_mesh(textured_box(uv_offset=offset))
    assert np.abs(data.vertices[:, 6:8]).max() < 64  # re-centred before the float32 upload
    assert np.array_equal(render_box(gpu, textured_box(uv_offset=offset)), at_zero)


@pytest.mark.parametrize("offset", [*MAGNITUDES, 1e12])
def test_a_mesh_far_from_the_origin_renders_as_at_the_origin(gpu, offset):
    at_origin = render_box(gpu, textured_box())
    far = render_box(gpu, textured_box(position_offset=offset))
    assert (far != 255).any(), f"the box at x = {offset:g} rendered blank"
    off = np.abs(far.astype(int) - at_origin).max(axis=-1) > 2
    assert off.mean() <= 0.005, f"{off.mean():.2%} of pixels differ from the box at the origin"
