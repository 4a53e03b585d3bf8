"""Back-face culling: closed meshes are turned outward and drawn with back faces culled, with
the same G-buffer as without; open meshes are drawn from both sides."""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh
import vulkan as vk

from vkhatch.graph.gbuffer import CHANNELS
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.camera import Camera
from vkhatch.rendering.renderer import Renderer


def sphere() -> trimesh.Trimesh:
    return trimesh.creation.icosphere(subdivisions=3)


def inverted_sphere() -> trimesh.Trimesh:
    inside_out = sphere()
    inside_out.invert()  # every face wound inward
    return inside_out


def signed_volume(rows: np.ndarray) -> float:
    """Of a triangle soup as MeshData.vertices stores it: positive when wound outward."""
    corners = rows[:, :3].astype(np.float64).reshape(-1, 3, 3)
    return float(np.einsum("ij,ij->", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])) / 6)


def rasterize(gpu, mesh, camera: Camera | None = None, size=(120, 90)):
    """Every G-buffer channel, and the cull mode the raster pass was recorded with."""
    with Renderer(size, context=gpu, extra_channels=tuple(CHANNELS)) as renderer:
        renderer.set_mesh(mesh)
        if camera is not None:
            renderer.set_camera(camera)
        renderer.render()
        return renderer.gbuffer_arrays(), renderer.raster.cull_mode


def test_closed_meshes_are_found_and_turned_outward():
    assert load_mesh(sphere()).closed
    assert load_mesh(trimesh.creation.torus(1.0, 0.3)).closed
    inverted = load_mesh(inverted_sphere())
    assert inverted.closed and signed_volume(inverted.vertices) > 0
    # Two bodies wound opposite ways: each is turned outward on its own.
    pair = trimesh.util.concatenate([sphere(), inverted_sphere().apply_translation((3.0, 0.0, 0.0))])
    mesh = load_mesh(pair)
    half = len(mesh.vertices) // 2
    assert mesh.closed and signed_volume(mesh.vertices[:half]) > 0 and signed_volume(mesh.vertices[half:]) > 0
    # Vertices split at seams (as files store them) still make a closed mesh.
    soup = sphere()
    assert load_mesh(
        trimesh.Trimesh(
            soup.vertices[soup.faces].reshape(-1, 3), np.arange(3 * len(soup.faces)).reshape(-1, 3), process=False
        )
    ).closed
    # Open: the embedded teapot (open spout, the lid apart from the rim, tubes ending on the
    # body), an open cylinder, a single quad.
    assert not load_mesh(None).closed
    tube = trimesh.creation.cylinder(0.5, 1.0)
    tube.update_faces(np.abs(tube.face_normals[:, 2]) < 0.5)  # without its caps
    assert not load_mesh(tube).closed


def test_a_closed_mesh_renders_the_same_with_back_faces_culled(gpu):
    for source in (sphere(), inverted_sphere(), trimesh.creation.torus(1.0, 0.3)):
        mesh = load_mesh(source)
        culled, mode = rasterize(gpu, mesh)
        drawn, mode_open = rasterize(gpu, dataclasses.replace(mesh, closed=False))
        assert mode == vk.VK_CULL_MODE_BACK_BIT and mode_open == vk.VK_CULL_MODE_NONE
        assert (culled["normal"][..., 3] > 0.5).mean() > 0.1
        for channel in CHANNELS:
            np.testing.assert_array_equal(culled[channel], drawn[channel], err_msg=channel)


def test_culling_removes_the_back_faces(gpu):
    """From the centre of a closed sphere every face is a back face: culled, nothing is drawn;
    the same faces marked open are drawn all around."""
    mesh = load_mesh(sphere())
    inside = Camera(eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0))
    culled, _ = rasterize(gpu, mesh, inside)
    drawn, _ = rasterize(gpu, dataclasses.replace(mesh, closed=False), inside)
    assert not (culled["normal"][..., 3] > 0.5).any()
    assert (drawn["normal"][..., 3] > 0.5).all()


def test_an_open_mesh_is_drawn_from_both_sides(gpu):
    quad = trimesh.Trimesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [[0, 1, 2], [0, 2, 3]], process=False)
    mesh = load_mesh(quad)
    assert not mesh.closed
    for z in (3.0, -3.0):
        arrays, mode = rasterize(gpu, mesh, Camera(eye=(0.0, 0.0, z), target=(0.0, 0.0, 0.0)))
        assert mode == vk.VK_CULL_MODE_NONE
        covered = arrays["normal"][..., 3] > 0.5
        assert covered.mean() > 0.2
        assert np.all(arrays["normal"][covered, 2] > 0.99)  # the normal faces the camera from either side
