"""The depth channel's reversed-Z terms: what turns the stored D32 value of the G-buffer's
depth attachment back into linear view depth (vkhatch/reference/packing.py: pack_depth,
unpack_depth; glsl/include/depth.glsl).

A surface at linear view depth D is stored as d = (1/D - 1/far) / (1/near - 1/far): 1 at the
near plane, 0 at the far one. The passes get (P, Q) = (1/near - 1/far, 1/far), float32s for
any near and far a camera may have (vkhatch.model.camera.NEAR_FAR_RANGE), and read
D = 1 / max(P d + Q, 0), with d == 0 read as 0 (the background).
"""

from __future__ import annotations

import numpy as np

DEFAULT_PLANES = (0.1, 100.0)  # vkhatch.model.camera.Camera's default near and far


def depth_terms(near: float, far: float) -> tuple[float, float]:
    """(P, Q) of a camera's near and far planes, as the passes get them (float32 values)."""
    return float(np.float32(1.0 / near - 1.0 / far)), float(np.float32(1.0 / far))


DEFAULT_DEPTH_TERMS = depth_terms(*DEFAULT_PLANES)  # a G-buffer's until a camera gives its own
