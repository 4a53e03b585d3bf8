"""Twin of the shadow maps and glsl/include/shadows.glsl: whether a light reaches a point,
by casting a ray from it toward the light against the scene's own triangles in float64
(Moller-Trumbore, in NumPy), with no map, no bias and no filter: the exact answer the
shadow maps approximate (tests/test_shadows.py holds the GPU to it)."""

from __future__ import annotations

import numpy as np

from vkhatch.model.light import Light
from vkhatch.model.scene import Scene


def scene_triangles(scene: Scene) -> np.ndarray:
    """(T, 3, 3) float64: every object's triangles in world space (billboards excluded: they
    turn with the camera and cut their quad out by a drawing)."""
    parts = []
    for obj in scene.objects:
        if obj.billboard is not None:
            continue
        corners = obj.mesh.world_positions @ obj.transform[:3, :3].T + obj.transform[:3, 3]
        parts.append(corners.reshape(-1, 3, 3))
    return np.concatenate(parts) if parts else np.zeros((0, 3, 3))


def ray_hits(origins: np.ndarray, directions: np.ndarray, t_max: np.ndarray, triangles: np.ndarray,
             chunk: int = 4096) -> np.ndarray:  # fmt: skip
    """(N,) bool: whether the ray origin + t direction, 0 < t < t_max, meets any triangle."""
    hit = np.zeros(len(origins), bool)
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    e1, e2 = b - a, c - a
    for start in range(0, len(origins), chunk):
        o = origins[start : start + chunk, None, :]
        d = directions[start : start + chunk, None, :]
        p = np.cross(d, e2[None])
        det = np.sum(e1[None] * p, axis=2)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o - a[None]
            u = np.sum(s * p, axis=2) * inv
            q = np.cross(s, e1[None])
            v = np.sum(d * q, axis=2) * inv
            t = np.sum(e2[None] * q, axis=2) * inv
            ok = (np.abs(det) > 1e-300) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
            ok &= t < t_max[start : start + chunk, None]
        hit[start : start + chunk] = ok.any(axis=1)
    return hit


def visibility(points: np.ndarray, light: Light, triangles: np.ndarray, offset: float) -> np.ndarray:
    """(N,) float64, 1 where the light reaches each world point (N, 3), else 0. The ray starts
    `offset` toward the light (off the point's own surface)."""
    points = np.asarray(points, dtype=np.float64)
    if light.is_point:
        to_light = np.asarray(light.position) - points
        distance = np.linalg.norm(to_light, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            directions = to_light / distance[:, None]
        t_max = distance - offset
    else:
        directions = np.broadcast_to(np.asarray(light.direction, dtype=np.float64), points.shape)
        t_max = np.full(len(points), np.inf)
    origins = points + offset * directions
    lit = ~ray_hits(origins, np.ascontiguousarray(directions), t_max, triangles)
    return np.where(np.isfinite(origins).all(axis=1), lit, True).astype(np.float64)
