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
from snapshot_scenes import BY_NAME, SCENES, SNAPSHOT_STYLES, use_stored

from vkhatch.graph.gbuffer import CHANNELS
from vkhatch.io.gbuffer_file import load_gbuffer, save_gbuffer
from vkhatch.rendering.renderer import Renderer

ALL_CHANNELS = tuple(CHANNELS)


def gbuffer_path(scene):
    return DATA / f"gbuffer_{scene.name}.npz"


def rasterize(gpu, scene) -> dict:
    """The scene's G-buffer, every channel, with the lighting it was drawn with."""
    with Renderer(scene.size, context=gpu, extra_channels=ALL_CHANNELS) as renderer:
        mesh = scene.load()
        renderer.set_material(scene.material)
        renderer.set_mesh(mesh)
        renderer.set_camera(scene.camera(mesh))
        renderer.set_lights(scene.lights)
        renderer.render()
        material = scene.material
        return {
            **renderer.gbuffer_arrays(),
            "lights": renderer.view_lights,
            "view_tan": np.array(renderer.lighting.view_tan),
            "material": np.array([*material.color, material.specular, material.shininess]),
        }


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: s.name)
def test_raster_gbuffer_matches_stored(gpu, scene, update_snapshots):
    arrays = rasterize(gpu, scene)
    path = gbuffer_path(scene)
    if update_snapshots:
        DATA.mkdir(exist_ok=True)
        save_gbuffer(path, arrays)
        return
    stored = load_gbuffer(path)
    try:
        compare_gbuffers(arrays, stored)
    except AssertionError:
        where = write_failure_images(f"gbuffer_{scene.name}", normal_picture(arrays), normal_picture(stored))
        raise AssertionError(f"G-buffer of {scene.name} differs; normal-channel images in {where}") from None


def normal_picture(arrays: dict) -> np.ndarray:
    """The normal channel as an 8-bit picture (background black), for failure images."""
    n = arrays["normal"].astype(np.float64)
    return np.round(np.clip((n[..., :3] * 0.5 + 0.5) * n[..., 3:], 0, 1) * 255).astype(np.uint8)


def compare_gbuffers(arrays: dict, stored: dict) -> None:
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
    color_error = np.abs(arrays["base_color"][both].astype(int) - stored["base_color"][both]).max(axis=1)
    assert np.quantile(color_error, 0.99) <= 2, "base colour moved"
    if "object_position" in stored:  # stored only by the scenes made after the object channels were added
        position_error = np.abs(arrays["object_position"][both] - stored["object_position"][both]).max(axis=1)
        assert np.quantile(position_error, 0.99) < 1e-3, "object position moved"
        # Screen-space rates, like the UV derivatives: derivative rules differ between drivers.
        rate_error = np.abs(arrays["object_rate"][both].astype(np.float64) - stored["object_rate"][both]).max(axis=1)
        scale = np.abs(stored["object_rate"][both].astype(np.float64)).max(axis=1) + 1e-6
        assert np.quantile(rate_error / scale, 0.95) < 0.02, "object rates moved"
    for key in ("lights", "view_tan", "material"):
        np.testing.assert_allclose(arrays[key], stored[key], atol=1e-6, err_msg=key)


STYLE_CASES = [(scene, name) for scene, styles in SNAPSHOT_STYLES.items() for name in styles]


@pytest.mark.parametrize("scene_name, style_name", STYLE_CASES, ids=[f"{a}-{b}" for a, b in STYLE_CASES])
def test_hatching_on_stored_gbuffer_matches_snapshot(gpu, scene_name, style_name, update_snapshots):
    scene, style = BY_NAME[scene_name], SNAPSHOT_STYLES[scene_name][style_name]
    stored = load_gbuffer(gbuffer_path(scene))
    with Renderer(scene.size, context=gpu, style=style) as renderer:
        use_stored(renderer, stored)
        picture = renderer.render()
        assert renderer.stats["raster_passes"] == 0
    assert_matches_snapshot(f"{style_name}_{scene.name}", picture, update_snapshots)
