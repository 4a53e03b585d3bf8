"""Twin of glsl/include/lighting.glsl."""

from __future__ import annotations

import numpy as np


def lambert_intensity(normals: np.ndarray, ambient: float, lights: np.ndarray) -> np.ndarray:
    """ambient + sum_i w_i * max(n . l_i, 0), clamped to [0, 1].

    normals: (..., 3) view-space unit normals; lights: (L, 4) view-space directions and intensities.
    """
    n = np.asarray(normals, dtype=np.float64)
    intensity = np.full(n.shape[:-1], float(ambient))
    for light in np.asarray(lights, dtype=np.float64).reshape(-1, 4):
        intensity += light[3] * np.maximum(n @ light[:3], 0.0)
    return np.clip(intensity, 0.0, 1.0)
