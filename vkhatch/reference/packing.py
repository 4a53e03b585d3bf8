"""Twin of the G-buffer's packed normal (glsl/include/octahedral.glsl), in float64.

The normal channel holds a unit view-space normal in two signed 16-bit normalized values:
its octahedral coordinates (Cigolle et al. 2014, "A survey of efficient representations for
independent unit vectors"), halved, so that every normal lies in |x|, |y| <= 1/2 and the
value (1, 1), which no normal has, marks the background (the raster pass clears to it).
A step of the 16-bit value is 2 / 32767 of the octahedral square: the decoded normal is within
`NORMAL_ERROR` radians of the one encoded (tests/test_gbuffer_formats.py measures it).
"""

from __future__ import annotations

import numpy as np

from vkhatch.model.depth import DEFAULT_DEPTH_TERMS

SNORM = 32767  # a signed 16-bit normalized value v reads as max(v / 32767, -1)
BACKGROUND = (SNORM, SNORM)  # the stored pair of a background pixel (reads as (1, 1))
COVERED_BELOW = 0.75  # a pixel is covered where x reads below this (normals: |x| <= 1/2)
NORMAL_ERROR = 1.5e-4  # radians: the largest angle between a normal and its packed value (measured 1.3e-4;
# the float16 xyz stored before the packing: up to about 3e-4)


def _sign(v: np.ndarray) -> np.ndarray:
    return np.where(v >= 0.0, 1.0, -1.0)


def octahedral(n: np.ndarray) -> np.ndarray:
    """(..., 3) unit vectors -> (..., 2) octahedral coordinates in [-1, 1]."""
    n = np.asarray(n, dtype=np.float64)
    p = n[..., :2] / np.sum(np.abs(n), axis=-1, keepdims=True)
    folded = (1.0 - np.abs(p[..., ::-1])) * _sign(p)
    return np.where(n[..., 2:3] < 0.0, folded, p)


def from_octahedral(p: np.ndarray) -> np.ndarray:
    """(..., 2) octahedral coordinates -> (..., 3) unit vectors."""
    p = np.asarray(p, dtype=np.float64)
    z = 1.0 - np.abs(p[..., 0]) - np.abs(p[..., 1])
    folded = (1.0 - np.abs(p[..., ::-1])) * _sign(p)
    xy = np.where(z[..., None] < 0.0, folded, p)
    n = np.concatenate([xy, z[..., None]], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def pack_normal(normal: np.ndarray) -> np.ndarray:
    """(H, W, 4) normals (xyz; w = coverage, > 0.5 on the mesh) -> (H, W, 2) int16 as stored.
    A covered pixel's xyz is normalized; a zero or non-finite one packs as (0, 0), facing
    the camera, as the raster pass's conversion of a NaN gives."""
    normal = np.asarray(normal, dtype=np.float64)
    xyz = normal[..., :3]
    length = np.linalg.norm(xyz, axis=-1, keepdims=True)
    usable = np.isfinite(length) & (length > 0.0)
    unit = np.where(usable, xyz / np.where(usable, length, 1.0), (0.0, 0.0, 1.0))
    packed = np.round(0.5 * octahedral(unit) * SNORM)
    covered = normal[..., 3:4] > 0.5
    return np.where(covered, packed, BACKGROUND).astype(np.int16)


def unpack_normal(packed: np.ndarray) -> np.ndarray:
    """(H, W, 2) int16 as stored -> (H, W, 4) float64: unit normal xyz, w = coverage (1 or 0;
    the background's xyz is 0), as glsl/include/octahedral.glsl's load_normal reads it."""
    e = np.maximum(np.asarray(packed, dtype=np.float64) / SNORM, -1.0)
    covered = e[..., 0] < COVERED_BELOW
    n = from_octahedral(2.0 * e)
    out = np.zeros(packed.shape[:-1] + (4,))
    out[covered, :3] = n[covered]
    out[covered, 3] = 1.0
    return out


def as_packed(arrays: dict[str, np.ndarray], terms: tuple[float, float] | None = None) -> dict[str, np.ndarray]:
    """G-buffer arrays as the G-buffer holds them once uploaded (what its download gives): the
    normal and the depth packed and decoded (the depth with `terms`, by default the default
    camera's), the other entries as they are. Twins fed these see the bits the
    GPU reads."""
    terms = DEFAULT_DEPTH_TERMS if terms is None else terms
    out = dict(arrays)
    if "normal" in out:
        out["normal"] = unpack_normal(pack_normal(out["normal"]))
    if "depth" in out:
        out["depth"] = unpack_depth(pack_depth(out["depth"], terms), terms)
    return out


# The depth channel (vkhatch/model/depth.py): linear depth packed as the G-buffer's reversed-Z
# D32 depth attachment holds it, and back. Stored G-buffers give linear depth; upload packs it:
# 0 stays 0 (the background), +inf and a negative depth (behind the camera) become -inf,
# which reads back as +inf; NaN stays NaN. A depth beyond the far plane packs below 0 and reads
# back (the raster never stores one: far clips). Interpolated by the raster in float32, the
# reconstruction is within DEPTH_ERROR (relative) of the interpolated linear depth
# (tests/test_gbuffer_formats.py measures it on the teapot).
DEPTH_ERROR = 5e-6  # measured 2026-12-23, lavapipe: at most 3.7e-6 (teapot_side), 99.9 % within 1.2e-6


def pack_depth(depth: np.ndarray, terms: tuple[float, float]) -> np.ndarray:
    """Linear view depth -> the stored float32 D32 value (see above)."""
    p, q = terms
    depth = np.asarray(depth, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = (1.0 / depth - q) / p
    d = np.where(depth == 0.0, 0.0, d)
    d = np.where((depth < 0.0) | (depth == np.inf), -np.inf, d)
    return d.astype(np.float32)


def unpack_depth(stored: np.ndarray, terms: tuple[float, float]) -> np.ndarray:
    """The stored D32 value -> linear view depth in float64, as glsl/include/depth.glsl reads it."""
    p, q = terms
    d = np.asarray(stored, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = 1.0 / np.maximum(p * d + q, 0.0)
    return np.where(d == 0.0, 0.0, depth)
