"""Twins of the tile passes: classification (glsl/classify.comp), the edge tiles
(glsl/edge_tiles.comp), paper (a clear) and the pass-through floor (glsl/floor.comp)."""

from __future__ import annotations

import numpy as np

from vkhatch.model.effects import BOUNDARY_TILE, COVERED_TILE, DEPTH_JUMP, EDGE_CELL, LEAST_CREASE_COS, WORKGROUP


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


FORWARD = ((1, 0), (0, 1), (1, 1), (-1, 1))


def edge_tiles(
    arrays: dict[str, np.ndarray], tile: int = WORKGROUP, directions: tuple = FORWARD, cell: int = EDGE_CELL
) -> tuple[np.ndarray, np.ndarray]:
    """Twin of glsl/edge_tiles.comp: per `cell` x `cell` cell, (cell rows, cell columns) flags
    (COVERED_TILE on the cells of the covered tiles, BOUNDARY_TILE where a pair looked at
    from the cell is one covered and one not, a depth jump either way, or two objects) and the
    smallest cosine below LEAST_CREASE_COS between the normals of two neighbouring covered
    pixels looked at from it (NaN: none). A pixel looks at its neighbours in `directions`
    (the four forward ones; fewer: a broken twin, for the test that proves the check can
    fail). Compared in float32, as the shader compares (the walk's own comparisons)."""
    normal = arrays["normal"].astype(np.float32)
    depth = arrays["depth"][..., 0].astype(np.float32)
    ids = arrays["object_id"][..., 0].astype(np.float32) if "object_id" in arrays else None
    height, width = depth.shape
    columns, rows = tile_grid(width, height, cell)
    covered_tiles, _ = classify_tiles(normal, tile)
    run = tile_mask(covered_tiles, width, height, tile)
    covered = normal[..., 3] > 0.5
    jump = np.float32(1.0) + np.float32(DEPTH_JUMP)
    boundary = np.zeros((height, width), bool)
    least = np.full((height, width), np.inf, np.float32)
    ys, xs = np.mgrid[0:height, 0:width]
    for dx, dy in directions:
        qx, qy = xs + dx, ys + dy
        inside = (qx >= 0) & (qx < width) & (qy >= 0) & (qy < height)
        qx, qy = np.clip(qx, 0, width - 1), np.clip(qy, 0, height - 1)
        covered_q = covered[qy, qx]
        both = inside & covered & covered_q
        dq = depth[qy, qx]
        with np.errstate(invalid="ignore", over="ignore"):
            pair = (inside & (covered != covered_q)) | (both & ((dq > depth * jump) | (depth > dq * jump)))
            if ids is not None:
                pair |= both & (ids[qy, qx] != ids)
            cosine = np.einsum("hwc,hwc->hw", normal[..., :3], normal[qy, qx, :3], dtype=np.float32)
            least = np.where(both & (cosine < least), cosine, least)
        boundary |= pair
    boundary &= run
    least = np.where(run, least, np.inf)

    def per_cell(values: np.ndarray, fill, reduce) -> np.ndarray:
        padded = np.full((rows * cell, columns * cell), fill, values.dtype)
        padded[:height, :width] = values
        return reduce(padded.reshape(rows, cell, columns, cell), axis=(1, 3))

    looked_at = per_cell(run, False, np.any)  # a cell of a covered tile (its first pixel is in the image)
    flags = np.where(looked_at, COVERED_TILE, 0).astype(np.uint32)
    flags |= np.where(per_cell(boundary, False, np.any), BOUNDARY_TILE, 0).astype(np.uint32)
    smallest = per_cell(least, np.float32(np.inf), np.min).astype(np.float64)
    smallest[np.isinf(smallest) | (smallest >= LEAST_CREASE_COS)] = np.nan  # never a crease: not recorded
    return flags, smallest


def near_edge_tiles(
    flags: np.ndarray, least: np.ndarray, radius: int, cos_crease: float, tile: int = WORKGROUP, cell: int = EDGE_CELL
) -> set[tuple[int, int]]:
    """Twin of glsl/near_edge_tiles.comp: the covered (x, y) tiles with an edge cell within
    `radius` cells (a square) of their own cells that may hold an edge: flags other than
    COVERED_TILE alone (a boundary pair, or not looked at), or a smallest cosine below
    `cos_crease` (compared in float32, as the shader compares; `flags` and `least` per cell,
    as edge_tiles gives them)."""
    with np.errstate(invalid="ignore"):
        crease = ~np.isnan(least) & (least.astype(np.float32) < np.float32(cos_crease))
    may = (flags != COVERED_TILE) | crease
    cell_rows, cell_columns = flags.shape
    per_tile = tile // cell
    out = set()
    for y in range(-(-cell_rows // per_tile)):
        for x in range(-(-cell_columns // per_tile)):
            first = (y * per_tile, x * per_tile)
            if not flags[first] & COVERED_TILE:
                continue
            lo_y, lo_x = max(first[0] - radius, 0), max(first[1] - radius, 0)
            hi_y = min(first[0] + per_tile - 1 + radius, cell_rows - 1)
            hi_x = min(first[1] + per_tile - 1 + radius, cell_columns - 1)
            if may[lo_y : hi_y + 1, lo_x : hi_x + 1].any():
                out.add((x, y))
    return out
