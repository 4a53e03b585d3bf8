"""The pass-through floor: the hatching pass's reads and write, without the hatching.

Benchmarks time the hatching pass against it over the same buffers.
"""

from __future__ import annotations

from vkhatch.passes.base import ComputePass, StrokePass


class FloorPass(ComputePass):
    name = "floor"
    shader = "floor.comp.spv"
    reads = StrokePass.reads

    def record(self, cmd) -> None:
        self.dispatch(cmd, self.pipeline())
