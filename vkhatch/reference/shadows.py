"""Twin of the shadow maps and glsl/include/shadows.glsl: whether a light reaches a point,
by casting a ray from it toward the light against the scene's own triangles in float64
(Moller-Trumbore, in NumPy), with no map, no bias and no filter: the exact answer the
shadow maps approximate (tests/test_shadows.py holds the GPU to it)."""

from __future__ import annotations

import numpy as np

from vkhatch.model.light import Light, Lighting
from vkhatch.model.scene import Scene
from vkhatch.reference.lighting import covered_surface, light_surface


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


def _cross(a, b) -> tuple:
    """a x b for vectors given as three components (arrays or numbers), as np.cross computes it."""
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _dot(a, b):
    """a . b for vectors given as three components, summed in np.sum's order."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def ray_hits(origins: np.ndarray, directions: np.ndarray, t_max: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(N,) bool: whether the ray origin + t direction, 0 < t < t_max, meets any triangle.
    One triangle at a time against every ray, each ray's components as rows of N."""
    hit = np.zeros(len(origins), bool)
    o = np.ascontiguousarray(np.asarray(origins, np.float64).T)
    d = np.ascontiguousarray(np.asarray(directions, np.float64).T)
    for a, b, c in triangles:
        e1, e2 = b - a, c - a
        p = _cross(d, e2)
        det = _dot(e1, p)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o - a[:, None]
            u = _dot(s, p) * inv
            q = _cross(s, e1)
            v = _dot(d, q) * inv
            t = _dot(e2, q) * inv
            hit |= (np.abs(det) > 1e-300) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < t_max)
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


def shadowed_light(scene: Scene, gbuffer: dict, lighting: Lighting, view: np.ndarray, ambient: float, lights=None):
    """The lighting twin's intensity of a G-buffer (camera `view`: world -> view) with the
    ray-cast visibility of every casting light of `lights` (default: the scene's): (intensity
    (H, W), the pixels that lose more than 0.01 of it to a shadow (H, W), covered (H, W), and
    the world positions and normals (N, 3) of the covered pixels)."""
    normal, covered, view_points = covered_surface(gbuffer, lighting.view_tan)
    height, width = covered.shape
    to_world = np.linalg.inv(view)
    world = view_points @ to_world[:3, :3].T + to_world[:3, 3]
    triangles = scene_triangles(scene)
    offset = 1e-4 * float(np.linalg.norm(scene.bounds[1] - scene.bounds[0]))
    lights = scene.lights if lights is None else lights
    vis = np.array([visibility(world, light, triangles, offset) if light.shadows else np.ones(len(world))
                    for light in lights])  # fmt: skip
    intensity, _ = light_surface(normal[covered, :3], view_points, ambient, lighting, vis)
    unshadowed, _ = light_surface(normal[covered, :3], view_points, ambient, lighting)
    out = np.full((height, width), np.nan)
    out[covered] = intensity
    shadowed = np.zeros((height, width), bool)
    shadowed[covered] = unshadowed - intensity > 0.01
    return out, shadowed, covered, world, normal[covered, :3] @ to_world[:3, :3].T
