"""Twin of glsl/resolve.comp: the box filter that resolves a supersampled picture."""

from __future__ import annotations

import numpy as np


def box_resolve(picture: np.ndarray, factor: int) -> np.ndarray:
    """The mean of every factor x factor block of an (H*k, W*k, C) picture, float64 in
    [0, 1] (uint8 pictures are read as x / 255): (H, W, C)."""
    image = np.asarray(picture, dtype=np.float64)
    if picture.dtype == np.uint8:
        image = image / 255.0
    height, width = image.shape[0] // factor, image.shape[1] // factor
    blocks = image[: height * factor, : width * factor].reshape(height, factor, width, factor, -1)
    return blocks.mean(axis=(1, 3))
