"""What both hatching schemes share: their images, the fused-lighting variant, StrokeParams."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vkhatch.graph.pass_interface import (
    GROUP_SLOTS,
    OUTPUT,
    ComputePass,
    Constant,
    FrameInputs,
    FrameRequest,
    ImageSlot,
    channel,
)
from vkhatch.model.effects import DEGENERATE_FOOTPRINT, MAGNIFY_LEVELS, TRIPLANAR_CUTOFF
from vkhatch.model.style import SHADER_UV_MODES, shader_uv_mode
from vkhatch.passes.lighting import LIGHT
from vkhatch.passes.params import StrokeParams, stroke_params

FUSED_LIGHTING = Constant("FUSED_LIGHTING", "bool", False)
UV_MODE = Constant("UV_MODE", "int", 0)  # index into vkhatch.model.style.SHADER_UV_MODES (glsl/include/surface_uv.glsl)
# The G-buffer channels each parametrization reads.
UV_CHANNELS = {
    "mesh": ("uv", "uv_deriv"),
    "box": ("object_position", "object_rate"),
    "triplanar": ("object_position", "object_rate"),
    "field": ("uv", "uv_deriv"),  # the host's field UVs, rasterized in place of the mesh's
}


def level_texels(levels: Sequence[np.ndarray]) -> np.ndarray:
    """Every mip level's texels one after another, level 0 first, each row-major, as one flat
    array: a texel buffer as glsl/include/level_sampling.glsl (level_offset) indexes it. On
    lavapipe a storage-buffer load costs less than a texelFetch through a sampler."""
    return np.concatenate([np.ascontiguousarray(level).reshape(-1) for level in levels])


class StrokePass(ComputePass):
    """A hatching pass: reads the lighting pass's image (or, fused, lights the G-buffer
    itself), the channels of the style's parametrization (UV_CHANNELS), the base colour
    when the style draws on it; writes the picture over the covered tiles."""

    images = (
        ImageSlot(LIGHT.name, LIGHT.format, "read"),
        channel("normal"),
        channel("uv"),
        channel("uv_deriv"),
        channel("object_position"),
        channel("object_rate"),
        channel("base_color"),
        ImageSlot(OUTPUT, "rgba8", "write"),
        *GROUP_SLOTS,
    )
    Params = StrokeParams
    stage = 20
    style_key = "scheme"
    draws_strokes = True
    shared_constants = {
        **{
            f"UV_{mode.upper()}": ("int", code, f"UV_MODE for uv = {mode!r}")
            for code, mode in enumerate(SHADER_UV_MODES)
        },
        "TRIPLANAR_CUTOFF": ("float", TRIPLANAR_CUTOFF, "triplanar: a weight below this part of the sum is 0"),
        "MAGNIFY_LEVELS": ("int", MAGNIFY_LEVELS, "hatching: levels below 0 (level 0 repeated), at most"),
        "DEGENERATE_FOOTPRINT": ("float", DEGENERATE_FOOTPRINT, "hatching: a smaller footprint picks level 0"),
    }
    scheme = ""  # the style's scheme this pass draws

    def __init__(self, ctx, style, group: int | None = None, fused_lighting: bool = False) -> None:
        super().__init__(ctx, style, group)
        self.fused_lighting = fused_lighting

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        return style.draws_hatching and style.hatching.scheme == cls.scheme

    @classmethod
    def plan_options(cls, request: FrameRequest) -> dict:
        return {"fused_lighting": request.fuse_lighting}

    @classmethod
    def left_out(cls, style, request: FrameRequest) -> str | None:
        if not style.draws_hatching:
            return "the brush paints without hatching (brush hatching = false)"
        return f"the style's scheme is {style.hatching.scheme!r}"

    @classmethod
    def reads_for(cls, style, fused_lighting: bool = False) -> tuple[str, ...]:
        lit = ("normal", "depth") if fused_lighting else ("light",)
        base = ("base_color",) if style.colours.surface == "base" else ()
        return (*lit, *UV_CHANNELS[style.uv], *base)

    def options(self) -> dict:
        return {"fused_lighting": self.fused_lighting}

    def variant(self) -> dict:
        return {
            FUSED_LIGHTING.name: self.fused_lighting,
            UV_MODE.name: SHADER_UV_MODES.index(shader_uv_mode(self.style.uv)),
        }

    def texture_shape(self) -> tuple[int, int]:
        """(level-0 size, level count) of the stroke texture the shader reads (`self.texture`)."""
        return self.texture.size, len(self.texture.levels)

    def params(self, frame: FrameInputs) -> StrokeParams:
        size, levels = self.texture_shape()
        return stroke_params(frame.style, frame.lighting, size, levels, float(frame.supersample))
