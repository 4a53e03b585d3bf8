"""Lighting pass (glsl/lighting.comp): intensity and highlight of every covered pixel,
written once into the "light" image for every effect that reads it.
Twin: vkhatch/reference/lighting.py (light_image)."""

from __future__ import annotations

from vkhatch.graph.pass_interface import (
    GROUP,
    GROUP_SLOTS,
    OBJECT_GROUPS,
    SPECULAR,
    TILE_LIST,
    ComputePass,
    FrameInputs,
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
    images = (channel("normal"), channel("depth"), LIGHT, *GROUP_SLOTS)
    buffers = (TILE_LIST, OBJECT_GROUPS)
    constants = (GROUP, SPECULAR)
    Params = LightingParams
    twin = "vkhatch.reference.lighting:light_image"

    def params(self, frame: FrameInputs) -> LightingParams:
        return LightingParams(**lighting_params(frame.style, frame.lighting))
