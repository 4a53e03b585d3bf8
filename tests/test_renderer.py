"""The renderer: only what is called for, whole-image coverage, relighting, meshes, framing."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh

import vkhatch
from vkhatch.errors import DeviceError, InputError
from vkhatch.io.mesh_file import load_mesh
from vkhatch.rendering import raster
from vkhatch.rendering.renderer import Renderer


def test_only_the_channels_the_passes_read_are_rasterized(gpu):
    with Renderer((64, 64), context=gpu) as renderer:
        assert renderer.plan.channels == ("normal", "uv", "uv_deriv", "depth")
        assert set(renderer.gbuffer.images) == {"normal", "uv", "uv_deriv", "depth"}  # no base colour
        assert renderer.gbuffer.by_location()[4] is None
        renderer.set_mesh(None)
        renderer.render()
        depth = renderer.gbuffer_arrays()["depth"][..., 0]
        covered = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
        assert np.all(depth[covered] > 0) and np.all(depth[~covered] == 0)
    coloured = vkhatch.HatchingStyle(surface="base", stroke_colors="shades")
    with Renderer((64, 64), context=gpu, style=coloured) as renderer:
        assert "base_color" in renderer.gbuffer.images
    with Renderer((64, 64), context=gpu) as renderer:  # switching to it adds the channel once
        renderer.set_material(vkhatch.Material(color=(0.9, 0.2, 0.1)))
        renderer.set_mesh(None)
        plain = renderer.render()
        red = renderer.render(style=coloured)
        assert "base_color" in renderer.gbuffer.images and renderer.stats["raster_passes"] == 2
        renderer.render(light=(1, 0, 1))
        assert renderer.stats["raster_passes"] == 2
    assert np.abs(plain[..., 0].astype(int) - plain[..., 2]).max() <= 2
    assert (red[..., 0].astype(int) - red[..., 2] > 60).any()


def test_the_gbuffer_grows_in_place_and_a_failed_growth_changes_nothing(gpu, monkeypatch):
    """A style needing a channel the G-buffer lacks adds only that image (and the raster
    pass's render target): the channels, passes and pipelines made before are kept, and a
    later style without it keeps it. A growth that fails leaves the renderer as it was."""
    with Renderer((48, 32), context=gpu) as renderer:
        renderer.set_mesh(None)
        ink = renderer.render(style="ink")
        images, made = dict(renderer.gbuffer.images), renderer.stats["passes_made"]

        def no_target(*args, **kwargs):
            raise DeviceError("vkCreateRenderPass failed: VK_ERROR_OUT_OF_HOST_MEMORY")

        monkeypatch.setattr(raster, "RenderTarget", no_target)
        with pytest.raises(DeviceError, match="vkCreateRenderPass"):
            renderer.render(style="pointillism")
        monkeypatch.undo()
        assert renderer.gbuffer.images == images and renderer.style == vkhatch.as_style("ink")
        assert np.array_equal(renderer.render(), ink)
        renderer.render(style="pointillism")
        assert renderer.gbuffer.channels == ("normal", "uv", "uv_deriv", "depth", "base_color")
        assert all(renderer.gbuffer.images[name] is image for name, image in images.items())
        made_after = renderer.stats["passes_made"]
        assert np.array_equal(renderer.render(style="ink"), ink)  # through the kept pass
        assert renderer.stats["passes_made"] == made_after > made and "base_color" in renderer.gbuffer.images


@pytest.mark.parametrize("size", [(1, 1), (9, 7), (33, 17), (8, 16)])
def test_every_pixel_is_written_for_sizes_off_the_workgroup_grid(gpu, size):
    """A fully covered G-buffer lit at intensity 1 draws no stroke: every pixel must be paper."""
    w, h = size
    normal = np.zeros((h, w, 4), np.float32)
    normal[..., 2], normal[..., 3] = 1.0, 1.0
    gbuffer = {
        "normal": normal,
        "uv": np.zeros((h, w, 2)),
        "uv_deriv": np.full((h, w, 4), 1e-3),
        "depth": np.ones((h, w, 1)),
    }
    style = vkhatch.HatchingStyle(paper=(0.2, 0.4, 0.6))
    with Renderer(size, context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(np.array([[0.0, 0.0, 1.0, 1.0, 0, 0, 0, 0]]))
        picture = renderer.render()
    assert picture.shape == (h, w, 3)
    assert np.all(picture == np.round(np.array(style.paper) * 255).astype(np.uint8))


def test_relighting_and_restyling_skip_rasterization(gpu):
    with Renderer((96, 72), context=gpu) as renderer:
        renderer.set_mesh(None)
        first = renderer.render()
        assert renderer.stats["raster_passes"] == 1
        relit = renderer.render(light=(1.0, -0.2, 0.3))
        restyled = renderer.render(style=vkhatch.HatchingStyle(ambient=0.5))
        assert renderer.stats["raster_passes"] == 1 and renderer.stats["frames"] == 3
        assert not np.array_equal(first, relit) and not np.array_equal(relit, restyled)
        renderer.set_camera(vkhatch.fit_camera(renderer.mesh, 96 / 72, azimuth_deg=-60))
        renderer.render()
        assert renderer.stats["raster_passes"] == 2


def test_density_follows_the_light(gpu):
    """Facing the light: little ink; facing away: much more."""
    with Renderer((128, 96), context=gpu) as renderer:
        renderer.set_mesh(None)
        lit = renderer.render(light=renderer.camera.eye)  # light from the camera
        dark = renderer.render(light=[-v for v in renderer.camera.eye])  # light from behind
    covered = np.any(lit < 255, axis=2) | np.any(dark < 255, axis=2)
    assert covered.any()
    assert dark[covered].mean() < lit[covered].mean() - 40


def test_mesh_without_uvs_uses_the_box_projection(gpu):
    box = trimesh.creation.box(extents=(1.0, 2.0, 0.5))
    mesh = load_mesh(box)
    assert not mesh.has_uv
    assert np.isfinite(mesh.vertices).all()
    picture = vkhatch.render(box, size=(80, 60))
    assert picture.shape == (60, 80, 3) and np.any(picture < 200)


def test_framing_keeps_every_vertex_in_the_picture():
    mesh = load_mesh(None)
    for aspect in (16 / 9, 1.0, 0.5):
        camera = vkhatch.fit_camera(mesh, aspect)
        clip = (
            camera.projection_matrix(aspect)
            @ camera.view_matrix()
            @ np.c_[mesh.vertices[:, :3], np.ones(len(mesh.vertices))].T
        ).T
        ndc = clip[:, :3] / clip[:, 3:]
        assert np.abs(ndc[:, :2]).max() <= 1.0
        assert np.abs(ndc[:, :2]).max() > 0.85  # and fills the frame
        assert ndc[:, 2].min() >= 0 and ndc[:, 2].max() <= 1


def test_nan_vertices_and_empty_meshes_are_refused():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], float)
    with pytest.raises(InputError, match="NaN"):
        load_mesh(trimesh.Trimesh(vertices, [[0, 1, 2]], process=False))
    with pytest.raises(InputError, match="no triangles"):
        load_mesh(trimesh.Trimesh(np.zeros((0, 3)), np.zeros((0, 3), int), process=False))


def test_impossible_sizes_are_refused(gpu):
    for size in [(0, 10), (10, -1), (gpu.max_image_size + 1, 8), (1.5, 2), ("a", 3)]:
        with pytest.raises(InputError):
            Renderer(size, context=gpu)


def test_every_method_of_a_closed_renderer_raises_the_same_clean_error(gpu):
    renderer = Renderer((32, 32), context=gpu)
    renderer.set_mesh(None)
    renderer.render()
    arrays = renderer.gbuffer_arrays()
    renderer.close()
    renderer.close()  # idempotent
    calls = {
        "render": lambda: renderer.render(),
        "set_mesh": lambda: renderer.set_mesh(None),
        "set_style": lambda: renderer.set_style(vkhatch.HatchingStyle(seed=3)),
        "set_lights": lambda: renderer.set_lights((1, 1, 1)),
        "set_camera": lambda: renderer.set_camera(None),
        "set_material": lambda: renderer.set_material(vkhatch.Material(specular=0.5)),
        "set_view_lighting": lambda: renderer.set_view_lighting(np.zeros((1, 8))),
        "load_gbuffer": lambda: renderer.load_gbuffer(arrays),
        "gbuffer_arrays": lambda: renderer.gbuffer_arrays(),
        "image_arrays": lambda: renderer.image_arrays("color"),
    }
    for name, call in calls.items():
        with pytest.raises(vkhatch.DeviceError, match="^this renderer is closed$"):
            call()
        print(f"{name}: refused")


def test_a_refused_light_change_leaves_the_renderer_as_it_was(gpu):
    with Renderer((32, 32), context=gpu) as renderer:
        renderer.set_mesh(None)
        before = renderer.render()
        with pytest.raises(InputError, match="at most 8 lights, got 9"):
            renderer.set_lights([vkhatch.Light()] * 9)
        renderer.set_material(vkhatch.Material(specular=0.0))  # raised "at most 8 lights" when lights were stored first
        renderer.set_camera(None)
        assert len(renderer.lights) == 1
        assert np.array_equal(renderer.render(), before)


def test_the_api_takes_a_preset_name_or_a_style_file_wherever_a_style_goes(gpu, tmp_path):
    style_file = tmp_path / "mine.toml"
    style_file.write_text('base = "ink"\nseed = 3\n')
    with Renderer((48, 32), context=gpu, style="pencil") as renderer:
        assert renderer.style == vkhatch.PRESETS["pencil"]
        renderer.set_mesh(None)
        renderer.render(style="ink")
        assert renderer.style == vkhatch.PRESETS["ink"]
        renderer.set_style(style_file)
        assert renderer.style.seed == 3 and renderer.style.scheme == "lookup"
        for bad in (3, ["ink"], "no-such-preset"):
            with pytest.raises(InputError, match="^style"):
                renderer.set_style(bad)
        with pytest.raises(InputError, match="^material must be a vkhatch.Material"):
            renderer.set_material("red")
        assert renderer.style.seed == 3  # refused changes change nothing
    with pytest.raises(InputError, match="^style"):
        vkhatch.render(style=42, size=(16, 16))
    with pytest.raises(InputError, match="^material must be"):
        vkhatch.render(material="red", size=(16, 16))
    assert vkhatch.render(style="pencil", size=(48, 32)).shape == (32, 48, 3)


def test_a_mesh_texture_over_the_device_limit_is_refused_before_any_upload(gpu):
    mesh = trimesh.creation.box()
    data = load_mesh(mesh)
    limit = gpu.max_image_size
    wide = dataclasses.replace(data, texture=np.zeros((1, limit + 1, 4), np.uint8))
    with Renderer((32, 32), context=gpu) as renderer:
        created = gpu.created["image"]
        with pytest.raises(InputError, match=rf"texture is {limit + 1}x1 pixels, over the device limit of {limit}"):
            renderer.set_mesh(wide)
        assert gpu.created["image"] == created and renderer.mesh is None


def test_bad_arguments_to_renderer_methods_are_input_errors_naming_them(gpu):
    with Renderer((16, 16), context=gpu) as renderer:
        renderer.set_mesh(None)
        calls = {
            "camera must be a vkhatch.Camera": lambda: renderer.set_camera("front"),
            "view-space lights must be \\(L, 8\\)": lambda: renderer.set_view_lighting(np.zeros(5)),
            "view-space lights must be finite": lambda: renderer.set_view_lighting(np.full((1, 8), np.nan)),
            "view_tan must be two positive numbers": lambda: renderer.set_view_lighting(np.zeros((1, 8)), (0, 1)),
            "light must be a Light": lambda: renderer.render(light="abc"),
            "a light is \\(x, y, z\\)": lambda: renderer.set_lights([(1, 2)]),
        }
        for message, call in calls.items():
            with pytest.raises(InputError, match=message):
                call()
        assert renderer.render().shape == (16, 16, 3)  # and the renderer still works


def test_frames_create_no_vulkan_object(gpu):
    """Relit, re-rasterized and restyled (data only) frames reuse every object."""
    with Renderer((48, 32), context=gpu) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        renderer.render(style=vkhatch.HatchingStyle(seed=1))
        before = dict(gpu.created)
        for i in range(5):
            renderer.render(light=(i - 2, 1, 1))
            renderer.set_camera(None)
            renderer.render(style=vkhatch.HatchingStyle(seed=1, ambient=0.1 + 0.05 * i))
        assert dict(gpu.created) == before


@pytest.mark.parametrize("texture", [np.zeros((4, 4, 3), np.uint8), np.zeros((4, 4, 4), np.float32), np.zeros((4, 4))])
def test_a_mesh_texture_that_is_not_rgba8_is_refused_in_one_line(gpu, texture):
    mesh = dataclasses.replace(load_mesh(None), texture=texture)
    with Renderer((16, 16), context=gpu) as renderer:
        with pytest.raises(InputError, match=r"\(H, W, 4\) uint8 RGBA") as info:
            renderer.set_mesh(mesh)
        assert "\n" not in str(info.value)
        with pytest.raises(InputError, match=r"\(H, W, 4\) uint8 RGBA"):
            renderer.set_scene(vkhatch.Scene.single(mesh))
