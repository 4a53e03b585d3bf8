"""A billboard's normal map: its shape (primitives, an inflated silhouette or a given map)
as the drawing-frame normal and depth of every texel, which the raster pass samples."""

from __future__ import annotations

import numpy as np

from vkhatch.gpu.context import GpuContext
from vkhatch.model.billboard import Billboard
from vkhatch.passes.billboard_normals import render_normal_map
from vkhatch.reference.billboard import primitive_normals
from vkhatch.textures.inflate import inflate_normals


def normal_map(board: Billboard, ctx: GpuContext | None = None) -> np.ndarray:
    """(H, W, 4) float32: the drawing-frame normal (xyz) and depth (w) of every texel.

    Primitives are evaluated by the compute pass on `ctx` when one is given, else by the
    float64 twin; "auto" inflates the silhouette on the CPU; a normal map is returned as
    given (depth 0)."""
    if isinstance(board.shape, np.ndarray):
        return board.shape.astype(np.float32)
    if isinstance(board.shape, str):
        return inflate_normals(board.coverage).astype(np.float32)
    width, height = board.pixels
    if ctx is not None:
        return render_normal_map(ctx, board.primitives, width, height)
    return primitive_normals(board.primitives, width, height).normals.astype(np.float32)


def cached_normal_map(board: Billboard, ctx: GpuContext | None = None) -> np.ndarray:
    """`normal_map(board, ctx)`, computed once per billboard (its shape does not change)."""
    if "normals" not in board._cache:
        board._cache["normals"] = normal_map(board, ctx)
    return board._cache["normals"]
