"""Tests for the embedded Utah teapot (no Vulkan needed)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from vkhatch.data.teapot import (
    TEAPOT_PARTS,
    TEAPOT_PATCHES,
    TEAPOT_SURFACES,
    TEAPOT_VERTICES,
    UV_UNIT_LENGTH,
    control_points,
    teapot,
)

SUB = 12


@pytest.fixture(scope="module")
def mesh() -> trimesh.Trimesh:
    return teapot(SUB)


def _vertex_patch(subdivisions: int) -> np.ndarray:
    return np.repeat(np.arange(32), (subdivisions + 1) ** 2)


def _patch_parameters(subdivisions: int) -> np.ndarray:
    """The plain patch parameters (u, v) of every vertex: the UVs before scaling."""
    t = np.linspace(0.0, 1.0, subdivisions + 1)
    vv, uu = np.meshgrid(t, t, indexing="ij")
    return np.tile(np.stack([uu.ravel(), vv.ravel()], axis=1), (32, 1))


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


def test_finite_unit_normals(mesh: trimesh.Trimesh) -> None:
    for arr in (mesh.vertices, mesh.vertex_normals, mesh.visual.uv):
        assert np.isfinite(arr).all()
    lengths = np.linalg.norm(mesh.vertex_normals, axis=1)
    np.testing.assert_allclose(lengths, 1.0, atol=1e-9)


def test_uv_is_scaled_patch_parameters(mesh: trimesh.Trimesh) -> None:
    # Per patch U = u0 + su * u and V = v0 + sv * v with su, sv > 0 (orientation kept).
    side = SUB + 1
    uv = mesh.visual.uv.reshape(32, side, side, 2)
    param = _patch_parameters(SUB).reshape(32, side, side, 2)
    for p in range(32):
        for k in (0, 1):
            start = uv[p, 0, 0, k]
            scale = uv[p, -1, -1, k] - start
            assert scale > 0
            np.testing.assert_allclose(uv[p, ..., k], start + scale * param[p, ..., k], atol=1e-12)
    # The first patch (rim, +x) starts at (0, 0): the lip.
    np.testing.assert_allclose(uv[0, 0, 0], [0.0, 0.0])
    # The UVs do not depend on the tessellation: teapot(6)'s grid is every other
    # vertex of teapot(12)'s.
    coarse = teapot(SUB // 2).visual.uv.reshape(32, SUB // 2 + 1, SUB // 2 + 1, 2)
    np.testing.assert_allclose(coarse, uv[:, ::2, ::2], atol=1e-12)


def test_uv_scales_per_surface(mesh: trimesh.Trimesh) -> None:
    side = SUB + 1
    uv = mesh.visual.uv.reshape(32, side, side, 2)
    u_range = uv[:, 0, -1, 0] - uv[:, 0, 0, 0]
    v_range = uv[:, -1, 0, 1] - uv[:, 0, 0, 1]
    assert UV_UNIT_LENGTH == 3.0
    # UV units per patch around; whole per patch on the vessel, whole per turn elsewhere.
    expected = {"vessel": 1.0, "lid": 0.5, "handle": 0.5, "spout": 0.5}
    for name, rings in TEAPOT_SURFACES.items():
        patches = [p for ring in rings for p in ring]
        np.testing.assert_allclose(u_range[patches], expected[name], atol=1e-12)
        per_turn = expected[name] * len(rings[0])
        assert per_turn == round(per_turn) >= 1
        for ring in rings:
            assert len(ring) == len(rings[0])
            np.testing.assert_allclose(v_range[list(ring)], v_range[ring[0]], atol=1e-12)
    # Each patch of the 32 in exactly one surface, and the surfaces match the parts.
    flat = sorted(p for rings in TEAPOT_SURFACES.values() for ring in rings for p in ring)
    assert flat == list(range(32))
    vessel = {p for ring in TEAPOT_SURFACES["vessel"] for p in ring}
    assert vessel == {*TEAPOT_PARTS["rim"], *TEAPOT_PARTS["body"], *TEAPOT_PARTS["bottom"]}
    for name in ("lid", "handle", "spout"):
        assert {p for ring in TEAPOT_SURFACES[name] for p in ring} == set(TEAPOT_PARTS[name])
    # A body patch keeps its u range of 1 (its quarter circumference, 2.4 to 3.1
    # world units, is about UV_UNIT_LENGTH); v ranges are arc lengths over it.
    np.testing.assert_allclose(u_range[TEAPOT_PARTS["body"]], 1.0)
    np.testing.assert_allclose(v_range[4], 1.594 / UV_UNIT_LENGTH, rtol=1e-3)  # upper body
    np.testing.assert_allclose(v_range[8], 0.935 / UV_UNIT_LENGTH, rtol=1e-3)  # lower body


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


@pytest.mark.parametrize("surface", sorted(TEAPOT_SURFACES))
def test_uv_match_at_coincident_vertices(mesh: trimesh.Trimesh, surface: str) -> None:
    # Every pair of coincident vertices from different patches of a surface has
    # the same V (within 1e-6) and the same U (within 1e-6), except on the seam
    # where a ring closes, where U differs by exactly the whole number of UV
    # units per turn (only the texture's period 1 matters there).
    rings = TEAPOT_SURFACES[surface]
    a, b = _coincident_pairs(mesh, [p for ring in rings for p in ring])
    v = mesh.vertices
    # Skip the poles, where a whole patch edge collapses to one point.
    keep = np.hypot(v[a, 0], v[a, 2]) > 1e-9
    a, b = a[keep], b[keep]
    assert len(a) > 0
    uv = mesh.visual.uv
    np.testing.assert_allclose(uv[a, 1], uv[b, 1], atol=1e-6)
    du = np.abs(uv[a, 0] - uv[b, 0])
    per_turn = (uv[rings[0][0] * (SUB + 1) ** 2 + SUB, 0] - uv[rings[0][0] * (SUB + 1) ** 2, 0]) * len(rings[0])
    closing = du > 0.5
    np.testing.assert_allclose(du[~closing], 0.0, atol=1e-6)
    np.testing.assert_allclose(du[closing], per_turn, atol=1e-6)
    assert per_turn == pytest.approx(round(per_turn))
    # The closing seams are exactly the last patch's u = 1 edges of the rings.
    vp = _vertex_patch(SUB)
    last = {ring[-1] for ring in rings}
    seam = np.where(np.isin(vp[a], list(last)), a, b)[closing]
    assert np.isin(vp[seam], list(last)).all()
    column = (seam % (SUB + 1) ** 2) % (SUB + 1)
    assert (column == SUB).all()


def test_uv_continuous_along_shared_edges(mesh: trimesh.Trimesh) -> None:
    # The edges the surfaces are stitched along, by construction: around each
    # ring (u = 1 of one patch is u = 0 of the next) and down each chain of
    # rings (v = 1 of a patch is v = 0 of the patch below).
    side = SUB + 1
    grid = mesh.vertices.reshape(32, side, side, 3)  # (patch, v row, u column)
    uv = mesh.visual.uv.reshape(32, side, side, 2)
    for name, rings in TEAPOT_SURFACES.items():
        for ring in rings:
            n = len(ring)
            per_turn = (uv[ring[0], 0, -1, 0] - uv[ring[0], 0, 0, 0]) * n
            for k in range(n):
                p, q = ring[k], ring[(k + 1) % n]
                np.testing.assert_allclose(grid[p, :, -1], grid[q, :, 0], atol=1e-12)
                np.testing.assert_allclose(uv[p, :, -1, 1], uv[q, :, 0, 1], atol=1e-12)
                wrap = per_turn if k == n - 1 else 0.0
                np.testing.assert_allclose(uv[p, :, -1, 0] - wrap, uv[q, :, 0, 0], atol=1e-12, err_msg=name)
        for upper, lower in zip(rings[:-1], rings[1:], strict=True):
            for p, q in zip(upper, lower, strict=True):
                np.testing.assert_allclose(grid[p, -1], grid[q, 0], atol=1e-12)
                np.testing.assert_allclose(uv[p, -1], uv[q, 0], atol=1e-12, err_msg=name)
    # The chains start at V = 0: the lip, the lid's top, the tubes' first ends.
    for rings in TEAPOT_SURFACES.values():
        np.testing.assert_allclose(uv[list(rings[0]), 0, :, 1], 0.0, atol=1e-12)


def test_body_patches_chain_around_axis(mesh: trimesh.Trimesh) -> None:
    side = SUB + 1
    grid = mesh.vertices.reshape(32, side, side, 3)  # (patch, v row, u column)
    uv = mesh.visual.uv.reshape(32, side, side, 2)
    for ring in ((0, 1, 2, 3), (4, 5, 6, 7), (8, 9, 10, 11), (31, 30, 29, 28)):
        for k in range(4):
            p, q = ring[k], ring[(k + 1) % 4]
            np.testing.assert_allclose(grid[p, :, -1], grid[q, :, 0], atol=1e-12)
            # Patch k spans U in [k, k + 1]: one texture repeat per quarter turn.
            np.testing.assert_allclose(uv[p, :, 0, 0], k)
            np.testing.assert_allclose(uv[p, :, -1, 0], k + 1)
            np.testing.assert_allclose(uv[p, :, -1, 1], uv[q, :, 0, 1])
    # Rim v = 1 is the upper body's v = 0, upper body v = 1 the lower's v = 0,
    # and the lower body's v = 1 the bottom's v = 0, column by column.
    np.testing.assert_allclose(grid[0:4, -1], grid[4:8, 0], atol=1e-12)
    np.testing.assert_allclose(grid[4:8, -1], grid[8:12, 0], atol=1e-12)
    np.testing.assert_allclose(grid[8:12, -1], grid[[31, 30, 29, 28], 0], atol=1e-12)


def _world_per_uv(mesh: trimesh.Trimesh, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sqrt(world area / UV area) of each non-degenerate face, and its patch."""
    tri = mesh.vertices[mesh.faces]
    world = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    t = uv[mesh.faces]
    e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    ok = (world > 1e-10) & (area > 1e-12)
    return np.sqrt(world[ok] / area[ok]), mesh.metadata["face_patch"][ok]


def _spread(ratio: np.ndarray) -> float:
    lo, hi = np.percentile(ratio, [5, 95])
    return float(hi / lo)


def _part_medians(ratio: np.ndarray, patch: np.ndarray) -> dict[str, float]:
    return {name: float(np.median(ratio[np.isin(patch, patches)])) for name, patches in TEAPOT_PARTS.items()}


def test_uv_density_roughly_uniform(mesh: trimesh.Trimesh) -> None:
    # World length per UV unit, face by face: the 5th to 95th percentile spread
    # is 2.9 (it was 5.4 with the plain patch parameters as UVs), and the
    # parts' medians are within a factor 1.7 (2.98 before: rim 0.74, body 2.03).
    ratio, patch = _world_per_uv(mesh, mesh.visual.uv)
    assert _spread(ratio) < 3.2
    medians = _part_medians(ratio, patch)
    assert max(medians.values()) / min(medians.values()) < 2.0
    # The body keeps about UV_UNIT_LENGTH world units per UV unit.
    assert 0.8 * UV_UNIT_LENGTH < medians["body"] < 1.1 * UV_UNIT_LENGTH
    # Both bounds fail for the old UVs (the patch parameters themselves).
    old_ratio, old_patch = _world_per_uv(mesh, _patch_parameters(SUB))
    assert _spread(old_ratio) > 5.0
    old_medians = _part_medians(old_ratio, old_patch)
    assert max(old_medians.values()) / min(old_medians.values()) > 2.5


def test_deterministic() -> None:
    """The same mesh every time (how long it takes is tools/bench.py's to show)."""
    m1 = teapot(SUB)
    m2 = teapot(SUB)
    np.testing.assert_array_equal(m1.vertices, m2.vertices)
    np.testing.assert_array_equal(m1.faces, m2.faces)
    np.testing.assert_array_equal(m1.vertex_normals, m2.vertex_normals)
    np.testing.assert_array_equal(m1.visual.uv, m2.visual.uv)


def test_rejects_bad_subdivisions() -> None:
    with pytest.raises(ValueError):
        teapot(0)


def test_a_files_own_vertex_normals_are_kept(tmp_path):
    """An OBJ's vn lines reach the G-buffer's vertex layout; trimesh would recompute them."""
    from scipy.spatial import cKDTree

    from vkhatch.io.mesh_file import load_mesh

    sphere = trimesh.creation.icosphere(subdivisions=2)
    normals = sphere.vertex_normals * np.array([-1.0, 1.0, 1.0])  # not what trimesh would compute
    trimesh.Trimesh(sphere.vertices, sphere.faces, vertex_normals=normals, process=False).export(
        tmp_path / "odd.obj", include_normals=True
    )
    data = load_mesh(tmp_path / "odd.obj")
    positions, kept = data.world_positions, data.vertices[:, 3:6].astype(np.float64)
    expected = normals[cKDTree(sphere.vertices).query(positions)[1]]
    assert np.abs(kept - expected).max() < 1e-5
