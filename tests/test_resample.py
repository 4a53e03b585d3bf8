"""Area resampling (single strokes from users' images) and the raster textures' mip chains."""

from __future__ import annotations

import numpy as np

from vkhatch.textures.resample import cutout_mip_chain, mip_chain, resample


def test_resample_keeps_the_mean():
    rng = np.random.default_rng(0)
    values = rng.random((37, 301, 3))
    down = resample(values, 128, axis=1)
    assert down.shape == (37, 128, 3)
    np.testing.assert_allclose(down.mean(), values.mean(), rtol=1e-12)
    up = resample(np.full((5, 7, 3), 0.3), 32, axis=0)
    np.testing.assert_allclose(up, 0.3)


def test_a_mip_chain_halves_down_to_one_texel_and_keeps_the_mean():
    rng = np.random.default_rng(1)
    image = rng.random((37, 64, 4)).astype(np.float16)
    levels = mip_chain(image)
    assert [level.shape[:2] for level in levels] == [(37, 64), (18, 32), (9, 16), (4, 8), (2, 4), (1, 2), (1, 1)]
    assert levels[0] is image and all(level.dtype == np.float16 for level in levels)
    np.testing.assert_allclose(levels[-1][0, 0].astype(np.float64), image.astype(np.float64).mean(axis=(0, 1)),
                               atol=2e-3)  # fmt: skip


def test_a_cut_out_drawing_s_levels_take_no_colour_from_transparent_texels():
    """A red opaque half beside a transparent green half: the coarse texel is half covered
    and red (plain averaging would make it brown, darkening a cut-out drawing's edge)."""
    image = np.zeros((2, 2, 4), np.uint8)
    image[:, 0] = (255, 0, 0, 255)
    image[:, 1] = (0, 255, 0, 0)
    cut_out, plain = cutout_mip_chain(image)[1], mip_chain(image)[1]
    assert tuple(cut_out[0, 0]) == (255, 0, 0, 128)
    assert tuple(plain[0, 0]) == (128, 128, 0, 128)
    blank = cutout_mip_chain(np.zeros((4, 4, 4), np.uint8))
    assert all((level == 0).all() for level in blank)  # all transparent: the plain average


def test_weighted_levels_average_only_where_the_weight_is():
    """A billboard's normal map: normals averaged over the drawing's coverage only."""
    normals = np.zeros((2, 2, 4), np.float16)
    normals[:, 0] = (0.6, 0.0, 0.8, 0.3)  # inside the drawing
    normals[:, 1] = (0.0, 0.0, 1.0, 0.0)  # outside it
    weights = np.array([[1.0, 0.0], [1.0, 0.0]], np.float32)
    level = mip_chain(normals, weights)[1][0, 0].astype(np.float64)
    np.testing.assert_allclose(level, (0.6, 0.0, 0.8, 0.3), atol=1e-3)
    np.testing.assert_allclose(mip_chain(normals)[1][0, 0].astype(np.float64), (0.3, 0.0, 0.9, 0.15), atol=1e-3)
