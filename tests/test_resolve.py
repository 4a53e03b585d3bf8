"""Supersampling: the resolve pass (glsl/resolve.comp) held to its box-filter twin
(vkhatch/reference/resolve.py), and the renderer's supersampled frames."""

from __future__ import annotations

import numpy as np
import pytest

from vkhatch.errors import InputError
from vkhatch.passes.resolve import RESOLVED
from vkhatch.reference.resolve import box_resolve
from vkhatch.rendering.renderer import Renderer

SIZE = (45, 30)  # off the tile grid at every factor


@pytest.mark.parametrize("factor", [2, 4])
def test_resolve_matches_its_twin(gpu, factor):
    """Every resolved pixel is the box mean of its k x k block of the supersampled picture,
    read back, to within the rgba8 store's rounding (half a level)."""
    with Renderer(SIZE, context=gpu, supersample=factor) as renderer:
        renderer.set_mesh(None)
        picture = renderer.render()
        full = renderer.image_arrays("color")
        resolved = renderer.image_arrays(RESOLVED)
    assert full.shape[:2] == (SIZE[1] * factor, SIZE[0] * factor)
    assert picture.shape == (SIZE[1], SIZE[0], 3)
    expected = box_resolve(full[..., :3], factor) * 255
    error = np.abs(picture.astype(np.float64) - expected)
    print(f"factor {factor}: largest difference {error.max():.3f} levels")
    assert error.max() <= 0.5 + 1e-6
    assert np.array_equal(picture, resolved[: SIZE[1], : SIZE[0], :3])
    assert len(np.unique(picture)) > len(np.unique(full[..., :3])) // 2  # grey levels appear


def test_a_broken_resolve_twin_is_caught(gpu):
    """A twin that drops the block's last column is off by more than the rounding."""
    with Renderer(SIZE, context=gpu, supersample=2) as renderer:
        renderer.set_mesh(None)
        picture = renderer.render()
        full = renderer.image_arrays("color")[..., :3]
    broken = box_resolve(np.repeat(full[:, ::2], 2, axis=1), 2) * 255
    assert np.abs(picture.astype(np.float64) - broken).max() > 0.5


def test_supersampled_frames_keep_the_size_and_the_timings(gpu):
    with Renderer(SIZE, context=gpu, supersample=2) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        assert (renderer.width, renderer.height) == SIZE
        assert renderer.render_size == (2 * SIZE[0], 2 * SIZE[1])
        assert renderer.timings_ms["resolve"] > 0
        assert renderer.plan.passes[-1] == "resolve"


@pytest.mark.parametrize("value", [3, 0, True, "2", 2.5])
def test_bad_supersampling_is_a_one_line_error(gpu, value):
    with pytest.raises(InputError, match="supersample") as info:
        Renderer(SIZE, context=gpu, supersample=value)
    assert "\n" not in str(info.value)


def test_a_supersampled_frame_draws_the_output_pixels_strokes(gpu):
    """At k x k supersampling the hatching pass picks the level of detail of the output
    pixel (footprint_scale = k) and matches its twin given the same factor, while a twin at
    the render pixel's level (footprint_scale 1) draws other strokes."""
    from reference_bounds import check_exact, differing

    from vkhatch.model.style import HatchingStyle
    from vkhatch.reference.hatching import hatch

    with Renderer(SIZE, context=gpu, supersample=2, style=HatchingStyle()) as renderer:  # no outline pass
        renderer.set_mesh(None)
        renderer.render()
        full = renderer.image_arrays("color")[..., :3]
        gbuffer = renderer.gbuffer_arrays()
        texture, lighting, style = renderer.stroke_pass.texture, renderer.lighting, renderer.style
    reference, _, margin = hatch(gbuffer, texture, style, lighting, return_margin=True, footprint_scale=2.0)
    check_exact("teapot at 2x2 supersampling", full, reference, margin)
    finer = hatch(gbuffer, texture, style, lighting, footprint_scale=1.0)
    assert differing(full, finer).mean() > 0.01
