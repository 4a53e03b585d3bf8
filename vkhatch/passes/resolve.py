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
from vkhatch.graph.pass_interface import LAST, OUTPUT, ComputePass, FrameInputs, FrameRequest, ImageSlot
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
    stage, runs = 90, LAST  # once, after every pass that draws into the picture

    def __init__(self, ctx, style, group: int | None = None, factor: int = 2) -> None:
        super().__init__(ctx, style, group)
        self.factor = factor

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        return request.supersample > 1

    @classmethod
    def plan_options(cls, request: FrameRequest) -> dict:
        return {"factor": request.supersample}

    @classmethod
    def once_summary(cls, request: FrameRequest) -> str:
        factor = request.supersample
        return f"once, over every tile; box-filters each {factor}x{factor} block"

    def options(self) -> dict:
        return {"factor": self.factor}

    def grid(self, width: int, height: int) -> tuple[int, int]:
        """Only the resolved pixels are dispatched: the render size divided by the factor."""
        return -(-width // self.factor), -(-height // self.factor)

    def params(self, frame: FrameInputs) -> ResolveParams:
        return ResolveParams(factor=self.factor)
