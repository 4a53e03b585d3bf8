"""Lighting model, light strokes, and stroke colours from the base colour."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from conftest import DATA
from PIL import Image as PILImage
from snapshot_scenes import SNAPSHOT_STYLES, use_stored

import vkhatch
from vkhatch.errors import InputError
from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.model.light import Light, Lighting, Material
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.lighting import light_surface
from vkhatch.rendering.renderer import Renderer


def quad(texture: np.ndarray | None = None) -> trimesh.Trimesh:
    """A unit square facing +z with UVs over [0, 1]^2, optionally textured."""
    vertices = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    material = (
        trimesh.visual.material.SimpleMaterial(image=PILImage.fromarray(texture)) if texture is not None else None
    )
    visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    return trimesh.Trimesh(vertices, faces, visual=visual, process=False)


def test_base_colour_channel_from_texture_and_material(gpu):
    texture = np.zeros((2, 2, 4), np.uint8)
    texture[..., 3] = 255
    texture[0, 0, :3], texture[0, 1, :3] = (255, 0, 0), (0, 255, 0)  # top row of the image
    texture[1, 0, :3], texture[1, 1, :3] = (0, 0, 255), (255, 255, 255)
    big = np.repeat(np.repeat(texture, 32, axis=0), 32, axis=1)  # 64x64: not mistaken for a placeholder
    style = HatchingStyle(surface="base")
    with Renderer((64, 64), context=gpu, style=style) as renderer:
        renderer.set_material(Material(color=(1.0, 0.5, 1.0)))
        renderer.set_mesh(quad(big))
        renderer.set_camera(vkhatch.Camera(eye=(0, 0, 3.0), target=(0, 0, 0), fov_y_deg=20))
        renderer.render()
        base = renderer.gbuffer_arrays()["base_color"]
    # Image top row = high v = top of the picture; the material colour halves green.
    np.testing.assert_allclose(base[16, 16, :3], (255, 0, 0), atol=3)
    np.testing.assert_allclose(base[16, 48, :3], (0, 128, 0), atol=3)
    np.testing.assert_allclose(base[48, 16, :3], (0, 0, 255), atol=3)
    np.testing.assert_allclose(base[48, 48, :3], (255, 128, 255), atol=3)


def test_stroke_colours_follow_the_base_colour(gpu):
    """With shades of the base colour, every covered pixel is its base colour times one
    scalar (the dark shade mixed by coverage): the hue under a stroke is the base's."""
    scene_style = SNAPSHOT_STYLES["icosphere"]["base_shades"]
    style = vkhatch.HatchingStyle(surface="base", stroke_colors="shades", dark_shade=scene_style.dark_shade)
    stored = load_gbuffer(DATA / "gbuffer_icosphere.npz")
    with Renderer((192, 192), context=gpu, style=style) as renderer:
        use_stored(renderer, stored)
        picture = renderer.render().astype(np.float64)
    base = stored["base_color"][..., :3].astype(np.float64)
    covered = (stored["normal"][..., 3] > 0.5) & np.all(base > 60, axis=2)
    ratio = picture[covered] / base[covered]
    assert np.quantile(ratio.max(axis=1) - ratio.min(axis=1), 0.99) < 0.03
    darkened = ratio.mean(axis=1) < 0.8
    assert darkened.mean() > 0.05  # strokes were drawn, in shades of the base


def test_intensities_are_clamped_not_wrapped():
    n = np.array([[0.0, 0.0, 1.0]] * 3)
    p = np.array([[0.0, 0.0, -5.0]] * 3)
    bright = Lighting(np.array([[0, 0, 1, 3.0, 0, 0, 0, 0]]), Material(specular=4.0, shininess=2.0))
    intensity, highlight = light_surface(n, p, 0.5, bright)
    assert np.all(intensity == 1.0) and np.all(highlight == 1.0)
    dark = Lighting(np.array([[0, 0, -1, 1.0, 0, 0, 0, 0]]), Material(specular=1.0))
    intensity, highlight = light_surface(n, p, 0.0, dark)
    assert np.all(intensity == 0.0) and np.all(highlight == 0.0)


def test_point_lights_fade_with_distance_and_relighting_skips_rasterization(gpu):
    near = Light(position=(0.0, 0.0, 1.0), intensity=1.0, range=1.0)
    view = np.eye(4)
    lighting = Lighting(np.array([near.view_space(view)]))
    n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    p = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -3.0]])
    intensity, _ = light_surface(n, p, 0.0, lighting)
    np.testing.assert_allclose(intensity, [1.0 / (1 + 1), 1.0 / (1 + 16)])
    with Renderer((96, 72), context=gpu) as renderer:
        renderer.set_mesh(None)
        first = renderer.render()
        point = Light(position=tuple(renderer.camera.eye), intensity=1.0)
        lit = renderer.render(light=[point, Light((0, 1, 0), 0.3)])
        renderer.set_material(Material(specular=0.8, shininess=16))
        shiny = renderer.render(style=HatchingStyle(light_strokes=True, paper=(0.6, 0.6, 0.6)))
        assert renderer.stats["raster_passes"] == 1
    assert not np.array_equal(first, lit) and not np.array_equal(lit, shiny)


def test_bad_lights_and_materials_are_refused():
    with pytest.raises(InputError, match="intensity"):
        Light(intensity=-1)
    with pytest.raises(InputError, match="position"):
        Light(position=(0, float("nan"), 0))
    with pytest.raises(InputError, match="range"):
        Light(position=(0, 0, 0), range=0)
    with pytest.raises(InputError, match="shininess"):
        Material(shininess=0)
    with pytest.raises(InputError, match="colour"):
        Material(color=(2, 0, 0))


def test_a_files_flat_material_colour_is_the_base_colour():
    from vkhatch.io.mesh_file import load_mesh

    box = trimesh.creation.box()
    red = trimesh.visual.material.SimpleMaterial(diffuse=[255, 0, 0, 255])
    box.visual = trimesh.visual.TextureVisuals(uv=np.zeros((len(box.vertices), 2)), material=red)
    mesh = load_mesh(box)
    np.testing.assert_allclose(mesh.vertices[:, 8:12], np.tile([1.0, 0.0, 0.0, 1.0], (len(mesh.vertices), 1)))
    plain = load_mesh(None)  # trimesh's grey placeholder material is not a colour
    assert np.all(plain.vertices[:, 8:12] == 1.0) and plain.texture is None
