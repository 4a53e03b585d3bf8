"""Stroke-lookup pass (glsl/lookup_hatch.comp); twin: vkhatch/reference/lookup.py.

The look of the strokes is data: the single-stroke images live in a fixed array image
of MAX_STROKE_KINDS layers, so changing the style uploads new texels into images that
already exist — no pipeline, image or descriptor changes, no re-recording.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import vulkan as vk

from vkhatch.checks import path_exists
from vkhatch.errors import InputError
from vkhatch.gpu.commands import upload_image
from vkhatch.gpu.memory import Image, Sampler
from vkhatch.graph.pass_interface import (
    GROUP,
    OBJECT_GROUPS,
    SHADOW_RADIUS,
    SHADOW_SLOT,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    TextureSlot,
)
from vkhatch.graph.registry import register_pass
from vkhatch.model.style import MAX_STROKE_KINDS, HatchingStyle
from vkhatch.passes.stroke import FUSED_LIGHTING, UV_MODE, StrokePass
from vkhatch.textures import (
    SINGLE_STROKE_KINDS,
    SINGLE_STROKE_SHAPE,
    StrokeLookupTexture,
    load_stroke_image,
    make_stroke_lookup_texture,
    single_stroke,
)
from vkhatch.textures.stroke_lookup import STENCIL_MIN

SAMPLED = vk.VK_IMAGE_USAGE_SAMPLED_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT
READ_ONLY = vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL


def lookup_texture_params(style: HatchingStyle) -> dict:
    return {**style.texture_params(), "kinds": len(style.hatching.strokes)}


def lookup_texture_for(style: HatchingStyle) -> StrokeLookupTexture:
    return make_stroke_lookup_texture(**lookup_texture_params(style))


@lru_cache(maxsize=32)
def _stroke_image(entry: str, mtime: float) -> np.ndarray:
    return single_stroke(entry) if entry in SINGLE_STROKE_KINDS else load_stroke_image(entry)


def _mtime(entry: str) -> float:
    path = Path(entry)
    return path.stat().st_mtime if entry not in SINGLE_STROKE_KINDS and path_exists(path, "stroke image") else 0.0


def strokes_key(style: HatchingStyle) -> tuple:
    return tuple((entry, _mtime(entry)) for entry in style.hatching.strokes)


def single_strokes_for(style: HatchingStyle) -> np.ndarray:
    """The style's single strokes as (kinds, H, W, 3) uint8: built-in kinds or PNG paths."""
    images = []
    for entry in style.hatching.strokes:
        if entry not in SINGLE_STROKE_KINDS and not path_exists(entry, "stroke image"):
            raise InputError(
                f"unknown stroke {entry!r}: built-in strokes are {', '.join(SINGLE_STROKE_KINDS)}, or give a PNG file"
            )
        images.append(_stroke_image(entry, _mtime(entry)))
    return np.stack(images)


@register_pass
class LookupHatchingPass(StrokePass):
    name = "lookup_hatching"
    shader = "lookup_hatch"
    textures = (
        TextureSlot("lookup_texture", "sampler2D"),
        TextureSlot("index_texture", "usampler2D"),
        TextureSlot("single_strokes", "sampler2DArray"),
        SHADOW_SLOT,
    )
    buffers = (TILE_LIST, OBJECT_GROUPS)
    constants = (FUSED_LIGHTING, GROUP, SPECULAR, UV_MODE, SHADOWS, SHADOW_RADIUS)
    twin = "vkhatch.reference.lookup:lookup_hatch"
    scheme = "lookup"
    shared_constants = {
        **StrokePass.shared_constants,
        "STENCIL_MIN": ("float", STENCIL_MIN, "the seed's a > 0.99: only texels whose neighbours are all stroke"),
    }

    sampler: Sampler | None = None
    singles_image: Image | None = None
    lookup_image: Image | None = None
    index_image: Image | None = None
    texture: StrokeLookupTexture | None = None
    singles: np.ndarray | None = None

    def __init__(self, ctx, style: HatchingStyle, group: int | None = None, fused_lighting: bool = False) -> None:
        super().__init__(ctx, style, group, fused_lighting)
        try:
            self.sampler = Sampler(ctx)  # texelFetch only: nearest, no filtering of float/uint formats
            height, width = SINGLE_STROKE_SHAPE
            self.singles_image = Image(
                ctx, width, height, vk.VK_FORMAT_R8G8B8A8_UNORM, SAMPLED, layers=MAX_STROKE_KINDS
            )
            self._upload_singles(style)
            self._upload_lookup(lookup_texture_for(style))
        except BaseException:
            self.close()
            raise

    @classmethod
    def check_style(cls, style) -> None:
        single_strokes_for(style)  # a missing or unreadable stroke image fails here, before any change

    def texture_resources(self) -> dict:
        return {
            "lookup_texture": (self.lookup_image, self.sampler),
            "index_texture": (self.index_image, self.sampler),
            "single_strokes": (self.singles_image, self.sampler),
        }

    def _upload_lookup(self, texture: StrokeLookupTexture) -> None:
        """Upload the lookup and index textures (into new images where their size changed)."""
        image = self.lookup_image
        if image is None or image.width != texture.size or image.mip_levels != len(texture.levels):
            for old in (self.lookup_image, self.index_image):
                if old is not None:
                    old.close()
            levels, size = len(texture.levels), texture.size
            self.lookup_image = Image(
                self.ctx, size, size, vk.VK_FORMAT_R32G32B32A32_SFLOAT, SAMPLED, mip_levels=levels
            )
            self.index_image = Image(self.ctx, size, size, vk.VK_FORMAT_R8_UINT, SAMPLED, mip_levels=levels)
        upload_image(self.ctx, self.lookup_image, texture.levels, READ_ONLY)
        upload_image(self.ctx, self.index_image, texture.index_levels, READ_ONLY)
        self.texture = texture

    def _upload_singles(self, style: HatchingStyle) -> None:
        singles = single_strokes_for(style)
        self._singles_key = strokes_key(style)
        layers = np.full((MAX_STROKE_KINDS, *SINGLE_STROKE_SHAPE, 4), 255, np.uint8)
        layers[: len(singles), :, :, :3] = singles
        upload_image(self.ctx, self.singles_image, [layers], READ_ONLY)
        self.singles = singles

    def set_style(self, style: HatchingStyle) -> None:
        old, self.style = self.style, style
        if lookup_texture_params(style) != lookup_texture_params(old):
            self._upload_lookup(lookup_texture_for(style))
        if strokes_key(style) != self._singles_key:  # other strokes, or a stroke image edited in place
            self._upload_singles(style)

    def close(self) -> None:
        for resource in (self.sampler, self.singles_image, self.lookup_image, self.index_image):
            if resource is not None:
                resource.close()
