"""Paper pass (glsl/paper.comp): the paper colour on tiles that hold no mesh pixel.
Twin: vkhatch/reference/tiles.py (paper_tiles)."""

from __future__ import annotations

from dataclasses import dataclass

from vkhatch.gpu.std140 import uniform
from vkhatch.passes import register_pass
from vkhatch.passes.base import OUTPUT, ComputePass, FrameInputs, ImageSlot


@dataclass(frozen=True)
class PaperParams:
    paper: tuple = uniform("vec3", (1.0, 1.0, 1.0))


@register_pass
class PaperPass(ComputePass):
    name = "paper"
    shader = "paper"
    images = (ImageSlot(OUTPUT, "rgba8", "write"),)
    Params = PaperParams
    tiles = "background"
    twin = "vkhatch.reference.tiles:paper_tiles"

    def params(self, frame: FrameInputs) -> PaperParams:
        return PaperParams(paper=frame.style.paper)
