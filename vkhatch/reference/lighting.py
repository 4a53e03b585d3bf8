"""Twin of glsl/include/lighting.glsl: Blinn-Phong with directional and point lights."""

from __future__ import annotations

import numpy as np

from vkhatch.model.effects import NO_SURFACE
from vkhatch.model.light import Lighting


def view_position(pixels: np.ndarray, size: tuple[int, int], depth: np.ndarray, view_tan) -> np.ndarray:
    """View-space positions (N, 3) of pixels (N, 2) as (x, y) with linear depths (N,)."""
    ndc = (pixels + 0.5) / np.asarray(size, dtype=np.float64) * 2.0 - 1.0
    with np.errstate(invalid="ignore"):  # depth inf at the image centre: 0 * inf is NaN, as in GLSL
        return np.stack([ndc[:, 0] * view_tan[0] * depth, -ndc[:, 1] * view_tan[1] * depth, -depth], axis=1)


def light_surface(normals: np.ndarray, positions: np.ndarray, ambient: float, lighting: Lighting, visibility=None):
    """(intensity, highlight) per point, each clamped to [0, 1]: what the dark and the
    light strokes are thresholded against. normals, positions: (N, 3) view space;
    `visibility` (L, N): how much of each light reaches each point (cast shadows, e.g.
    vkhatch/reference/shadows.py); None: all of it."""
    intensity, highlight = unclamped_light_surface(normals, positions, ambient, lighting, visibility)
    return np.clip(intensity, 0.0, 1.0), np.clip(highlight, 0.0, 1.0)


def unclamped_light_surface(normals: np.ndarray, positions: np.ndarray, ambient: float, lighting: Lighting,
                            visibility=None):  # fmt: skip
    """(intensity, highlight) before clamping: how far a comparison is from flipping is
    measured on these (an intensity clamped to 1 against an interval end of 1 is no tie)."""
    n = np.asarray(normals, dtype=np.float64)
    p = np.asarray(positions, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):  # degenerate rows only matter where masked out
        return _light_surface(n, p, ambient, lighting, visibility)


def _light_surface(n: np.ndarray, p: np.ndarray, ambient: float, lighting: Lighting, visibility=None):
    to_eye = -p / np.linalg.norm(p, axis=1, keepdims=True)
    diffuse = np.zeros(len(n))
    specular = np.zeros(len(n))
    strength_spec, shininess = lighting.material.specular, lighting.material.shininess
    for i, light in enumerate(lighting.lights):
        strength = np.full(len(n), light[3])
        if visibility is not None:
            strength = strength * visibility[i]
        if light[4] > 0.5:  # point light
            to_light = light[:3] - p
            d2 = np.sum(to_light * to_light, axis=1)
            to_light_unit = to_light / np.sqrt(d2)[:, None]
            strength = strength / (1.0 + d2 * light[5])
        else:
            to_light_unit = np.broadcast_to(light[:3], n.shape)
        n_dot_l = np.sum(n * to_light_unit, axis=1)
        lit = n_dot_l > 0
        term = strength * n_dot_l
        diffuse += np.where(lit & (term > 0), term, 0.0)  # as the shader: a NaN term adds nothing
        if strength_spec > 0:
            h = to_light_unit + to_eye
            h = h / np.linalg.norm(h, axis=1, keepdims=True)
            n_dot_h = np.sum(n * h, axis=1)
            spec = strength * np.where(n_dot_h > 0.0, n_dot_h, 0.0) ** shininess
            specular += np.where(lit & (n_dot_h > 0.0) & (spec > 0.0), spec, 0.0)  # NaN n.h or term: nothing
    return ambient + diffuse, strength_spec * specular


def covered_surface(gbuffer: dict[str, np.ndarray], view_tan) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(normal (H, W, 4) float64, covered (H, W), view-space positions (N, 3) of the covered
    pixels, in row-major order) of a G-buffer."""
    normal = gbuffer["normal"].astype(np.float64)
    height, width = normal.shape[:2]
    covered = normal[..., 3] > 0.5
    rows, cols = np.nonzero(covered)
    depth = gbuffer["depth"][..., 0].astype(np.float64)[covered]
    pixels = np.stack([cols, rows], axis=1).astype(np.float64)
    return normal, covered, view_position(pixels, (width, height), depth, view_tan)


def light_image(gbuffer: dict[str, np.ndarray], ambient: float, lighting: Lighting) -> np.ndarray:
    """Twin of glsl/lighting.comp: (H, W, 2) intensity and highlight, NO_SURFACE off the mesh."""
    normal, covered, positions = covered_surface(gbuffer, lighting.view_tan)
    height, width = covered.shape
    out = np.full((height, width, 2), NO_SURFACE)
    out[covered] = np.stack(light_surface(normal[covered, :3], positions, ambient, lighting), axis=1)
    return out
