"""Paper pass: the picture starts as the paper colour, in one clear (vkCmdClearColorImage).

The effect passes then draw over the covered tiles only; background tiles keep the paper.
A clear is the cheapest pass there is: on lavapipe, clearing 1920x1080 takes about 0.4 ms,
while a compute pass storing the paper over the background tiles took about 28 ms (the cost
of 32400 workgroups, not of the stores). Twin: vkhatch/reference/tiles.py (paper_image).
"""

from __future__ import annotations

from vkhatch.graph.pass_interface import FIRST, OUTPUT, ComputePass, FrameRequest, ImageSlot
from vkhatch.graph.registry import register_pass


@register_pass
class PaperPass(ComputePass):
    name = "paper"
    shader = ""  # no shader: the graph clears the image this pass writes
    kind = "clear"
    images = (ImageSlot(OUTPUT, "rgba8", "write"),)
    buffers = ()
    tiles = "all"
    order = -1  # before any pass that draws into the picture in place
    twin = "vkhatch.reference.tiles:paper_image"
    stage, runs = 0, FIRST  # every frame starts from the paper

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        return True

    @classmethod
    def once_summary(cls, request: FrameRequest) -> str:
        return "a clear of the picture, once"

    def clear_color(self) -> tuple[float, float, float, float]:
        return (*self.style.colours.paper, 1.0)
