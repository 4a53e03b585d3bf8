"""The pass-through floor: the fused hatching pass's reads and write, without the hatching.

Benchmarks time the passes against it over the same buffers, over the whole screen
(tiles="all") or over the covered tiles only (tiles="covered").
"""

from __future__ import annotations

from vkhatch.graph.pass_interface import OUTPUT, ComputePass, ImageSlot, channel
from vkhatch.graph.registry import register_pass


@register_pass
class FloorPass(ComputePass):
    name = "floor"
    shader = "floor"
    images = (
        channel("normal"),
        channel("uv"),
        channel("uv_deriv"),
        channel("depth"),
        ImageSlot(OUTPUT, "rgba8", "write"),
    )
    tiles = "all"
    twin = "vkhatch.reference.tiles:floor_pass"

    def __init__(self, ctx, style, group: int | None = None, tiles: str = "all") -> None:
        super().__init__(ctx, style, group)
        self.tiles = tiles  # which tiles it runs over; it reads the same whatever they are
