"""tools/triplanar_layers.py's counting on a made-up G-buffer: a tile facing along x draws one
projection, a tile facing along (1, 1, 1) three, and a row or tile draws what any of its
pixels needs."""

from __future__ import annotations

import sys

import numpy as np
from conftest import TESTS

sys.path.insert(0, str(TESTS.parent / "tools"))
import triplanar_layers  # noqa: E402


def gbuffer_of(normals: np.ndarray) -> dict[str, np.ndarray]:
    """The channels the tool reads, for (H, W, 3) unit object-space normals, all covered."""
    h, w = normals.shape[:2]
    position, rate = np.zeros((h, w, 4), np.float32), np.zeros((h, w, 4), np.float32)
    position[..., 3], rate[..., 3] = normals[..., 0], normals[..., 1]
    normal = np.zeros((h, w, 4), np.float32)
    normal[..., 3] = 1.0
    return {"normal": normal, "object_position": position, "object_rate": rate}


def test_the_tool_counts_the_projections_each_unit_draws():
    normals = np.zeros((8, 16, 3))
    normals[:, :8] = (1.0, 0.0, 0.0)  # one tile: x only
    normals[:, 8:] = 1.0 / np.sqrt(3.0)  # the other: all three equal
    normals[0, 0] = (0.6, 0.8, 0.0)  # one pixel of the first tile: x and y
    shares = triplanar_layers.projection_shares(gbuffer_of(normals), 1.0 / 512.0)
    pixel, row, tile = (shares[unit] for unit, _ in triplanar_layers.UNITS)
    assert np.allclose(pixel[0], [63 / 128, 1 / 128, 64 / 128]) and np.isclose(pixel[1], (63 + 2 + 192) / 128)
    assert np.allclose(row[0], [7 / 16, 1 / 16, 8 / 16])  # the pixel's row of 8 draws two
    assert np.allclose(tile[0], [0.0, 0.5, 0.5]) and np.isclose(tile[1], 2.5)  # and so does its tile
    # A cutoff above 0.6^4 / (0.6^4 + 0.8^4) = 0.24 leaves the pixel's x out: one projection again.
    sharper = triplanar_layers.projection_shares(gbuffer_of(normals), 0.3)
    assert np.allclose(sharper["pixel"][0], [64 / 128, 0.0, 64 / 128])
