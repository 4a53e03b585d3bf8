"""What every compute pass shares: its channel bindings and how it is dispatched."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
import vulkan as vk

from vkhatch.gbuffer import CHANNELS, GBuffer
from vkhatch.gpu.commands import upload_image
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import FORMATS, Buffer, Image
from vkhatch.gpu.pipelines import STORAGE_IMAGE, UNIFORM_BUFFER, Binding, ComputePipeline
from vkhatch.passes.params import PARAMS_BINDING, Lighting, pack_params, params_vec4s
from vkhatch.style import HatchingStyle

# glsl/include/gbuffer_bindings.glsl
CHANNEL_BINDINGS = {"normal": 0, "uv": 1, "uv_deriv": 2, "depth": 8, "base_color": 9}
OUTPUT_BINDING = 4
OUTPUT_FORMAT = vk.VK_FORMAT_R8G8B8A8_UNORM


class ComputePass:
    """A compute shader over the G-buffer. Channels bind at CHANNEL_BINDINGS; `reads` must be
    allocated, `optional_reads` get a 1x1 placeholder when the plan left them out (the
    shader then never reads them). Pipelines are made once per set of specialization constants.
    """

    name: ClassVar[str]
    shader: ClassVar[str]
    reads: ClassVar[tuple[str, ...]]
    optional_reads: ClassVar[tuple[str, ...]] = ()

    def __init__(self, ctx: GpuContext, gbuffer: GBuffer, output: Image) -> None:
        missing = set(self.reads) - set(gbuffer.channels)
        if missing:
            raise ValueError(f"{self.name} pass reads G-buffer channels that were not allocated: {sorted(missing)}")
        self.ctx, self.gbuffer, self.output = ctx, gbuffer, output
        self._pipelines: dict[tuple, ComputePipeline] = {}
        self._placeholders: dict[str, Image] = {}
        for name in self.optional_reads:
            if name not in gbuffer.images:
                fmt = FORMATS[CHANNELS[name].format]
                image = Image(
                    ctx, 1, 1, fmt.vk_format, vk.VK_IMAGE_USAGE_STORAGE_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT
                )
                upload_image(ctx, image, [np.zeros((1, 1, fmt.channels), fmt.dtype)], vk.VK_IMAGE_LAYOUT_GENERAL)
                self._placeholders[name] = image

    def extra_bindings(self) -> Sequence[Binding]:
        return ()

    def extra_resources(self) -> dict:
        return {}

    def channel_image(self, name: str) -> Image:
        return self.gbuffer.images.get(name) or self._placeholders[name]

    def pipeline(self, constants: Mapping[int, bool | int | float] | None = None) -> ComputePipeline:
        """The pipeline for one set of specialization constants, created on first use only."""
        key = tuple(sorted((constants or {}).items()))
        if key not in self._pipelines:
            channels = (*self.reads, *self.optional_reads)
            bindings = [Binding(CHANNEL_BINDINGS[name], STORAGE_IMAGE) for name in channels]
            bindings += [*self.extra_bindings(), Binding(OUTPUT_BINDING, STORAGE_IMAGE)]
            pipeline = ComputePipeline(self.ctx, self.shader, bindings, constants)
            resources = {CHANNEL_BINDINGS[name]: self.channel_image(name) for name in channels}
            resources[OUTPUT_BINDING] = self.output
            pipeline.descriptors.write({**resources, **self.extra_resources()})
            self._pipelines[key] = pipeline
        return self._pipelines[key]

    def rebind(self) -> None:
        """Point every pipeline made so far at the current extra resources (after replacing one)."""
        for pipeline in self._pipelines.values():
            pipeline.descriptors.write(self.extra_resources())

    def dispatch(self, cmd, pipeline: ComputePipeline) -> None:
        pipeline.dispatch(cmd, self.output.width, self.output.height)

    def record(self, cmd) -> None:
        raise NotImplementedError

    def close(self) -> None:
        for pipeline in self._pipelines.values():
            pipeline.close()
        self._pipelines.clear()
        for image in self._placeholders.values():
            image.close()


class StrokePass(ComputePass):
    """A hatching pass: lit by `Lighting`, drawn in a `HatchingStyle`, parameters in Params."""

    reads = ("normal", "uv", "uv_deriv", "depth")
    optional_reads = ("base_color",)

    def __init__(self, ctx: GpuContext, gbuffer: GBuffer, output: Image, style: HatchingStyle) -> None:
        super().__init__(ctx, gbuffer, output)
        self.params = Buffer(ctx, params_vec4s() * 16, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True)
        self.style = style
        self.lighting = Lighting()
        try:
            self.prepare(style)
        except BaseException:
            self.close()  # release what the pass made before failing
            raise
        self.write_params()

    def prepare(self, style: HatchingStyle) -> None:
        """Make and fill the pass's textures for `style` (called once, from __init__)."""

    def extra_bindings(self) -> Sequence[Binding]:
        return [Binding(PARAMS_BINDING, UNIFORM_BUFFER)]

    def extra_resources(self) -> dict:
        return {PARAMS_BINDING: self.params}

    def texture_shape(self) -> tuple[int, int]:
        """(level-0 size, level count) of the stroke texture the shader reads (`self.texture`)."""
        return self.texture.size, len(self.texture.levels)

    def set_lighting(self, lighting: Lighting) -> None:
        self.lighting = lighting
        self.write_params()

    def write_params(self) -> None:
        size, levels = self.texture_shape()
        self.params.write(pack_params(self.style, self.lighting, size, levels))

    def close(self) -> None:
        super().close()
        self.params.close()
