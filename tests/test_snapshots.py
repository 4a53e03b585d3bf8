"""G-buffer-based snapshot tests.

Raster: the G-buffer of each fixed scene against the stored one (tests/data/gbuffer_*.npz).
Compute: the hatching pass run on each *stored* G-buffer against tests/snapshots/hatch_*.png,
so a change in the rasterizer cannot hide a change in the hatching and vice versa.
`pytest --update-snapshots` rewrites both (raster first, so the compute snapshots use
the fresh G-buffers).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import DATA, assert_matches_snapshot, write_failure_images
from snapshot_scenes import SCENES

from vkhatch.gbuffer import CHANNELS, load_gbuffer, save_gbuffer
from vkhatch.renderer import Renderer

ALL_CHANNELS = tuple(CHANNELS)


def gbuffer_path(scene):
    return DATA / f"gbuffer_{scene.name}.npz"


def rasterize(gpu, scene) -> tuple[dict, np.ndarray]:
    with Renderer(scene.size, context=gpu, extra_channels=ALL_CHANNELS) as renderer:
        mesh = scene.load()
        renderer.set_mesh(mesh)
        renderer.set_camera(scene.camera(mesh))
        renderer.set_lights(scene.lights)
        renderer.render()
        return renderer.gbuffer_arrays(), renderer.view_lights


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: s.name)
def test_raster_gbuffer_matches_stored(gpu, scene, update_snapshots):
    arrays, lights = rasterize(gpu, scene)
    path = gbuffer_path(scene)
    if update_snapshots:
        DATA.mkdir(exist_ok=True)
        save_gbuffer(path, {**arrays, "lights": lights})
        return
    stored = load_gbuffer(path)
    try:
        compare_gbuffers(arrays, stored, lights)
    except AssertionError:
        where = write_failure_images(f"gbuffer_{scene.name}", normal_picture(arrays), normal_picture(stored))
        raise AssertionError(f"G-buffer of {scene.name} differs; normal-channel images in {where}") from None


def normal_picture(arrays: dict) -> np.ndarray:
    """The normal channel as an 8-bit picture (background black), for failure images."""
    n = arrays["normal"].astype(np.float64)
    return np.round(np.clip((n[..., :3] * 0.5 + 0.5) * n[..., 3:], 0, 1) * 255).astype(np.uint8)


def compare_gbuffers(arrays: dict, stored: dict, lights: np.ndarray) -> None:
    covered, stored_covered = arrays["normal"][..., 3] > 0.5, stored["normal"][..., 3] > 0.5
    # Coverage may differ only along silhouettes (rasterization rules differ between devices).
    assert np.mean(covered != stored_covered) < 0.005, "coverage differs"
    both = covered & stored_covered

    def unit(n):  # stored as float16: renormalize before measuring angles
        n = n[both, :3].astype(np.float64)
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    cos = np.sum(unit(arrays["normal"]) * unit(stored["normal"]), axis=1)
    assert np.quantile(cos, 0.01) > np.cos(np.radians(2.0)), "normals moved by more than 2 degrees"
    uv_error = np.abs(arrays["uv"][both] - stored["uv"][both]).max(axis=1)
    assert np.quantile(uv_error, 0.99) < 1e-3, "uv moved"
    depth_error = np.abs(arrays["depth"][both, 0] - stored["depth"][both, 0]) / stored["depth"][both, 0]
    assert np.quantile(depth_error, 0.99) < 1e-3, "depth moved"
    deriv_error = np.abs(arrays["uv_deriv"][both].astype(np.float64) - stored["uv_deriv"][both]).max(axis=1)
    scale = np.abs(stored["uv_deriv"][both].astype(np.float64)).max(axis=1) + 1e-6
    assert np.quantile(deriv_error / scale, 0.95) < 0.02, "uv derivatives moved"
    np.testing.assert_allclose(lights, stored["lights"], atol=1e-6)


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: s.name)
def test_hatching_on_stored_gbuffer_matches_snapshot(gpu, scene, update_snapshots):
    stored = load_gbuffer(gbuffer_path(scene))
    with Renderer(scene.size, context=gpu) as renderer:
        renderer.load_gbuffer(stored)
        renderer.set_view_lights(stored["lights"])
        picture = renderer.render()
        assert renderer.stats["raster_passes"] == 0
    assert_matches_snapshot(f"hatch_{scene.name}", picture, update_snapshots)
