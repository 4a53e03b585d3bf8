"""Lighting + thresholding pass (glsl/hatch.comp); twin: vkhatch/reference/hatching.py."""

from __future__ import annotations

import numpy as np
import vulkan as vk

from vkhatch.gbuffer import GBuffer
from vkhatch.gpu.commands import upload_image
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Buffer, Image, Sampler
from vkhatch.gpu.pipelines import SAMPLED_IMAGE, UNIFORM_BUFFER, Binding
from vkhatch.passes.base import ComputePass
from vkhatch.passes.params import pack_params, params_vec4s, view_lights
from vkhatch.style import HatchingStyle
from vkhatch.textures import StrokeTexture, make_stroke_texture

TEXTURE_BINDING, OUTPUT_BINDING, PARAMS_BINDING = 3, 4, 5
HARDWARE_FILTER_CONSTANT = 0


def texture_key(style: HatchingStyle) -> tuple:
    return (style.texture_size, style.texture_levels, style.stroke_width, style.seed, style.coverage)


def stroke_texture_for(style: HatchingStyle) -> StrokeTexture:
    return make_stroke_texture(
        size=style.texture_size,
        n_levels=style.texture_levels,
        stroke_width=style.stroke_width,
        seed=style.seed,
        max_coverage=style.coverage,
    )


class HatchingPass(ComputePass):
    name = "hatching"
    shader = "hatch.comp.spv"
    reads = ("normal", "uv", "uv_deriv")
    output_binding = OUTPUT_BINDING

    def __init__(self, ctx: GpuContext, gbuffer: GBuffer, output: Image, style: HatchingStyle) -> None:
        super().__init__(ctx, gbuffer, output)
        self.params = Buffer(ctx, params_vec4s() * 16, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True)
        self.sampler = Sampler(ctx, linear=True, max_lod=16.0)
        self.texture_image: Image | None = None
        self.texture: StrokeTexture | None = None
        self.style = style
        self.lights = np.zeros((0, 4))
        self._upload_texture(stroke_texture_for(style))
        self._write_params()

    def extra_bindings(self):
        return [Binding(TEXTURE_BINDING, SAMPLED_IMAGE), Binding(PARAMS_BINDING, UNIFORM_BUFFER)]

    def _upload_texture(self, texture: StrokeTexture) -> bool:
        """Upload a stroke texture; True if its image had to be replaced (descriptors rewritten)."""
        image = self.texture_image
        replace = image is None or image.width != texture.size or image.mip_levels != len(texture.levels)
        if replace:
            if image is not None:
                image.close()
            self.texture_image = Image(
                self.ctx, texture.size, texture.size, vk.VK_FORMAT_R8G8B8A8_UNORM,
                vk.VK_IMAGE_USAGE_SAMPLED_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT, mip_levels=len(texture.levels),
            )  # fmt: skip
            for pipeline in self._pipelines.values():
                self._bind_extras(pipeline)
        upload_image(self.ctx, self.texture_image, texture.levels, vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
        self.texture = texture
        return replace

    def _bind_extras(self, pipeline) -> None:
        pipeline.descriptors.write({TEXTURE_BINDING: (self.texture_image, self.sampler), PARAMS_BINDING: self.params})

    def current_pipeline(self):
        constants = {HARDWARE_FILTER_CONSTANT: self.style.filter == "hardware"}
        fresh = tuple(sorted(constants.items())) not in self._pipelines
        pipeline = self.pipeline(constants)
        if fresh:
            self._bind_extras(pipeline)
        return pipeline

    def set_style(self, style: HatchingStyle) -> bool:
        """Apply a style. Returns True if descriptors or the pipeline variant changed, so
        recorded command buffers must be re-recorded; plain data changes return False."""
        old = self.style
        self.style = style
        rerecord = style.filter != old.filter
        if texture_key(style) != texture_key(old):
            rerecord |= self._upload_texture(stroke_texture_for(style))
        self._write_params()
        return rerecord

    def set_lights(self, lights: np.ndarray) -> None:
        self.lights = view_lights(lights)
        self._write_params()

    def _write_params(self) -> None:
        self.params.write(pack_params(self.style, self.texture.size, len(self.texture.levels), self.lights))

    def record(self, cmd) -> None:
        self.dispatch(cmd, self.current_pipeline())

    def close(self) -> None:
        super().close()
        for resource in (self.params, self.sampler, self.texture_image):
            if resource is not None:
                resource.close()
