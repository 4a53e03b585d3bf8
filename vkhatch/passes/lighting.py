"""Lighting pass (glsl/lighting.comp): intensity and highlight of every covered pixel,
written once into the "light" image for every effect that reads it.
Twin: vkhatch/reference/lighting.py (light_image)."""

from __future__ import annotations

from vkhatch.graph.pass_interface import (
    DEPTH_TEXTURE,
    GROUP,
    GROUP_SLOTS,
    OBJECT_GROUPS,
    SHADOW_RADIUS,
    SHADOW_SLOT,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    ComputePass,
    FrameInputs,
    FrameRequest,
    ImageSlot,
    channel,
)
from vkhatch.graph.registry import register_pass
from vkhatch.passes.params import LightingParams, lighting_params

LIGHT = ImageSlot("light", "rg32f", "write")  # x: intensity, y: highlight; NO_SURFACE off the mesh


@register_pass
class LightingPass(ComputePass):
    name = "lighting"
    shader = "lighting"
    images = (channel("normal"), LIGHT, *GROUP_SLOTS)
    buffers = (TILE_LIST, OBJECT_GROUPS)
    constants = (GROUP, SPECULAR, SHADOWS, SHADOW_RADIUS)
    textures = (DEPTH_TEXTURE, SHADOW_SLOT)
    Params = LightingParams
    twin = "vkhatch.reference.lighting:light_image"
    stage = 10
    left_out_label = "lighting pass"

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        return not request.fuse_lighting and style.draws_hatching  # else the hatching pass lights

    @classmethod
    def left_out(cls, style, request: FrameRequest) -> str | None:
        if not style.draws_hatching:
            return "no hatching pass: the brush pass lights what it reads itself"
        return "fused into the hatching pass: no other pass reads light"

    def params(self, frame: FrameInputs) -> LightingParams:
        return LightingParams(**lighting_params(frame.style, frame.lighting))
