"""The direction field (vkhatch/geometry/direction_field.py) and its mesh-level entry point
(vkhatch/geometry/field_mesh.py): the field follows the principal curvature directions where
the curvature is anisotropic (a cylinder's side, a torus) and the up-axis guide where it is
not (a sphere); it is smooth; it is kept in the disk cache by the mesh's content; bad input
(non-manifold edges, zero-area faces, several components, too many faces) never raises and
is said once."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

from vkhatch.geometry import field_mesh as field_mesh_module
from vkhatch.geometry.direction_field import direction_field, dual_edges, face_frames, weld
from vkhatch.geometry.field_mesh import field_data, field_mesh
from vkhatch.io.mesh_file import prepare_mesh
from vkhatch.model.mesh import MeshData
from vkhatch.textures import disk_cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(tmp_path))
    return tmp_path


def field_of(mesh: trimesh.Trimesh):
    data = prepare_mesh(mesh)
    welded = weld(data.vertices)
    extent = float(np.max(data.bounds[1] - data.bounds[0]))
    return welded, direction_field(welded, extent), face_frames(welded, extent)


def cross_angle(direction: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Degrees from `direction` to the nearest of the four directions +-reference, +-n x reference
    (both unit and tangent): 0 to 45."""
    cosine = np.clip(np.abs(np.einsum("fc,fc->f", direction, reference)), 0.0, 1.0)
    angle = np.degrees(np.arccos(cosine))  # 0..90
    return np.minimum(angle, 90.0 - angle)


def test_a_cylinder_side_follows_its_axis_and_circumference():
    welded, field, frames = field_of(trimesh.creation.cylinder(radius=0.5, height=3.0, sections=48))
    side = np.abs(frames.normal[:, 2]) < 0.1  # the cylinder's axis is z
    axis = np.tile([0.0, 0.0, 1.0], (int(side.sum()), 1))
    assert side.sum() > 50
    assert np.median(cross_angle(field.direction[side], axis)) < 3.0
    assert np.median(field.anisotropy[side]) > 0.3  # the curvature itself asks for it (the caps share its normals)


def test_a_torus_follows_its_meridians_and_parallels():
    welded, field, frames = field_of(trimesh.creation.torus(major_radius=1.0, minor_radius=0.35))
    centroid = welded.positions[welded.faces].mean(axis=1)
    parallel = np.cross([0.0, 0.0, 1.0], centroid)  # around the torus' axis (z)
    parallel /= np.linalg.norm(parallel, axis=1, keepdims=True)
    assert np.percentile(cross_angle(field.direction, parallel), 90) < 8.0


def test_a_sphere_has_no_curvature_direction_and_follows_the_up_axis():
    welded, field, frames = field_of(trimesh.creation.icosphere(subdivisions=3))
    assert np.median(field.anisotropy) < 0.1  # umbilic: the guide decides
    up = np.array([0.0, 1.0, 0.0])
    meridian = up - frames.normal * (frames.normal @ up)[:, None]
    length = np.linalg.norm(meridian, axis=1)
    away = length > 0.5  # away from the poles, where the meridians meet
    meridian = meridian[away] / length[away, None]
    assert np.median(cross_angle(field.direction[away], meridian)) < 5.0


def test_the_field_is_smooth_between_neighbouring_faces():
    mesh = trimesh.creation.icosphere(subdivisions=3)
    mesh.vertices *= [1.0, 0.6, 0.4]  # an ellipsoid: curvature directions everywhere but umbilics
    welded, field, frames = field_of(mesh)
    f, g, _ = dual_edges(welded.faces, frames.valid)
    # g's direction moved onto f's plane, then compared modulo a quarter turn
    moved = field.direction[g] - frames.normal[f] * np.einsum("ec,ec->e", field.direction[g], frames.normal[f])[:, None]
    moved /= np.linalg.norm(moved, axis=1, keepdims=True)
    assert np.median(cross_angle(field.direction[f], moved)) < 3.0


def test_field_data_is_kept_in_the_disk_cache_by_the_meshs_content(cache, monkeypatch):
    mesh = prepare_mesh(trimesh.creation.icosphere(subdivisions=2))
    first = field_data(mesh)
    assert len(list(cache.glob("field-*.npz"))) == 1

    def refuse(mesh):
        raise AssertionError("computed again, although the disk cache holds the field")

    monkeypatch.setattr(field_mesh_module, "compute_field", refuse)
    again = field_data(MeshData(mesh.vertices.copy(), mesh.bounds, mesh.has_uv))  # same content, another object
    np.testing.assert_array_equal(first.uv, again.uv)
    moved = mesh.vertices.copy()
    moved[:3, 0] += 0.01
    with pytest.raises(AssertionError, match="computed again"):
        field_data(MeshData(moved, mesh.bounds, mesh.has_uv))


def test_field_uvs_replace_the_meshs_and_are_made_once_per_mesh(cache):
    mesh = prepare_mesh(trimesh.creation.icosphere(subdivisions=2))
    drawn = field_mesh(mesh)
    assert drawn is field_mesh(mesh)  # the raster pass uploads meshes by identity
    np.testing.assert_array_equal(drawn.vertices[:, :6], mesh.vertices[:, :6])
    np.testing.assert_array_equal(drawn.vertices[:, 8:], mesh.vertices[:, 8:])
    assert not np.array_equal(drawn.vertices[:, 6:8], mesh.vertices[:, 6:8])


def broken_mesh() -> trimesh.Trimesh:
    """Three components (a sphere; a fan of three triangles on one edge: non-manifold; a lone
    triangle facing straight up, with no curvature and no guide), a zero-area face and an
    isolated vertex."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    fan_vertices = np.array([[3, 0, 0], [3, 1, 0], [4, 0, 0], [2, 0, 0], [3, 0, 1], [3, 2, 2], [9, 9, 9],
                             [0, 5, 0], [0, 5, 1], [1, 5, 0]], float)  # fmt: skip
    fan_faces = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [0, 1, 5], [7, 8, 9]]) + len(sphere.vertices)
    zero = np.array([[0, 0, 1]])  # two corners the same: no area
    vertices = np.concatenate([sphere.vertices, fan_vertices])
    faces = np.concatenate([sphere.faces, fan_faces, zero])
    return trimesh.Trimesh(vertices, faces, process=False)


def test_bad_input_gets_a_field_where_it_can_and_the_box_projection_elsewhere_said_once(cache):
    mesh = prepare_mesh(broken_mesh(), name="broken")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        data = field_data(mesh)
    messages = [str(w.message) for w in caught]
    assert len(messages) == 1 and "'broken'" in messages[0] and "box projection" in messages[0]
    assert "1 of its" in messages[0]  # the lone upward triangle; the zero-area face goes unsaid
    assert np.isfinite(data.uv).all()
    assert (data.patch[:-2] >= 0).all()  # every other face with an area, non-manifold fan included
    assert data.patch[-2] == -1 and data.patch[-1] == -1  # the lone triangle, the zero-area face: box projection


def test_a_mesh_above_the_face_limit_is_drawn_with_the_box_projection(cache, monkeypatch):
    monkeypatch.setattr(field_mesh_module, "MAX_FIELD_FACES", 100)
    mesh = prepare_mesh(trimesh.creation.icosphere(subdivisions=2), name="big")
    with pytest.warns(RuntimeWarning, match="more than the 100"):
        data = field_data(mesh)
    assert (data.patch == -1).all()
    same = np.all(np.abs(data.uv.reshape(-1, 2) - mesh.vertices[:, 6:8]) < 1e-5, axis=1)
    assert same.mean() > 0.95  # the box projection (ties between axes may round the other way)
