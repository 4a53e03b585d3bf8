"""Thresholding pass (glsl/hatch.comp); twin: vkhatch/reference/hatching.py."""

from __future__ import annotations

import numpy as np
import vulkan as vk

from vkhatch.gpu.commands import upload_image, upload_storage_buffer
from vkhatch.gpu.memory import Buffer, Image, Sampler
from vkhatch.graph.pass_interface import (
    DEPTH_TEXTURE,
    GROUP,
    OBJECT_GROUPS,
    SHADOW_RADIUS,
    SHADOW_SLOT,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    BufferSlot,
    Constant,
    TextureSlot,
)
from vkhatch.graph.registry import register_pass
from vkhatch.model.effects import MAX_ANISO_TAPS
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.stroke import FUSED_LIGHTING, UV_MODE, StrokePass, level_texels
from vkhatch.textures import StrokeTexture, make_stroke_texture

# The style's `filter` as the shader's FILTER constant (FILTER_* in glsl/generated/constants.glsl).
FILTER_CODES = {"exact": 0, "hardware": 1, "nearest": 2, "bilinear": 3, "aniso": 4}
FILTER = Constant("FILTER", "int", FILTER_CODES["exact"])
ANTIALIAS = Constant("ANTIALIAS", "bool", False)  # the style's antialias = "smooth"


def stroke_texture_for(style: HatchingStyle) -> StrokeTexture:
    return make_stroke_texture(**style.texture_params())


@register_pass
class HatchingPass(StrokePass):
    name = "hatching"
    shader = "hatch"
    textures = (DEPTH_TEXTURE, TextureSlot("stroke_texture", "sampler2D"), SHADOW_SLOT)
    # The exact filter reads texels from a storage buffer (packed rgba8, every level):
    # on lavapipe a buffer load costs less than a texelFetch through the sampler.
    buffers = (TILE_LIST, BufferSlot("stroke_texels", "uint texels[];", "read"), OBJECT_GROUPS)
    constants = (FUSED_LIGHTING, FILTER, ANTIALIAS, GROUP, SPECULAR, UV_MODE, SHADOWS, SHADOW_RADIUS)
    twin = "vkhatch.reference.hatching:hatch"
    scheme = "threshold"
    shared_constants = {
        **StrokePass.shared_constants,
        **{f"FILTER_{name.upper()}": ("int", code, f"stroke filter {name!r}") for name, code in FILTER_CODES.items()},
        "MAX_ANISO_TAPS": ("int", MAX_ANISO_TAPS, "taps along the footprint's major axis, at most (filter aniso)"),
    }

    sampler: Sampler | None = None
    texture_image: Image | None = None
    texture: StrokeTexture | None = None
    texel_buffer: Buffer | None = None

    def __init__(self, ctx, style: HatchingStyle, group: int | None = None, fused_lighting: bool = False) -> None:
        super().__init__(ctx, style, group, fused_lighting)
        try:
            self.sampler = Sampler(ctx, linear=True, max_lod=16.0)
            self._upload_texture(stroke_texture_for(style))
        except BaseException:
            self.close()
            raise

    @classmethod
    def variant_label(cls, style, options) -> list[str]:
        return [*super().variant_label(style, options), f"filter={style.hatching.filter}"]

    def variant(self) -> dict:
        return {
            **super().variant(),
            FILTER.name: FILTER_CODES[self.style.hatching.filter],
            ANTIALIAS.name: self.style.hatching.antialias == "smooth",
        }

    def texture_resources(self) -> dict:
        return {"stroke_texture": (self.texture_image, self.sampler)}

    def buffer_resources(self) -> dict:
        return {"stroke_texels": self.texel_buffer}

    def _upload_texture(self, texture: StrokeTexture) -> None:
        """Upload a stroke texture (into new images and buffers where its size changed)."""
        image = self.texture_image
        if image is None or image.width != texture.size or image.mip_levels != len(texture.levels):
            if image is not None:
                image.close()
            self.texture_image = Image(
                self.ctx, texture.size, texture.size, vk.VK_FORMAT_R8G8B8A8_UNORM,
                vk.VK_IMAGE_USAGE_SAMPLED_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT, mip_levels=len(texture.levels),
            )  # fmt: skip
        upload_image(self.ctx, self.texture_image, texture.levels, vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
        texels = level_texels(texture.levels).view(np.uint32)  # packed rgba8
        self.texel_buffer = upload_storage_buffer(self.ctx, self.texel_buffer, texels)
        self.texture = texture

    def set_style(self, style: HatchingStyle) -> None:
        old, self.style = self.style, style
        if style.texture_params() != old.texture_params():
            self._upload_texture(stroke_texture_for(style))

    def close(self) -> None:
        for resource in (self.sampler, self.texture_image, self.texel_buffer):
            if resource is not None:
                resource.close()
