"""Resolve pass: box-filters a supersampled picture down (glsl/resolve.comp).

With `Renderer(size, supersample=k)` the G-buffer and every pass run at k x the size; this
pass averages each k x k block of the picture into one pixel of the "resolved" image (its
top-left size x size corner: the graph allocates images at the render size), which the
renderer reads back. Twin: vkhatch/reference/resolve.py.
"""

from __future__ import annotations

from dataclasses import dataclass

from vkhatch.errors import InputError
from vkhatch.gpu.std140 import uniform
from vkhatch.graph.pass_interface import OUTPUT, ComputePass, FrameInputs, ImageSlot
from vkhatch.graph.registry import register_pass

RESOLVED = "resolved"
SUPERSAMPLING = (1, 2, 4)  # supersampling factors per side


def check_supersample(value: object) -> int:
    """A supersampling factor (one of SUPERSAMPLING); anything else is a one-line InputError."""
    if isinstance(value, bool) or value not in SUPERSAMPLING:
        raise InputError(f"supersample must be one of {', '.join(map(str, SUPERSAMPLING))}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class ResolveParams:
    factor: int = uniform("int", 2, doc="supersampling factor per side")


@register_pass
class ResolvePass(ComputePass):
    name = "resolve"
    shader = "resolve"
    images = (ImageSlot(OUTPUT, "rgba8", "read"), ImageSlot(RESOLVED, "rgba8", "write"))
    Params = ResolveParams
    tiles = "all"
    result = True  # read back by the renderer: kept although no pass reads it
    order = 10  # after every pass that draws into the picture
    twin = "vkhatch.reference.resolve:box_resolve"

    def __init__(self, ctx, style, factor: int = 2) -> None:
        super().__init__(ctx, style)
        self.factor = factor

    def options(self) -> dict:
        return {"factor": self.factor}

    def grid(self, width: int, height: int) -> tuple[int, int]:
        """Only the resolved pixels are dispatched: the render size divided by the factor."""
        return -(-width // self.factor), -(-height // self.factor)

    def params(self, frame: FrameInputs) -> ResolveParams:
        return ResolveParams(factor=self.factor)
