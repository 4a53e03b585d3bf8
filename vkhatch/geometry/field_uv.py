"""Stroke coordinates from a direction field (`uv = "field"`): per-corner UVs whose u and v
run along the field's two directions.

The surface is cut into patches (geodesic Voronoi cells, over the faces' adjacency with the
creases cut, of seeds about PATCH extents apart); the field is combed over each smooth part
(one of its four directions chosen per face, turning least from the face it was reached
from on a shortest-path tree, so neighbouring patches agree), and in each patch u, v are the
least-squares potentials whose gradients are the combed direction and its right-angle
partner, at the box projection's density (BOX_PROJECTION_REPEATS per largest extent): one
sparse solve over the cut mesh, whose vertices are split along the patch borders. Strokes
follow the field inside each patch and are cut at its border (the soup has UVs per corner,
so a border needs no shader change); each patch gets its own offset so that borders do not
line the strokes up.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from vkhatch.geometry.direction_field import DirectionField, FaceFrames, Welded, smooth_pairs
from vkhatch.model.mesh import BOX_PROJECTION_REPEATS

if TYPE_CHECKING:
    import scipy.sparse as sp

PATCH = 0.15  # seed spacing, a fraction of the largest extent (0.25 fitted the bunny's field 3 degrees worse)
REGULARIZATION = 1e-6  # pulls each patch's potentials toward 0 (fixes their free constants)


def face_graph(welded: Welded, frames: FaceFrames, extent: float) -> tuple[sp.csr_matrix, np.ndarray]:
    """(the faces' adjacency weighted by centroid distances, creases cut; component per face)."""
    import scipy.sparse as sp  # scipy where it is used: importing vkhatch stays light
    import scipy.sparse.csgraph as csgraph

    count = len(welded.faces)
    f, g, _ = smooth_pairs(welded, frames)  # creases are patch borders too
    centroid = welded.positions[welded.faces].mean(axis=1)
    length = np.maximum(np.linalg.norm(centroid[f] - centroid[g], axis=1), 1e-9 * extent)
    graph = sp.csr_matrix((np.concatenate([length, length]), (np.concatenate([f, g]), np.concatenate([g, f]))),
                          shape=(count, count))  # fmt: skip
    return graph, csgraph.connected_components(graph, directed=False)[1]


def patches(
    welded: Welded, graph: sp.csr_matrix, component: np.ndarray, valid: np.ndarray, extent: float
) -> np.ndarray:
    """The patch of each face: the nearest seed over the faces' adjacency, seeds one per
    grid cell of PATCH extents and component; -1 for faces without a frame."""
    import scipy.sparse.csgraph as csgraph

    centroid = welded.positions[welded.faces].mean(axis=1)
    cell = np.floor((centroid - centroid.min(axis=0)) / (PATCH * extent)).astype(np.int64)
    key = np.stack([component, *cell.T], axis=1)[valid]
    _, first = np.unique(key, axis=0, return_index=True)
    seeds = np.sort(np.nonzero(valid)[0][first])
    _, _, source = csgraph.dijkstra(graph, directed=False, indices=seeds, min_only=True, return_predecessors=True)
    patch = np.full(len(welded.faces), -1, np.int64)
    reached = valid & (source >= 0)
    patch[reached] = np.searchsorted(seeds, source[reached])
    return patch


def spanning_tree(
    graph: sp.csr_matrix, component: np.ndarray, valid: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(roots, predecessor, depth): shortest-path trees over each component from its first
    valid face; predecessor -1 at the roots and outside, depth the steps from the root."""
    import scipy.sparse.csgraph as csgraph

    count = len(component)
    faces = np.nonzero(valid)[0]
    _, first = np.unique(component[faces], return_index=True)
    roots = faces[first]
    _, predecessor, _ = csgraph.dijkstra(graph, directed=False, indices=roots, min_only=True, return_predecessors=True)
    predecessor = np.where(valid & (predecessor >= 0), predecessor, -1)
    # Depth by pointer jumping: log2(depth) steps of whole-array work.
    ancestor = np.where(predecessor >= 0, predecessor, np.arange(count))
    depth = (predecessor >= 0).astype(np.int64)
    while True:
        moving = ancestor[ancestor] != ancestor
        if not moving.any():
            break
        depth = depth + depth[ancestor]  # steps to the ancestor, then on to its ancestor
        ancestor = ancestor[ancestor]
    return roots, predecessor, depth


def comb(
    field: DirectionField, frames: FaceFrames, roots: np.ndarray, predecessor: np.ndarray, depth: np.ndarray
) -> np.ndarray:
    """(F, 3): per face the one of its field's four directions closest to the one chosen on
    the face it was reached from. A root takes the one nearest the up axis (y; x where it
    faces up): neighbouring patches, and separate parts, then agree on which of the field's
    two crossing directions their first layer of strokes follows."""
    d1 = field.direction
    d2 = np.cross(frames.normal, d1)
    candidates = np.stack([d1, d2, -d1, -d2], axis=1)  # (F, 4, 3)
    combed = d1.copy()
    up = np.where(np.abs(frames.normal[roots, 1:2]) > 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    combed[roots] = candidates[roots, np.argmax(np.einsum("fkc,fc->fk", candidates[roots], up), axis=1)]
    order = np.argsort(depth, kind="stable")
    bounds = np.searchsorted(depth[order], np.arange(1, int(depth.max(initial=0)) + 2))
    for start, stop in zip(bounds[:-1], bounds[1:], strict=True):
        faces = order[start:stop]
        faces = faces[predecessor[faces] >= 0]
        before = combed[predecessor[faces]]
        choice = np.argmax(np.einsum("fkc,fc->fk", candidates[faces], before), axis=1)
        combed[faces] = candidates[faces, choice]
    return combed


def gradient_basis(corners: np.ndarray, normal: np.ndarray, area: np.ndarray) -> np.ndarray:
    """(F, 3, 3): the gradient of each corner's hat function, (n x opposite edge) / 2A."""
    # corner i's opposite edge runs from corner i+1 to corner i+2
    opposite = np.roll(corners, -2, axis=1) - np.roll(corners, -1, axis=1)
    safe = np.where(area > 0, 2.0 * area, 1.0)[:, None, None]
    return np.cross(normal[:, None, :], opposite) / safe


def field_uv(welded: Welded, frames: FaceFrames, field: DirectionField, extent: float) -> tuple[np.ndarray, np.ndarray]:
    """((F, 3, 2) corner UVs, (F,) patch per face, -1 where the field has none)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    usable = frames.valid & field.valid
    frames_used = FaceFrames(frames.normal, frames.e1, frames.e2, frames.area, usable)
    graph, component = face_graph(welded, frames_used, extent)
    patch = patches(welded, graph, component, usable, extent)
    combed = comb(field, frames, *spanning_tree(graph, component, usable))
    repeats = BOX_PROJECTION_REPEATS / extent
    # The cut mesh: one vertex per (vertex, patch) pair its corners use.
    corner_patch = np.repeat(patch, 3)
    pairs = np.stack([welded.faces.ravel(), corner_patch], axis=1)
    _, cut = np.unique(pairs, axis=0, return_inverse=True)
    cut = cut.reshape(-1, 3)
    unknowns = int(cut.max()) + 1
    corners = welded.positions[welded.faces]
    basis = gradient_basis(corners, frames.normal, frames.area)  # (F, 3, 3)
    weight = np.where(patch >= 0, frames.area, 0.0)
    stiffness = np.einsum("f,fic,fjc->fij", weight, basis, basis)
    rows = np.repeat(cut, 3, axis=1).ravel()
    cols = np.tile(cut, (1, 3)).ravel()
    mass = np.bincount(cut.ravel(), np.repeat(weight / 3.0, 3), unknowns)
    scale_mass = REGULARIZATION * repeats * repeats  # per unit length^2 of the gradient terms
    matrix = sp.csr_matrix((stiffness.ravel(), (rows, cols)), shape=(unknowns, unknowns))
    matrix = matrix + sp.diags(scale_mass * mass + (mass == 0))
    partner = np.cross(frames.normal, combed)
    # The matrix is block-diagonal, a block per patch: its factors fill in within the patches only
    # (COLAMD: 0.3 s on a 100k-face torus, against 2 s with MMD_AT_PLUS_A).
    factors = spla.splu(matrix.tocsc(), permc_spec="COLAMD")
    uv = np.zeros((len(welded.faces), 3, 2))
    for axis, direction in enumerate((combed, partner)):
        flux = np.einsum("f,fic,fc->fi", weight * repeats, basis, direction)
        rhs = np.bincount(cut.ravel(), flux.ravel(), unknowns)
        uv[..., axis] = factors.solve(rhs)[cut]
    offset = np.random.default_rng(0).random((int(patch.max(initial=-1)) + 2, 2))
    uv += offset[patch + 1][:, None, :]
    return uv, patch
