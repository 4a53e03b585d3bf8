"""Strokes keep roughly constant width on screen whatever the texture's scale on screen:
the hatching pass picks the mip level from the UV derivatives, and every level was
generated with strokes of the same texel width (not box-filtered)."""

from __future__ import annotations

import numpy as np
import pytest

from vkhatch.model.style import Application, HatchingStyle
from vkhatch.rendering.renderer import Renderer

SIZE = 160


def plane_gbuffer(texels_per_pixel: float, texture_size: int) -> dict:
    """A camera-facing plane whose UVs advance `texels_per_pixel` level-0 texels per pixel."""
    step = texels_per_pixel / texture_size
    ys, xs = np.mgrid[0:SIZE, 0:SIZE].astype(np.float64)
    normal = np.zeros((SIZE, SIZE, 4), np.float32)
    normal[..., 2], normal[..., 3] = 1.0, 1.0
    uv = np.stack([(xs + 0.5) * step, (ys + 0.5) * step], axis=-1).astype(np.float32)
    deriv = np.zeros((SIZE, SIZE, 4), np.float32)
    deriv[..., 0], deriv[..., 3] = step, step
    return {"normal": normal, "uv": uv, "uv_deriv": deriv, "depth": np.ones(normal.shape[:2] + (1,), np.float32)}


def vertical_ink_runs(picture: np.ndarray) -> np.ndarray:
    """Lengths of the vertical runs of inked pixels: the on-screen width of horizontal strokes."""
    ink = picture[..., 0] < 128
    runs = []
    for column in ink.T:
        edges = np.flatnonzero(np.diff(np.r_[0, column.astype(np.int8), 0]))
        runs.extend(edges[1::2] - edges[::2])
    return np.asarray(runs)


@pytest.mark.parametrize("texels_per_pixel", [0.8, 1.5, 3.0, 6.0, 12.0])
def test_stroke_width_on_screen_is_constant_across_mip_levels(gpu, texels_per_pixel):
    style = HatchingStyle(applications=(Application(0.5, 1.0),), ambient=0.0)  # horizontal strokes only
    with Renderer((SIZE, SIZE), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(plane_gbuffer(texels_per_pixel, style.texture_size))
        renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, 0.3, 0, 0, 0, 0]]))  # dark: all strokes drawn
        picture = renderer.render()
    runs = vertical_ink_runs(picture)
    assert len(runs) > 200
    median = float(np.median(runs))
    print(f"{texels_per_pixel} texels/pixel: median stroke width {median} px over {len(runs)} runs")
    assert abs(median - style.stroke_width) <= 0.5, "stroke width on screen should stay stroke_width pixels"
