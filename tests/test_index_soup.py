"""The raster pass draws a mesh indexed (vkhatch/model/mesh.py index_soup): each distinct
vertex row once, in the order of first use. The indexed soup is the soup bit for bit, even
when every row's hash collides; the G-buffer snapshots (tests/test_snapshots.py) hold the
raster pass to the pictures the soup drew."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vkhatch.io.mesh_file import load_mesh
from vkhatch.model import mesh as mesh_module
from vkhatch.model.mesh import VERTEX_FLOATS, index_soup


def check(soup: np.ndarray, once: bool = True) -> tuple[np.ndarray, np.ndarray]:
    vertices, indices = index_soup(soup)
    assert indices.dtype == np.uint32 and len(indices) == len(soup)
    assert np.array_equal(vertices[indices].view(np.uint32), soup.view(np.uint32))  # bit for bit
    distinct = np.unique(np.ascontiguousarray(soup).view(np.uint32), axis=0)
    if once:
        assert len(vertices) == len(distinct)  # each distinct row once
    assert len(vertices) >= len(distinct)
    firsts = np.unique(indices, return_index=True)[1]
    assert np.all(np.diff(firsts) > 0)  # vertex k is first used before vertex k + 1
    return vertices, indices


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(1, 120), st.integers(0, 2**32 - 1))
def test_the_indexed_soup_is_the_soup(distinct: int, rows: int, seed: int):
    rng = np.random.default_rng(seed)
    table = rng.standard_normal((distinct, VERTEX_FLOATS)).astype(np.float32)
    table[rng.random(table.shape) < 0.2] = -0.0  # -0.0 and 0.0 are different bits, kept apart
    table[rng.random(table.shape) < 0.2] = 0.0
    check(np.ascontiguousarray(table[rng.integers(0, distinct, rows)]))


def test_colliding_hashes_never_merge_different_rows(monkeypatch):
    """Every row hashed alike: only the whole-row comparison tells them apart. A row may then
    come twice (equal rows are no longer next to each other), but never a wrong one."""
    monkeypatch.setattr(mesh_module, "row_hash", lambda words: np.zeros(len(words), np.uint64))
    rng = np.random.default_rng(3)
    table = rng.standard_normal((7, VERTEX_FLOATS)).astype(np.float32)
    check(np.ascontiguousarray(table[rng.integers(0, 7, 200)]), once=False)


def test_an_odd_row_width_is_indexed_too():
    rng = np.random.default_rng(4)
    table = rng.standard_normal((5, 3)).astype(np.float32)
    check(np.ascontiguousarray(table[rng.integers(0, 5, 50)]))


def test_the_teapot_shares_its_corners():
    """The teapot's 9,216 triangles draw about one vertex per two triangles (a closed surface
    with smooth normals), not three per triangle."""
    teapot = load_mesh(None)
    vertices, _ = check(teapot.vertices)
    assert len(vertices) < 0.7 * teapot.face_count
    assert teapot.indexed is teapot.indexed  # made once per mesh
