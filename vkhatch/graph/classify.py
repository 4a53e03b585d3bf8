"""Tile classification (glsl/classify.comp): which screen tiles hold mesh pixels.

Runs after the raster pass (and after a stored G-buffer is loaded), not per frame: a
relit or restyled frame reuses the lists. In a scene of several groups (GROUP_COUNT > 0) it
also writes one list per group: the tiles holding a pixel of an object in that group (a
tile goes into the list of every group it has a pixel of), read from the object_id channel
and the object -> group table. Twin: vkhatch/reference/tiles.py (classify_tiles,
classify_group_tiles).
"""

from __future__ import annotations

from vkhatch.graph.pass_interface import GROUP_SLOTS, OBJECT_GROUPS, BufferSlot, ComputePass, Constant, channel
from vkhatch.graph.registry import register_pass

TILE_LIST_MEMBERS = "uvec4 tile_count; uint tile_list[];"
GROUP_COUNT = Constant("GROUP_COUNT", "int", 0)


@register_pass
class ClassifyPass(ComputePass):
    name = "classify"
    shader = "classify"
    images = (channel("normal"), *GROUP_SLOTS)
    buffers = (
        BufferSlot("covered_tiles", TILE_LIST_MEMBERS, "read_write"),
        BufferSlot("background_tiles", TILE_LIST_MEMBERS, "read_write"),
        OBJECT_GROUPS,
        BufferSlot("group_tiles", "uint words[];", "read_write"),
    )
    constants = (GROUP_COUNT,)
    tiles = "all"
    twin = "vkhatch.reference.tiles:classify_tiles"
    stage = None  # run by the graph after each rasterization, not planned

    def __init__(self, ctx, style, group_count: int = 0) -> None:
        super().__init__(ctx, style)
        self.group_count = group_count

    def reads(self) -> tuple[str, ...]:
        return ("normal", "object_id") if self.group_count else ("normal",)

    def variant(self) -> dict:
        return {GROUP_COUNT.name: self.group_count}
