"""What every compute pass shares: its channel bindings and how it is dispatched."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import ClassVar

import vulkan as vk

from vkhatch.gbuffer import GBuffer
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Image
from vkhatch.gpu.pipelines import STORAGE_IMAGE, Binding, ComputePipeline


class ComputePass:
    """A compute shader over the G-buffer. Bindings 0..n-1 are the channels in `reads`
    (in that order), then whatever the pass adds; the output image is `output_binding`.
    """

    name: ClassVar[str]
    shader: ClassVar[str]
    reads: ClassVar[tuple[str, ...]]
    output_binding: ClassVar[int]

    def __init__(self, ctx: GpuContext, gbuffer: GBuffer, output: Image) -> None:
        missing = set(self.reads) - set(gbuffer.channels)
        if missing:
            raise ValueError(f"{self.name} pass reads G-buffer channels that were not allocated: {sorted(missing)}")
        self.ctx, self.gbuffer, self.output = ctx, gbuffer, output
        self._pipelines: dict[tuple, ComputePipeline] = {}

    def extra_bindings(self) -> Sequence[Binding]:
        return ()

    def pipeline(self, constants: Mapping[int, bool | int | float] | None = None) -> ComputePipeline:
        """The pipeline for one set of specialization constants, created on first use only."""
        key = tuple(sorted((constants or {}).items()))
        if key not in self._pipelines:
            bindings = [Binding(i, STORAGE_IMAGE) for i in range(len(self.reads))]
            bindings += [*self.extra_bindings(), Binding(self.output_binding, STORAGE_IMAGE)]
            pipeline = ComputePipeline(self.ctx, self.shader, bindings, constants)
            resources = {i: self.gbuffer.images[name] for i, name in enumerate(self.reads)}
            resources[self.output_binding] = self.output
            pipeline.descriptors.write(resources)
            self._pipelines[key] = pipeline
        return self._pipelines[key]

    def dispatch(self, cmd, pipeline: ComputePipeline) -> None:
        pipeline.dispatch(cmd, self.output.width, self.output.height)

    def record(self, cmd) -> None:
        raise NotImplementedError

    def close(self) -> None:
        for pipeline in self._pipelines.values():
            pipeline.close()
        self._pipelines.clear()


OUTPUT_FORMAT = vk.VK_FORMAT_R8G8B8A8_UNORM
