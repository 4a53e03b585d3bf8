"""A smooth 4-fold symmetric direction field per mesh face, along the principal curvature
directions where the curvature is anisotropic and smoothly interpolated where it is not.

Per face, the shape operator is fitted to the change of the face normals towards its
neighbours (as Rusinkiewicz 2004 does with vertex normals along edges), creases excepted; its principal direction at angle theta in the face's frame becomes the
4-RoSy value exp(4i theta) (strokes cross at right angles: the four directions theta + k pi/2
are one value), weighted by how anisotropic the curvature is. A weak guide, the mesh's up
axis (y) projected onto the face, decides where the curvature says nothing (spheres,
planes): meridians and parallels. The field is the smoothest one near these targets (in the
spirit of Knoppel et al. 2013): one sparse complex solve of (L + lambda M) z = lambda M q,
L the connection Laplacian over the faces' shared edges (the discrete Levi-Civita
transport: an angle measured from a shared edge is the same on both faces), M the face
areas. Faces with no area, edges shared by other than two faces, and creases (sharper than
CREASE_DEGREES) take no part: a
non-manifold or broken mesh still gets a field wherever it has faces with area.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import scipy.sparse as sp

SMOOTHING = 0.04  # smoothing length, a fraction of the largest bounding-box extent
ANISOTROPY_HALF = 4.0  # |k1 - k2| * extent at which the curvature target has half its full weight
GUIDE = 0.05  # weight of the up-axis guide, against 1 for fully anisotropic curvature
UP = np.array([0.0, 1.0, 0.0])
CREASE_DEGREES = 40.0  # faces meeting at a sharper angle are on two sides of a crease
AREA_EPSILON = 1e-12  # faces whose area is below this fraction of extent^2 have no frame


@dataclass(frozen=True)
class Welded:
    """A triangle soup's faces over its distinct positions."""

    positions: np.ndarray  # (V, 3) float64
    faces: np.ndarray  # (F, 3) int64


def weld(soup: np.ndarray) -> Welded:
    """Faces over the distinct positions of a raster soup ((3F, >= 3) float32, positions first)."""
    positions = np.ascontiguousarray(soup[:, :3], dtype=np.float32)
    keys = positions.view(np.dtype((np.void, 12))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return Welded(positions[first].astype(np.float64), inverse.reshape(-1, 3).astype(np.int64))


@dataclass(frozen=True)
class FaceFrames:
    normal: np.ndarray  # (F, 3) unit (zero where the face has no area)
    e1: np.ndarray  # (F, 3) unit, along the first edge
    e2: np.ndarray  # (F, 3) normal x e1
    area: np.ndarray  # (F,)
    valid: np.ndarray  # (F,) bool: the face has an area and a frame


def face_frames(welded: Welded, extent: float) -> FaceFrames:
    p = welded.positions[welded.faces]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    edge = p[:, 1] - p[:, 0]
    edge_length = np.linalg.norm(edge, axis=1)
    valid = (double_area > 2 * AREA_EPSILON * extent * extent) & (edge_length > 0) & np.isfinite(double_area)
    safe = np.where(valid, double_area, 1.0)[:, None]
    normal = np.where(valid[:, None], cross / safe, 0.0)
    e1 = np.where(valid[:, None], edge / np.where(valid, edge_length, 1.0)[:, None], 0.0)
    return FaceFrames(normal, e1, np.cross(normal, e1), np.where(valid, double_area / 2, 0.0), valid)


def curvature_target(welded: Welded, frames: FaceFrames, extent: float, pairs: tuple) -> np.ndarray:
    """(F,) complex: exp(4i theta) of the first principal direction, times the anisotropy weight.

    The shape operator S of face f is fitted, in f's frame, to its smooth neighbours g (across
    edges that are no crease): S (c_g - c_f) = n_g - n_f, centroids c and face normals n, three
    unknowns (a, b, c) of S = [[a, b], [b, c]] from up to six equations. From face normals, not
    the file's vertex normals: those are averaged across sharp creases (a CAD part's), where
    they would invent a strong curvature along every crease."""
    f, g = pairs
    count = len(welded.faces)
    centroid = welded.positions[welded.faces].mean(axis=1)
    rows = np.zeros((count, 3, 3))
    rhs = np.zeros((count, 3))
    for a_side, b_side in ((f, g), (g, f)):
        dx = centroid[b_side] - centroid[a_side]
        dn = frames.normal[b_side] - frames.normal[a_side]
        ex, ey = np.einsum("ec,ec->e", dx, frames.e1[a_side]), np.einsum("ec,ec->e", dx, frames.e2[a_side])
        nx, ny = np.einsum("ec,ec->e", dn, frames.e1[a_side]), np.einsum("ec,ec->e", dn, frames.e2[a_side])
        zero = np.zeros_like(ex)
        for row, value in ((np.stack([ex, ey, zero], -1), nx), (np.stack([zero, ex, ey], -1), ny)):
            np.add.at(rows, a_side, row[:, :, None] * row[:, None, :])
            np.add.at(rhs, a_side, row * value[:, None])
    scale = np.einsum("fii->f", rows)[:, None, None] + 1e-30
    abc = np.linalg.solve(rows + 1e-9 * scale * np.eye(3), rhs[..., None])[..., 0]
    a, b, c = abc[:, 0], abc[:, 1], abc[:, 2]
    w = (a - c) + 2j * b  # angle 2 theta, magnitude |k1 - k2|
    size = np.abs(w)
    anisotropy = size * extent
    weight = anisotropy / (anisotropy + ANISOTROPY_HALF)
    neighbours = np.bincount(f, minlength=count) + np.bincount(g, minlength=count)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit4 = np.where(size > 0, (w / np.where(size > 0, size, 1.0)) ** 2, 0.0)
    target = unit4 * weight
    return np.where(frames.valid & (neighbours >= 2) & np.isfinite(target), target, 0.0)


def guide_target(frames: FaceFrames) -> np.ndarray:
    """(F,) complex: the up axis projected onto each face, as a 4-RoSy value (its length: how
    far the face is from facing up)."""
    t = frames.e1 @ UP + 1j * (frames.e2 @ UP)
    size = np.abs(t)
    return np.where(size > 1e-12, t**4 / np.maximum(size, 1e-12) ** 3, 0.0)


def dual_edges(faces: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(f, g, shared edge's first vertex, second vertex) for every edge shared by exactly two
    valid faces, as arrays (f, g) and the edge's vertices (2, E)."""
    corner_faces = np.repeat(np.arange(len(faces)), 3)
    a = faces.ravel()
    b = np.roll(faces, -1, axis=1).ravel()
    keep = valid[corner_faces]
    a, b, corner_faces = a[keep], b[keep], corner_faces[keep]
    low, high = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((high, low))
    low, high, corner_faces, a, b = low[order], high[order], corner_faces[order], a[order], b[order]
    same = (low[1:] == low[:-1]) & (high[1:] == high[:-1])
    start = np.ones(len(low) + 1, bool)
    start[1:-1] = ~same
    group = np.cumsum(start[:-1]) - 1
    count = np.bincount(group)
    pair = np.nonzero(same & (count[group[:-1]] == 2))[0]  # the first of the two rows of a pair
    f, g = corner_faces[pair], corner_faces[pair + 1]
    distinct = f != g
    pair = pair[distinct]
    return corner_faces[pair], corner_faces[pair + 1], np.stack([a[pair], b[pair]])


def smooth_pairs(welded: Welded, frames: FaceFrames) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dual_edges without the creases (faces meeting at more than CREASE_DEGREES): the field
    is neither fitted nor smoothed across them, so each side of a sharp edge (a CAD part's
    planes) keeps its own."""
    f, g, edge = dual_edges(welded.faces, frames.valid)
    smooth = np.einsum("ec,ec->e", frames.normal[f], frames.normal[g]) > np.cos(np.radians(CREASE_DEGREES))
    return f[smooth], g[smooth], edge[:, smooth]


def smoothest_field(welded: Welded, frames: FaceFrames, target: np.ndarray, extent: float, pairs: tuple) -> np.ndarray:
    """(F,) complex 4-RoSy values minimizing the connection Dirichlet energy (over `pairs`)
    plus lambda times the area-weighted distance to `target`."""
    import scipy.sparse as sp  # scipy where it is used: importing vkhatch stays light

    f, g, edge = pairs
    p = welded.positions
    vector = p[edge[1]] - p[edge[0]]
    angle_f = np.arctan2(np.einsum("ec,ec->e", vector, frames.e2[f]), np.einsum("ec,ec->e", vector, frames.e1[f]))
    angle_g = np.arctan2(np.einsum("ec,ec->e", vector, frames.e2[g]), np.einsum("ec,ec->e", vector, frames.e1[g]))
    transport = np.exp(4j * (angle_g - angle_f))  # z_g ~ transport * z_f
    centroid = p[welded.faces].mean(axis=1)
    distance = np.linalg.norm(centroid[f] - centroid[g], axis=1)
    length = np.linalg.norm(vector, axis=1)
    weight = length / np.maximum(distance, 1e-12 * extent)
    count = len(welded.faces)
    lam = 1.0 / (SMOOTHING * extent) ** 2
    mass = np.where(frames.valid, frames.area, 0.0)
    diagonal = np.bincount(f, weight, count) + np.bincount(g, weight, count) + lam * mass
    diagonal = np.where(frames.valid, diagonal, 1.0)  # invalid faces: z = 0, alone
    rows = np.concatenate([np.arange(count), g, f])
    cols = np.concatenate([np.arange(count), f, g])
    values = np.concatenate([diagonal, -weight * transport, -weight * np.conj(transport)])
    matrix = sp.csr_matrix((values.astype(np.complex128), (rows, cols)), shape=(count, count))
    rhs = np.where(frames.valid, lam * mass * target, 0.0).astype(np.complex128)
    return hermitian_solve(matrix, rhs)


CG_TOLERANCE = 2e-3  # on a 100k-face torus the field is then within 0.01 degrees of 1e-4's, in 2/3 the time
CG_ITERATIONS = 3000


def hermitian_solve(matrix: sp.spmatrix, rhs: np.ndarray) -> np.ndarray:
    """Conjugate gradients with a diagonal preconditioner: the system is Hermitian positive
    definite and well conditioned by its mass term (a direct factorization of the face graph
    fills in: 10 s for the bunny's 70k faces, against about 1 s for these iterations)."""
    import scipy.sparse.linalg as spla

    inverse = 1.0 / matrix.diagonal()
    preconditioner = spla.LinearOperator(matrix.shape, matvec=lambda x: inverse * x, dtype=matrix.dtype)
    solution, _ = spla.cg(matrix, rhs, M=preconditioner, rtol=CG_TOLERANCE, maxiter=CG_ITERATIONS)
    return solution


@dataclass(frozen=True)
class DirectionField:
    direction: np.ndarray  # (F, 3) unit tangent: one of the four directions of each face (0 where none)
    # (F,) about 0 to 1: |z|, how strongly and coherently the curvature around the face asks
    # for the direction (noise of a scan, whose directions cancel in the smoothing, counts little)
    anisotropy: np.ndarray
    valid: np.ndarray  # (F,) bool


def direction_field(welded: Welded, extent: float) -> DirectionField:
    frames = face_frames(welded, extent)
    pairs = smooth_pairs(welded, frames)
    curvature = curvature_target(welded, frames, extent, pairs[:2])
    z = smoothest_field(welded, frames, curvature + GUIDE * guide_target(frames), extent, pairs)
    theta = np.angle(z) / 4.0
    direction = np.cos(theta)[:, None] * frames.e1 + np.sin(theta)[:, None] * frames.e2
    valid = frames.valid & (np.abs(z) > 0) & np.isfinite(z)
    direction = np.where(valid[:, None], direction, 0.0)
    return DirectionField(direction, np.where(valid, np.abs(z), 0.0), valid)
