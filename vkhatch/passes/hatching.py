"""Lighting + thresholding pass (glsl/hatch.comp); twin: vkhatch/reference/hatching.py."""

from __future__ import annotations

import vulkan as vk

from vkhatch.gpu.commands import upload_image
from vkhatch.gpu.memory import Image, Sampler
from vkhatch.gpu.pipelines import SAMPLED_IMAGE, Binding
from vkhatch.passes.base import StrokePass
from vkhatch.style import HatchingStyle
from vkhatch.textures import StrokeTexture, make_stroke_texture

TEXTURE_BINDING = 3
HARDWARE_FILTER_CONSTANT = 0


def stroke_texture_for(style: HatchingStyle) -> StrokeTexture:
    return make_stroke_texture(**style.texture_params())


class HatchingPass(StrokePass):
    name = "hatching"
    shader = "hatch.comp.spv"

    sampler: Sampler | None = None
    texture_image: Image | None = None
    texture: StrokeTexture | None = None

    def prepare(self, style: HatchingStyle) -> None:
        self.sampler = Sampler(self.ctx, linear=True, max_lod=16.0)
        self._upload_texture(stroke_texture_for(style))

    def extra_bindings(self):
        return [*super().extra_bindings(), Binding(TEXTURE_BINDING, SAMPLED_IMAGE)]

    def extra_resources(self) -> dict:
        return {**super().extra_resources(), TEXTURE_BINDING: (self.texture_image, self.sampler)}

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
            self.rebind()
        upload_image(self.ctx, self.texture_image, texture.levels, vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
        self.texture = texture
        return replace

    def set_style(self, style: HatchingStyle) -> bool:
        """Apply a style. Returns True if descriptors or the pipeline variant changed, so
        recorded command buffers must be re-recorded; plain data changes return False."""
        old, self.style = self.style, style
        rerecord = style.filter != old.filter
        if style.texture_params() != old.texture_params():
            rerecord |= self._upload_texture(stroke_texture_for(style))
        self.write_params()
        return rerecord

    def record(self, cmd) -> None:
        self.dispatch(cmd, self.pipeline({HARDWARE_FILTER_CONSTANT: self.style.filter == "hardware"}))

    def close(self) -> None:
        super().close()
        for resource in (self.sampler, self.texture_image):
            if resource is not None:
                resource.close()
