"""Twin of glsl/include/surface_uv.glsl: the parametrizations a hatching pass draws with at
each covered pixel (the style's `uv`: mesh or field UVs, box projection, triplanar blend)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vkhatch.model.effects import TRIPLANAR_CUTOFF

# Projection along axis a keeps the two other coordinates, in axis order.
KEPT = ((1, 2), (0, 2), (0, 1))
TRIPLANAR_POWER = 4  # weights n_a^4 / sum_b n_b^4 (surface_uv.glsl: n2 * n2)


@dataclass
class Layer:
    """One parametrization of the covered pixels."""

    uv: np.ndarray  # (N, 2) reduced to one repeat
    rate: np.ndarray  # (N, 2): screen-space rate of v (unswapped applications) and of u (swapped)
    weight: np.ndarray  # (N,)
    # (N, 4) the scaled dUV/dx, dUV/dy of the mesh's UVs (uv = "mesh" only: the aniso filter
    # and the smooth step read them); None for the projections.
    deriv: np.ndarray | None = None


def reduced_uv(uv: np.ndarray, scale: float) -> np.ndarray:
    """fract(uv * scale) as the shaders compute it: the product in float32 (as the GPU
    rounds it), then reduced to one repeat (exactly)."""
    product = (np.asarray(uv, np.float32) * np.float32(scale)).astype(np.float64)
    return product - np.floor(product)


def squared_normal(position: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """(N, 3) squared object-space normal from the channels' w (its x and y), n_z^2 = 1 - the rest."""
    nx, ny = position[:, 3].astype(np.float64), rate[:, 3].astype(np.float64)
    n2 = np.stack([nx * nx, ny * ny, np.zeros_like(nx)], axis=1)
    z2 = 1.0 - n2[:, 0] - n2[:, 1]
    n2[:, 2] = np.where(z2 > 0.0, z2, 0.0)  # as the shader: NaN gives 0
    return n2


def dominant_axis(n2: np.ndarray) -> np.ndarray:
    """The axis of the largest squared component, ties to the first (the shader's comparisons)."""
    x_first = (n2[:, 0] >= n2[:, 1]) & (n2[:, 0] >= n2[:, 2])
    return np.where(x_first, 0, np.where(n2[:, 1] >= n2[:, 2], 1, 2))


def triplanar_weights(n2: np.ndarray, cutoff: float | None = None) -> np.ndarray:
    """(N, 3) blend weights n_a^4 / sum_b n_b^4 from squared normals; all on z where the sum
    is 0. A weight below `cutoff` (None: the shaders', TRIPLANAR_CUTOFF) of the sum is 0, the
    others renormalized."""
    cutoff = TRIPLANAR_CUTOFF if cutoff is None else cutoff
    w = n2 * n2
    total = w.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore"):
        w = np.where(w < cutoff * total, 0.0, w)
    total = w.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0.0, w / total, np.array([0.0, 0.0, 1.0]))


def _projection(p: np.ndarray, r: np.ndarray, axis: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    kept = np.asarray(KEPT)[axis]  # (N, 2)
    uv = np.take_along_axis(p, kept, axis=1)
    rate = np.take_along_axis(r, kept, axis=1)[:, ::-1]  # across an unswapped stroke: the second
    return reduced_uv(uv, scale), rate * scale


def surface_layers(gbuffer: dict[str, np.ndarray], covered: np.ndarray, mode: str, scale: float) -> list[Layer]:
    """The style's parametrizations at the covered pixels (row-major order)."""
    if mode in ("mesh", "field"):  # field UVs are rasterized as the mesh's (vkhatch/geometry/field_uv.py)
        d = gbuffer["uv_deriv"][covered].astype(np.float64) * scale
        with np.errstate(over="ignore", invalid="ignore"):
            # GLSL length(): NaN if either part is NaN (np.hypot would give inf for NaN and inf).
            rate = np.stack([np.sqrt(d[:, 1] ** 2 + d[:, 3] ** 2), np.sqrt(d[:, 0] ** 2 + d[:, 2] ** 2)], axis=1)
        uv = reduced_uv(gbuffer["uv"][covered, :2], scale)
        return [Layer(uv, rate, np.ones(len(uv)), d)]
    position = gbuffer["object_position"][covered].astype(np.float64)
    rates = gbuffer["object_rate"][covered].astype(np.float64)
    p, r = position[:, :3], rates[:, :3]
    n2 = squared_normal(position, rates)
    if mode == "box":
        uv, rate = _projection(p, r, dominant_axis(n2), scale)
        return [Layer(uv, rate, np.ones(len(uv)))]
    weights = triplanar_weights(n2)
    layers = []
    for axis in range(3):
        uv, rate = _projection(p, r, np.full(len(p), axis), scale)
        layers.append(Layer(uv, rate, weights[:, axis]))
    return layers
