"""Stroke coordinates from a direction field (`uv = "field"`): per-corner UVs whose u and v
run along the field's two directions.

The surface is cut into patches (geodesic Voronoi cells, over the faces' adjacency with the
creases cut, of seeds about PATCH extents apart); the field is combed over each smooth part
(one of its four directions chosen per face, turning least from the face it was reached
from on shortest-path trees grown from the steep faces whose first layer plainly runs
around the up axis, `around_up`); u and v are the least-squares potentials whose gradients
are the combed direction and its right-angle partner, at the box projection's density
(BOX_PROJECTION_REPEATS per largest extent), a gradient's turn from the direction costing
ACROSS_WEIGHT times its change of length, over the mesh cut (`cut_vertices`) along the
borders of the patches that a spanning tree of their adjacency does not join (each of
those closes a loop of patches, round a body or a handle, round which potentials cannot
return to themselves) and along the switch lines where the combing meets itself crossed.
Across the joined borders the strokes run on (where they ended, the ends flickered as the
view moved); the soup has UVs per corner, so a cut needs no shader change.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from vkhatch.geometry.direction_field import DirectionField, FaceFrames, Welded, smooth_pairs
from vkhatch.model.mesh import BOX_PROJECTION_REPEATS

if TYPE_CHECKING:
    import scipy.sparse as sp

PATCH = 0.3  # seed spacing, a fraction of the largest extent (docs/styles.md: fewer cuts flicker less)
# The potentials' gradients may change in length (a stroke spacing the level of detail
# absorbs) ACROSS_WEIGHT times more readily than they may turn from the field: a field with
# curl (round a body of changing girth) is followed in direction, not in spacing.
ACROSS_WEIGHT = 50.0
REGULARIZATION = 1e-6  # pulls the potentials toward 0 (fixes their free constants)
AGREEMENT = float(np.sqrt(0.5))  # two faces' combed directions agree within 45 degrees: else a switch line
ANCHOR_DEGREES = 30.0  # a steep face's field within this of horizontal or vertical anchors the combing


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
    graph: sp.csr_matrix, component: np.ndarray, valid: np.ndarray, anchored: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(roots, predecessor, depth): shortest-path trees from the `anchored` faces, and over
    each component without one from its first valid face; predecessor -1 at the roots and
    outside, depth the steps from the nearest root."""
    import scipy.sparse.csgraph as csgraph

    count = len(component)
    anchored = anchored & valid
    faces = np.nonzero(valid & ~np.isin(component, component[anchored]))[0]
    _, first = np.unique(component[faces], return_index=True)
    roots = np.union1d(np.nonzero(anchored)[0], faces[first])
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


def around_up(field: DirectionField, frames: FaceFrames) -> tuple[np.ndarray, np.ndarray]:
    """((F,) bool, (F, 3)): the faces that anchor the combing, and per face the unit
    direction around the up axis (y) in its plane, n x y normalized: seen from above,
    anticlockwise. A face anchors where it is steep (within 45 degrees of vertical) and its
    field runs within ANCHOR_DEGREES of that direction or of up: there the first layer is
    unambiguously the field's direction nearer horizontal."""
    around = np.cross(frames.normal, [0.0, 1.0, 0.0])
    length = np.linalg.norm(around, axis=1)
    around = np.divide(around, length[:, None], out=np.zeros_like(around), where=length[:, None] > 0)
    cos_angle = np.einsum("fc,fc->f", field.direction, around)
    steep = length * length > 0.5
    clear = np.abs(2.0 * cos_angle * cos_angle - 1.0) > np.cos(np.radians(2 * ANCHOR_DEGREES))  # |cos 2 theta|
    return steep & clear & field.valid & frames.valid, around


def comb(
    field: DirectionField,
    frames: FaceFrames,
    around: np.ndarray,
    roots: np.ndarray,
    predecessor: np.ndarray,
    depth: np.ndarray,
) -> np.ndarray:
    """(F, 3): per face the one of its field's four directions closest to the one chosen on
    the face it was reached from. A root takes the one nearest `around` (around_up) where it
    has one: the first layer of strokes then runs around an upright body (cross-contour, as
    an illustrator hatches a figure and as the teapot's own UVs run), wherever the combing
    starts; a root without one (a part that nowhere stands steep) the one nearest the x axis."""
    d1 = field.direction
    d2 = np.cross(frames.normal, d1)
    candidates = np.stack([d1, d2, -d1, -d2], axis=1)  # (F, 4, 3)
    combed = d1.copy()
    toward = np.where(np.linalg.norm(around[roots], axis=1, keepdims=True) > 0.5, around[roots], [[1.0, 0.0, 0.0]])
    combed[roots] = candidates[roots, np.argmax(np.einsum("fkc,fc->fk", candidates[roots], toward), axis=1)]
    order = np.argsort(depth, kind="stable")
    bounds = np.searchsorted(depth[order], np.arange(1, int(depth.max(initial=0)) + 2))
    for start, stop in zip(bounds[:-1], bounds[1:], strict=True):
        faces = order[start:stop]
        faces = faces[predecessor[faces] >= 0]
        before = combed[predecessor[faces]]
        choice = np.argmax(np.einsum("fkc,fc->fk", candidates[faces], before), axis=1)
        combed[faces] = candidates[faces, choice]
    return combed


def cut_vertices(welded: Welded, frames: FaceFrames, patch: np.ndarray, combed: np.ndarray) -> np.ndarray:
    """(F, 3): the cut mesh's vertex of each corner. Two faces share their common edge's two
    vertices where they meet across a smooth edge with combed directions that agree (within
    45 degrees), in one patch or in two patches joined on the patches' spanning tree
    (`patch_tree`); everywhere else the mesh is cut: at the other patch borders (each closes
    a loop of patches, round which the potentials need not return to themselves), creases,
    and the switch lines where the combing, going round a singularity of the field from two
    sides, picked crossing directions (without that cut the potentials average the two, and
    on Spot strokes crossed at 50 degrees instead of 90 on a tenth of the surface)."""
    import scipy.sparse as sp
    import scipy.sparse.csgraph as csgraph

    f, g, edge = smooth_pairs(welded, frames)
    agree = (patch[f] >= 0) & (patch[g] >= 0) & (np.einsum("ec,ec->e", combed[f], combed[g]) > AGREEMENT)
    count = int(patch.max(initial=-1)) + 1
    pair = np.minimum(patch[f], patch[g]) * count + np.maximum(patch[f], patch[g])
    joined = np.isin(pair, patch_tree(patch[f][agree], patch[g][agree], count))
    keep = agree & ((patch[f] == patch[g]) | joined)
    f, g, edge = f[keep], g[keep], edge[:, keep]
    faces = welded.faces
    links = []
    for vertex in edge:  # the edge's two ends: join the corners of f and g on that vertex
        corner_f = 3 * f + np.argmax(faces[f] == vertex[:, None], axis=1)
        corner_g = 3 * g + np.argmax(faces[g] == vertex[:, None], axis=1)
        links.append((corner_f, corner_g))
    rows = np.concatenate([a for a, _ in links])
    cols = np.concatenate([b for _, b in links])
    corners = 3 * len(faces)
    graph = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(corners, corners))
    return csgraph.connected_components(graph, directed=False)[1].reshape(-1, 3)


def patch_tree(patch_f: np.ndarray, patch_g: np.ndarray, count: int) -> np.ndarray:
    """The patch pairs (a, b), a < b, as keys a * count + b, on a maximum spanning tree of
    the patches' adjacency weighted by how many agreeing edges (patch_f[i], patch_g[i]) join
    them: across those borders the potentials are one, so the strokes run on; a tree of
    patches has no loop, so the potentials never have to return to themselves."""
    import scipy.sparse as sp
    import scipy.sparse.csgraph as csgraph

    across = patch_f != patch_g
    lo, hi = np.minimum(patch_f, patch_g)[across], np.maximum(patch_f, patch_g)[across]
    shared = sp.coo_matrix((np.ones(len(lo)), (lo, hi)), shape=(count, count)).tocsr()  # duplicates summed
    shared.data = 1.0 / shared.data  # a minimum spanning tree of 1 / shared edges
    tree = csgraph.minimum_spanning_tree(shared).tocoo()
    return np.minimum(tree.row, tree.col).astype(np.int64) * count + np.maximum(tree.row, tree.col)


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
    anchored, around = around_up(field, frames)
    combed = comb(field, frames, around, *spanning_tree(graph, component, usable, anchored))
    repeats = BOX_PROJECTION_REPEATS / extent
    cut = cut_vertices(welded, frames_used, patch, combed)
    unknowns = int(cut.max()) + 1
    corners = welded.positions[welded.faces]
    basis = gradient_basis(corners, frames.normal, frames.area)  # (F, 3, 3)
    weight = np.where(patch >= 0, frames.area, 0.0)
    rows = np.repeat(cut, 3, axis=1).ravel()
    cols = np.tile(cut, (1, 3)).ravel()
    mass = np.bincount(cut.ravel(), np.repeat(weight / 3.0, 3), unknowns)
    scale_mass = REGULARIZATION * repeats * repeats  # per unit length^2 of the gradient terms
    partner = np.cross(frames.normal, combed)
    uv = np.zeros((len(welded.faces), 3, 2))
    for axis, (direction, across) in enumerate(((combed, partner), (partner, combed))):
        # |grad - direction|^2, its component across the direction weighted ACROSS_WEIGHT times
        along_b = np.einsum("fic,fc->fi", basis, direction)
        across_b = np.einsum("fic,fc->fi", basis, across)
        stiffness = weight[:, None, None] * (
            along_b[:, :, None] * along_b[:, None, :] + ACROSS_WEIGHT * across_b[:, :, None] * across_b[:, None, :]
        )
        matrix = sp.csr_matrix((stiffness.ravel(), (rows, cols)), shape=(unknowns, unknowns))
        matrix = matrix + sp.diags(scale_mass * mass + (mass == 0))
        factors = spla.splu(matrix.tocsc(), permc_spec="COLAMD")
        flux = np.einsum("f,fi->fi", weight * repeats, along_b)
        rhs = np.bincount(cut.ravel(), flux.ravel(), unknowns)
        uv[..., axis] = factors.solve(rhs)[cut]
    return uv, patch
