"""Twins of the tile passes: classification (glsl/classify.comp), paper (a clear)
and the pass-through floor (glsl/floor.comp)."""

from __future__ import annotations

import numpy as np

from vkhatch.model.effects import WORKGROUP


def tile_grid(width: int, height: int, tile: int = WORKGROUP) -> tuple[int, int]:
    return -(-width // tile), -(-height // tile)


def classify_tiles(normal: np.ndarray, tile: int = WORKGROUP) -> tuple[set[tuple[int, int]], set[tuple[int, int]]]:
    """(covered, background): the (x, y) tiles with and without a pixel whose normal.w > 0.5."""
    height, width = normal.shape[:2]
    columns, rows = tile_grid(width, height, tile)
    padded = np.zeros((rows * tile, columns * tile), bool)
    padded[:height, :width] = normal[..., 3] > 0.5
    any_covered = padded.reshape(rows, tile, columns, tile).any(axis=(1, 3))
    covered = {(int(x), int(y)) for y, x in zip(*np.nonzero(any_covered), strict=True)}
    everything = {(x, y) for y in range(rows) for x in range(columns)}
    return covered, everything - covered


def tile_mask(tiles: set[tuple[int, int]], width: int, height: int, tile: int = WORKGROUP) -> np.ndarray:
    """(H, W) bool: the pixels of the given tiles."""
    columns, rows = tile_grid(width, height, tile)
    grid = np.zeros((rows, columns), bool)
    for x, y in tiles:
        grid[y, x] = True
    return np.kron(grid, np.ones((tile, tile), bool))[:height, :width]


def paper_image(width: int, height: int, paper) -> np.ndarray:
    """The picture after the paper pass: the paper colour everywhere (float64 RGB)."""
    return np.broadcast_to(np.asarray(paper, dtype=np.float64), (height, width, 3)).copy()


def classify_group_tiles(
    normal: np.ndarray, object_id: np.ndarray, object_groups: dict[int, int], tile: int = WORKGROUP
) -> dict[int, set[tuple[int, int]]]:
    """Group -> the (x, y) tiles holding a covered pixel of an object in that group (object
    ids as the G-buffer stores them: index + 1; a tile is in every group's list it has a pixel of)."""
    height, width = normal.shape[:2]
    columns, rows = tile_grid(width, height, tile)
    ids = np.rint(object_id[..., 0]).astype(np.int64)
    covered = normal[..., 3] > 0.5
    out: dict[int, set[tuple[int, int]]] = {}
    for group in sorted(set(object_groups.values())):
        members = [i for i, g in object_groups.items() if g == group]
        padded = np.zeros((rows * tile, columns * tile), bool)
        padded[:height, :width] = covered & np.isin(ids, members)
        grid = padded.reshape(rows, tile, columns, tile).any(axis=(1, 3))
        out[group] = {(int(x), int(y)) for y, x in zip(*np.nonzero(grid), strict=True)}
    return out
