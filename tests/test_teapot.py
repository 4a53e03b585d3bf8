"""Tests for the embedded Utah teapot (no Vulkan needed)."""

from __future__ import annotations

import time

import numpy as np
import pytest
import trimesh

from vkhatch.data.teapot import (
    TEAPOT_PARTS,
    TEAPOT_PATCHES,
    TEAPOT_VERTICES,
    control_points,
    teapot,
)

SUB = 12


@pytest.fixture(scope="module")
def mesh() -> trimesh.Trimesh:
    return teapot(SUB)


def _vertex_patch(subdivisions: int) -> np.ndarray:
    return np.repeat(np.arange(32), (subdivisions + 1) ** 2)


# --------------------------------------------------------------------- data


def test_data_sizes_and_indices() -> None:
    assert len(TEAPOT_VERTICES) == 306
    assert all(len(p) == 3 for p in TEAPOT_VERTICES)
    assert len(TEAPOT_PATCHES) == 32
    assert all(len(p) == 16 for p in TEAPOT_PATCHES)
    flat = [i for p in TEAPOT_PATCHES for i in p]
    # One-based, as in the classic table; 205, 206, 216, 223 are never used.
    assert min(flat) == 1
    assert max(flat) == 306
    assert set(range(1, 307)) - set(flat) == {205, 206, 216, 223}
    assert sum(len(r) for r in TEAPOT_PARTS.values()) == 32


def test_data_spot_checks() -> None:
    v = TEAPOT_VERTICES
    # One-based point numbers of the classic data set, z-up.
    assert v[1 - 1] == (1.4, 0.0, 2.4)  # first rim point
    assert v[2 - 1] == (1.4, -0.784, 2.4)
    assert v[5 - 1] == (1.3375, 0.0, 2.53125)
    assert v[49 - 1] == (1.75, 0.0, 1.875)
    assert v[121 - 1] == (-1.6, 0.0, 2.025)  # handle
    assert v[162 - 1] == (1.7, 0.0, 1.425)  # spout
    assert v[189 - 1] == (3.525, 0.0, 2.49375)
    assert v[204 - 1] == (0.0, 0.0, 3.15)  # lid top
    assert v[205 - 1] == (0.0, -0.002, 3.15)
    assert v[270 - 1] == (0.0, 0.0, 0.0)  # bottom centre
    assert v[306 - 1] == (1.425, -0.798, 0.0)
    assert TEAPOT_PATCHES[0] == tuple(range(1, 17))
    assert TEAPOT_PATCHES[1] == (
        4, 17, 18, 19, 8, 20, 21, 22, 12, 23, 24, 25, 16, 26, 27, 28
    )  # fmt: skip
    assert TEAPOT_PATCHES[14][12] == 69  # handle ends on a body point
    assert TEAPOT_PATCHES[20][:4] == (204, 204, 204, 204)
    assert TEAPOT_PATCHES[31] == (
        270, 270, 270, 270, 300, 305, 306, 279, 297, 303, 304, 275, 294, 301, 302, 271
    )  # fmt: skip
    # The data set is mirror-symmetric about the y = 0 plane (z-up).
    point_set = set(v)
    assert all((x, -y if y else 0.0, z) in point_set for x, y, z in v)
    # z-up extent as in the original.
    pts = np.asarray(TEAPOT_VERTICES)
    np.testing.assert_allclose(pts.min(0), [-3.0, -2.0, 0.0])
    np.testing.assert_allclose(pts.max(0), [3.525, 2.0, 3.15])


def test_control_points_frames() -> None:
    z_up = control_points(y_up=False)
    y_up = control_points(y_up=True)
    assert z_up.shape == y_up.shape == (32, 4, 4, 3)
    np.testing.assert_array_equal(z_up[0, 0, 0], [1.4, 0.0, 2.4])
    np.testing.assert_array_equal(y_up[0, 0, 0], [1.4, 2.4, 0.0])
    np.testing.assert_array_equal(y_up[..., 1], z_up[..., 2])
    np.testing.assert_array_equal(y_up[..., 2], -z_up[..., 1])


# --------------------------------------------------------------------- mesh


def test_counts(mesh: trimesh.Trimesh) -> None:
    assert len(mesh.faces) == 32 * SUB**2 * 2
    assert len(mesh.vertices) == 32 * (SUB + 1) ** 2
    assert mesh.visual.uv.shape == (len(mesh.vertices), 2)
    assert mesh.vertex_normals.shape == mesh.vertices.shape
    assert mesh.metadata["face_patch"].shape == (len(mesh.faces),)
    for n in (1, 3, 8):
        assert len(teapot(n).faces) == 64 * n * n


def test_finite_unit_normals_uv_range(mesh: trimesh.Trimesh) -> None:
    for arr in (mesh.vertices, mesh.vertex_normals, mesh.visual.uv):
        assert np.isfinite(arr).all()
    lengths = np.linalg.norm(mesh.vertex_normals, axis=1)
    np.testing.assert_allclose(lengths, 1.0, atol=1e-9)
    uv = mesh.visual.uv
    assert uv.min() >= 0.0
    assert uv.max() <= 1.0
    # uv are the patch grid parameters.
    grid = np.linspace(0.0, 1.0, SUB + 1)
    assert np.isin(np.round(uv * SUB), np.arange(SUB + 1)).all()
    np.testing.assert_allclose(uv[: SUB + 1, 0], grid)
    np.testing.assert_allclose(uv[: SUB + 1, 1], 0.0)


def test_y_up_extent(mesh: trimesh.Trimesh) -> None:
    lo, hi = mesh.bounds
    height = hi[1] - lo[1]
    width = hi[0] - lo[0]
    assert height == pytest.approx(3.15, abs=1e-9)
    assert 6.2 < width < 6.6
    assert height < width
    assert hi[2] - lo[2] == pytest.approx(4.0, abs=1e-9)  # body diameter
    assert lo[1] == pytest.approx(0.0, abs=1e-12)  # stands on y = 0
    vp = _vertex_patch(SUB)
    bottom = np.isin(vp, TEAPOT_PARTS["bottom"])
    assert mesh.vertices[bottom, 1].min() == pytest.approx(lo[1])
    lid = np.isin(vp, TEAPOT_PARTS["lid"])
    assert mesh.vertices[lid, 1].max() == pytest.approx(hi[1])
    # Spout toward +x, handle toward -x.
    assert mesh.vertices[np.isin(vp, TEAPOT_PARTS["spout"]), 0].min() > 1.6
    assert mesh.vertices[np.isin(vp, TEAPOT_PARTS["handle"]), 0].max() < -1.4


def test_normals_outward(mesh: trimesh.Trimesh) -> None:
    vp = _vertex_patch(SUB)
    v, n = mesh.vertices, mesh.vertex_normals
    body = np.isin(vp, TEAPOT_PARTS["body"])
    radial = (v[body][:, [0, 2]] * n[body][:, [0, 2]]).sum(1)
    assert (radial > 0).all()
    # Lid top points up; the bottom points down, turning outward at its rim.
    assert n[np.argmax(v[:, 1])][1] > 0.99
    bottom = np.isin(vp, TEAPOT_PARTS["bottom"])
    assert (n[bottom][:, 1] < 1e-9).all()
    flat = bottom & (np.hypot(v[:, 0], v[:, 2]) < 1.2)
    assert (n[flat][:, 1] < -0.99).all()
    rim = bottom & (np.hypot(v[:, 0], v[:, 2]) > 1.45)
    assert ((v[rim][:, [0, 2]] * n[rim][:, [0, 2]]).sum(1) > 0).all()


def test_degenerate_poles_have_normals(mesh: trimesh.Trimesh) -> None:
    v, n = mesh.vertices, mesh.vertex_normals
    on_axis = np.hypot(v[:, 0], v[:, 2]) < 1e-12
    top = on_axis & (v[:, 1] > 3.1)
    centre = on_axis & (v[:, 1] < 1e-12)
    assert top.sum() >= 4 * (SUB + 1)  # lid knob patches' collapsed edge
    assert centre.sum() >= 4 * (SUB + 1)  # bottom patches' collapsed edge
    assert (n[top][:, 1] > 0.999).all()
    assert (n[centre][:, 1] < -0.999).all()


def test_winding_matches_normals(mesh: trimesh.Trimesh) -> None:
    tri = mesh.vertices[mesh.faces]
    face_n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    vert_n = mesh.vertex_normals[mesh.faces].mean(axis=1)
    agree = (face_n * vert_n).sum(1) > 0
    assert agree.mean() > 0.98
    # trimesh's own face normals (zero for the pole triangles) agree as well.
    assert ((mesh.face_normals * vert_n).sum(1) > 0).mean() > 0.98
    # Every triangle with an area agrees; only the pole ones are degenerate.
    area = np.linalg.norm(face_n, axis=1)
    assert agree[area > 1e-12].all()
    assert (area <= 1e-12).sum() == 8 * SUB


def _coincident_pairs(mesh: trimesh.Trimesh, patches: range | list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Vertex index pairs from different patches at the same position."""
    vp = _vertex_patch(SUB)
    idx = np.flatnonzero(np.isin(vp, list(patches)))
    key = np.round(mesh.vertices[idx], 9)
    order = np.lexsort(key.T)
    idx, key = idx[order], key[order]
    pairs = []
    start = 0
    for end in range(1, len(idx) + 1):
        if end == len(idx) or (key[end] != key[start]).any():
            group = idx[start:end]
            for i in range(len(group)):
                for j in range(i + 1, len(group)):
                    if vp[group[i]] != vp[group[j]]:
                        pairs.append((group[i], group[j]))
            start = end
    a, b = np.array(pairs).T
    return a, b


@pytest.mark.parametrize(
    "parts",
    [("rim", "body", "bottom"), ("lid",), ("handle",), ("spout",)],
)
def test_uv_match_along_shared_edges(mesh: trimesh.Trimesh, parts: tuple[str]) -> None:
    patches = [p for name in parts for p in TEAPOT_PARTS[name]]
    a, b = _coincident_pairs(mesh, patches)
    v = mesh.vertices
    # Skip the poles, where a whole patch edge collapses to one point.
    keep = np.hypot(v[a, 0], v[a, 2]) > 1e-9
    a, b = a[keep], b[keep]
    assert len(a) > 0
    uv = mesh.visual.uv
    for k in (0, 1):
        x, y = uv[a, k], uv[b, k]
        same = np.isclose(x, y)
        wrap = np.isclose(x + y, 1.0) & np.isclose(np.abs(x - y), 1.0)
        assert (same | wrap).all(), parts


def test_body_patches_chain_around_axis(mesh: trimesh.Trimesh) -> None:
    side = SUB + 1
    grid = mesh.vertices.reshape(32, side, side, 3)  # (patch, v row, u column)
    uv = mesh.visual.uv.reshape(32, side, side, 2)
    for ring in ((0, 1, 2, 3), (4, 5, 6, 7), (8, 9, 10, 11), (20, 21, 22, 23)):
        for k in range(4):
            p, q = ring[k], ring[(k + 1) % 4]
            np.testing.assert_allclose(grid[p, :, -1], grid[q, :, 0], atol=1e-12)
            np.testing.assert_allclose(uv[p, :, -1, 0], 1.0)
            np.testing.assert_allclose(uv[q, :, 0, 0], 0.0)
            np.testing.assert_allclose(uv[p, :, -1, 1], uv[q, :, 0, 1])
    # Rim v = 1 is the upper body's v = 0, upper body v = 1 the lower's v = 0.
    np.testing.assert_allclose(grid[0:4, -1], grid[4:8, 0], atol=1e-12)
    np.testing.assert_allclose(grid[4:8, -1], grid[8:12, 0], atol=1e-12)


def test_deterministic_and_fast() -> None:
    teapot(SUB)  # warm up
    start = time.perf_counter()
    m1 = teapot(SUB)
    elapsed = time.perf_counter() - start
    m2 = teapot(SUB)
    np.testing.assert_array_equal(m1.vertices, m2.vertices)
    np.testing.assert_array_equal(m1.faces, m2.faces)
    np.testing.assert_array_equal(m1.vertex_normals, m2.vertex_normals)
    np.testing.assert_array_equal(m1.visual.uv, m2.visual.uv)
    assert elapsed < 0.5


def test_rejects_bad_subdivisions() -> None:
    with pytest.raises(ValueError):
        teapot(0)
