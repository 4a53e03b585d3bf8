"""Tile classification (glsl/classify.comp): which screen tiles hold mesh pixels.

Runs after the raster pass (and after a stored G-buffer is loaded), not per frame: a
relit or restyled frame reuses the lists. Twin: vkhatch/reference/tiles.py (classify_tiles).
"""

from __future__ import annotations

from vkhatch.passes import register_pass
from vkhatch.passes.base import BufferSlot, ComputePass, channel

TILE_LIST_MEMBERS = "uvec4 tile_count; uint tile_list[];"


@register_pass
class ClassifyPass(ComputePass):
    name = "classify"
    shader = "classify"
    images = (channel("normal"),)
    buffers = (
        BufferSlot("covered_tiles", TILE_LIST_MEMBERS, "read_write"),
        BufferSlot("background_tiles", TILE_LIST_MEMBERS, "read_write"),
    )
    tiles = "all"
    twin = "vkhatch.reference.tiles:classify_tiles"
