"""What is drawn: the mesh (as the raster pass consumes it), the camera and the lights."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

# The raster pass's vertex, float32, in this order: (name, GLSL type, floats). The raster
# pipeline's attributes and glsl/generated/gbuffer_vertex.glsl (the vertex shader's inputs,
# in_<name> at location i) are both made from it.
VERTEX_ATTRIBUTES = (("position", "vec3", 3), ("normal", "vec3", 3), ("uv", "vec2", 2), ("color", "vec4", 4))
VERTEX_FLOATS = sum(floats for _, _, floats in VERTEX_ATTRIBUTES)
BOX_PROJECTION_REPEATS = 2.0


@dataclass(frozen=True, eq=False)
class MeshData:
    """A triangle soup ready for the vertex buffer: 3 rows per face of (position, normal, uv)."""

    vertices: np.ndarray  # (3 * faces, 12) float32
    bounds: np.ndarray  # (2, 3) float64: min and max corner
    has_uv: bool  # False: the UVs are the fallback box projection
    name: str = "mesh"
    texture: np.ndarray | None = None  # (H, W, 4) uint8 base-colour texture, sampled at the mesh UVs
    has_colors: bool = False  # vertex or face colours were given (else the colour column is white)
    # Watertight and consistently wound, every body turned outward: its back faces are
    # hidden from any camera outside it, so the raster pass culls them.
    closed: bool = False
    # Where the vertex positions are measured from (world = position + origin), in float64:
    # a mesh far from the world origin is re-centred before the float32 upload (the raster
    # pass puts the origin back into its model-view matrix, computed in float64).
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def face_count(self) -> int:
        return len(self.vertices) // 3

    @property
    def center(self) -> np.ndarray:
        return self.bounds.mean(axis=0)

    @property
    def world_positions(self) -> np.ndarray:
        """The vertex positions in world space, float64 (the soup stores them from `origin`)."""
        return self.vertices[:, :3].astype(np.float64) + self.origin

    @property
    def radius(self) -> float:
        """Radius of the sphere around the bounding box: what camera framing must fit."""
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]) / 2)

    @functools.cached_property
    def indexed(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices, indices): the soup with each distinct row once, what the raster pass
        uploads and draws indexed (`index_soup`); made on first use, kept with the mesh."""
        return index_soup(self.vertices)


def row_hash(words: np.ndarray) -> np.ndarray:
    """A 64-bit hash of each row of unsigned integers (FNV-style: the multiplication wraps)."""
    key = np.zeros(len(words), np.uint64)
    with np.errstate(over="ignore"):
        for column in words.T:
            key = (key ^ column.astype(np.uint64)) * np.uint64(0x100000001B3)
    return key


def index_soup(soup: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, indices): `vertices[indices]` is the soup bit for bit, each distinct row
    drawn once. The vertices come in the order of their first use, so the rasterizer's vertex
    cache finds a shared corner again while it is still there: on lavapipe a 1M-triangle
    sphere rasterizes in about 0.7x the soup's time this way, and in 1.6x with the vertices
    sorted by value instead (docs/benchmarks.md). Rows are grouped by a hash of their bits
    and then compared whole, so a hash collision costs a duplicate row, never a wrong one."""
    words = np.ascontiguousarray(soup, dtype=np.float32).view(np.uint32)
    if words.shape[1] % 2 == 0:
        words = words.view(np.uint64)  # half as many columns to hash and compare
    key = row_hash(words)
    order = np.argsort(key, kind="stable")  # equal rows next to each other, first use first
    ordered, keys = words[order], key[order]
    starts = np.ones(len(order), bool)
    starts[1:] = (keys[1:] != keys[:-1]) | np.any(ordered[1:] != ordered[:-1], axis=1)
    first_use = order[starts]  # per distinct row: the soup row that first uses it
    rank = np.empty(len(first_use), np.int64)
    rank[np.argsort(first_use)] = np.arange(len(first_use))  # first-use order
    indices = np.empty(len(order), np.uint32)
    indices[order] = rank[np.cumsum(starts) - 1]
    vertices = np.empty((len(first_use), soup.shape[1]), np.float32)
    vertices[rank] = soup[first_use]
    return vertices, indices


def box_frame(bounds: np.ndarray) -> tuple[np.ndarray, float]:
    """(corner, scale): box units are (position - corner) * scale, the largest bounding-box
    extent spanning BOX_PROJECTION_REPEATS of them (the box projection's and triplanar's)."""
    extent = float(np.max(bounds[1] - bounds[0])) or 1.0
    return np.asarray(bounds[0], dtype=np.float64), BOX_PROJECTION_REPEATS / extent


def box_projection_uv(corners: np.ndarray, face_normals: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Fallback UVs for meshes without them: each face is projected along the axis its
    normal is closest to, in units of the largest bounding-box extent.

    The largest extent spans BOX_PROJECTION_REPEATS units: on the teapot that is about
    the density its own UVs have (vkhatch.data.teapot.UV_UNIT_LENGTH). Every face gets a planar, distortion-free parametrisation (so hatching strokes keep
    their width); faces projected along different axes meet at visible seams.
    corners: (F, 3, 3) positions; face_normals: (F, 3). Returns (F, 3, 2).
    """
    corner, scale = box_frame(bounds)
    local = (corners - corner) * scale
    axis = np.argmax(np.abs(face_normals), axis=1)
    keep = np.array([[1, 2], [0, 2], [0, 1]])[axis]  # drop the dominant axis
    return np.take_along_axis(local, keep[:, None, :], axis=2)


# Re-centring (float64, before the float32 upload): float32 keeps about 7 digits, so a mesh
# far from the world origin, or UVs far from 0, lose their detail on the GPU. Meshes whose
# centre lies farther than RECENTRE_RADII radii from the origin are re-centred on it;
# UVs whose median is at least UV_RECENTRE_AT are shifted by a whole number (which keeps the
# stroke pattern wherever the stroke texture repeats a whole number of times per UV unit).
RECENTRE_RADII = 1.0
UV_RECENTRE_AT = 64.0


def recentring_origin(bounds: np.ndarray) -> np.ndarray:
    center = bounds.mean(axis=0)
    radius = float(np.linalg.norm(bounds[1] - bounds[0]) / 2)
    return center if np.linalg.norm(center) > RECENTRE_RADII * max(radius, 1e-30) else np.zeros(3)


def uv_shift(corner_uv: np.ndarray) -> np.ndarray:
    """A whole-number shift bringing the UVs' median near 0, or 0 where they are near already."""
    median = np.median(corner_uv.reshape(-1, 2), axis=0)
    return np.where(np.abs(median) >= UV_RECENTRE_AT, np.floor(median), 0.0)


def _bodies(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """The connected body of each face, labelled by one of its vertices: hook and compress
    in numpy (trimesh's own needs scipy or networkx). About 0.1 s for 300k faces."""
    labels = np.arange(vertex_count)
    a, b = faces.ravel(), np.roll(faces, -1, axis=1).ravel()  # the three edges of every face
    while True:
        roots_a, roots_b = labels[a], labels[b]
        joined = labels.copy()
        np.minimum.at(joined, roots_a, roots_b)  # hook each root onto the lower root across an edge
        np.minimum.at(joined, roots_b, roots_a)
        while not np.array_equal(joined[joined], joined):
            joined = joined[joined]  # compress: every vertex points at its root
        if np.array_equal(joined, labels):
            return labels[faces[:, 0]]
        labels = joined
