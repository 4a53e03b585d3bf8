"""A (p, q) torus knot as a tube, with someone else's kind of UVs: u runs once along the
whole knot (0 to 1), v once around the tube. Strokes along u are therefore stretched about
20:1 against strokes along v: a mesh the embedded teapot's uniform UVs never show."""

from __future__ import annotations

import numpy as np

from vkhatch.lazy import lazy_module

trimesh = lazy_module("trimesh")


def _frames(curve: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normals and binormals along a closed curve by parallel transport (no Frenet flips)."""
    tangent = np.roll(curve, -1, axis=0) - np.roll(curve, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.zeros_like(curve)
    start = np.cross(tangent[0], [0.0, 0.0, 1.0])
    normal[0] = start / np.linalg.norm(start)
    for i in range(1, len(curve)):
        n = normal[i - 1] - tangent[i] * np.dot(normal[i - 1], tangent[i])
        normal[i] = n / np.linalg.norm(n)
    return normal, np.cross(tangent, normal), tangent


def torus_knot(p: int = 2, q: int = 3, segments: int = 600, sides: int = 32, tube: float = 0.35) -> trimesh.Trimesh:
    """The knot's tube: (segments + 1) x (sides + 1) vertices (seams duplicated for the UVs)."""
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    radius = 2.0 + np.cos(q * t)
    curve = np.stack([radius * np.cos(p * t), radius * np.sin(p * t), -np.sin(q * t)], axis=1)
    normal, binormal, tangent = _frames(curve)
    # Close the transported frame: carried once around, it comes back turned by `twist`;
    # undo that turn gradually along the knot, so the last ring meets the first exactly.
    end = normal[-1] - tangent[0] * np.dot(normal[-1], tangent[0])
    twist = np.arctan2(np.dot(end, binormal[0]), np.dot(end, normal[0]))
    rings = np.arange(segments + 1) % segments
    correction = -twist * np.arange(segments + 1) / segments
    correction[-1] = 0.0  # ring `segments` is ring 0 again, in frame 0
    angle = np.linspace(0.0, 2.0 * np.pi, sides + 1)[None, :] + correction[:, None]
    offset = np.cos(angle)[..., None] * normal[rings][:, None] + np.sin(angle)[..., None] * binormal[rings][:, None]
    vertices = (curve[rings][:, None] + tube * offset).reshape(-1, 3)
    u = np.repeat(np.arange(segments + 1) / segments, sides + 1)
    v = np.tile(np.arange(sides + 1) / sides, segments + 1)
    i, j = np.meshgrid(np.arange(segments), np.arange(sides), indexing="ij")
    a = (i * (sides + 1) + j).ravel()
    b, c, d = a + sides + 1, a + 1, a + sides + 2
    faces = np.concatenate([np.stack([a, b, d], axis=1), np.stack([a, d, c], axis=1)])
    visual = trimesh.visual.TextureVisuals(uv=np.stack([u, v], axis=1))
    # The tube's own normals (the offsets), so the duplicated seam vertices agree exactly.
    normals = offset.reshape(-1, 3)
    return trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals, visual=visual, process=False)
