"""Brush pass (glsl/brush.comp): uni-coloured strokes from an offset brush texture, painted
in place over the picture (Buchin & Walther, "Stroke Colors & Pointillism"). Twin:
vkhatch/reference/brush.py.

Per mesh pixel, over the covered tiles:
1. the level of detail (from the UV derivatives) picks one level of the brush texture, the
   nearest: levels are never mixed, since a stroke on one level and its neighbour on the
   other would mix two colours;
2. the texel under ``Tex * scale`` says which stroke covers the pixel (A: the mask) and
   holds its offset to the stroke's anchor; the seed's formula, as written,
       offset = (offset_texture(Tex * scale).xy - 0.5) * offset_scale / scale
       newTex = Tex + offset
   with the lookup continued linearly inside the stroke from the nearest texel (what
   bilinear filtering gives inside a stroke, where the offset is linear in position,
   without mixing two strokes' offsets at its border): newTex is the anchor for every
   pixel of the stroke, to float32 rounding;
3. the colour is read once at the anchor: the mesh's own texture at newTex times the
   material colour ("texture": colours stay on the surface), or the base colour of the
   anchor's pixel (the pixel whose UV is nearest to newTex, by Newton steps
   ``q += J(q)^-1 (newTex - uv(q))`` on the G-buffer's UVs and their derivatives J; "screen");
   with `light`, shaded by the lighting at the anchor's pixel; with `jitter`, varied by a
   hash of the anchor's texel; with `tone`, painted only where the intensity there is below
   the stroke's threshold;
4. the stroke replaces the picture, or with `hatching` multiplies it (the hatching drawn
   before it). Gaps between strokes keep the picture (the paper, or the hatching), or with
   ground "surface" take the surface's own colour at the pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vkhatch.gpu.commands import upload_storage_buffer
from vkhatch.gpu.memory import Buffer
from vkhatch.gpu.std140 import uniform
from vkhatch.graph.pass_interface import (
    DEPTH_TEXTURE,
    GROUP,
    GROUP_SLOTS,
    MESH_TEXTURE,
    OBJECT_GROUPS,
    OUTPUT,
    SCENE,
    SHADOW_RADIUS,
    SHADOW_SLOT,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    BufferSlot,
    ComputePass,
    FrameInputs,
    FrameRequest,
    ImageSlot,
    TextureSlot,
    channel,
)
from vkhatch.graph.registry import register_pass
from vkhatch.model.effects import ANCHOR_STEPS, MAX_ANCHOR_REACH, SOURCE_SCREEN, SOURCE_TEXTURE, colour_source
from vkhatch.passes.params import LightingParams, lighting_params
from vkhatch.textures.brush_texture import BrushTexture, make_brush_texture


@dataclass(frozen=True)
class BrushParams(LightingParams):
    material: tuple = uniform("vec3", (1.0, 1.0, 1.0), doc="the material colour (texture source)")
    scale: float = uniform("float", 4.0, doc="brush-texture repeats per unit of UV (the seed's scale)")
    offset_scale: tuple = uniform("vec2", (0.08, 0.08), doc="the brushes' maximal relative width and height")
    texture_size: int = uniform("int", 512, doc="brush texture level 0, texels")
    level_count: int = uniform("int", 1)
    source: int = uniform(
        "int", SOURCE_TEXTURE, doc="SOURCE_TEXTURE: mesh texture at newTex; SOURCE_SCREEN: anchor pixel"
    )
    light: float = uniform("float", 0.0, doc="0: unlit colour, 1: shaded by the light at the anchor")
    jitter: float = uniform("float", 0.0, doc="per-stroke colour variation")
    tone: int = uniform("int", 0, doc="1: painted only where the anchor's intensity is below the threshold")
    ground: int = uniform("int", 0, doc="1: gaps take the surface's own colour")
    over: int = uniform("int", 0, doc="1: multiply the paint onto the picture (hatching under it)")
    max_reach: float = uniform("float", MAX_ANCHOR_REACH, doc="pixels")


def brush_texture_for(style) -> BrushTexture:
    return make_brush_texture(**style.brush.texture_params())


@register_pass
class BrushPass(ComputePass):
    name = "brush"
    shader = "brush"
    images = (
        channel("normal"),
        channel("uv"),
        channel("uv_deriv"),
        channel("base_color"),
        ImageSlot(OUTPUT, "rgba8", "read_write"),
        *GROUP_SLOTS,
    )
    textures = (DEPTH_TEXTURE, TextureSlot(MESH_TEXTURE, "sampler2D", owner=SCENE), SHADOW_SLOT)
    # Every level's texels, float32 RGBA: offsets must not be quantized or filtered.
    buffers = (TILE_LIST, BufferSlot("brush_texels", "vec4 texels[];", "read"), OBJECT_GROUPS)
    constants = (GROUP, SPECULAR, SHADOWS, SHADOW_RADIUS)
    Params = BrushParams
    order = 5  # over the hatching, under the outlines
    twin = "vkhatch.reference.brush:brush"
    stage = 30
    style_key = "brush"
    shared_constants = {
        "SOURCE_TEXTURE": ("int", SOURCE_TEXTURE, "brush colours: the mesh's texture at newTex"),
        "SOURCE_SCREEN": ("int", SOURCE_SCREEN, "brush colours: the base colour at the anchor's pixel"),
        "ANCHOR_STEPS": ("int", ANCHOR_STEPS, "Newton steps toward a brush stroke's anchor pixel"),
    }

    texture: BrushTexture | None = None
    texel_buffer: Buffer | None = None

    def __init__(self, ctx, style, group: int | None = None) -> None:
        super().__init__(ctx, style, group)
        try:
            self._upload(brush_texture_for(style))
        except BaseException:
            self.close()
            raise

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        return style.brush is not None

    @classmethod
    def left_out(cls, style, request: FrameRequest) -> str | None:
        return "the style has no brush"

    @classmethod
    def check_style(cls, style) -> None:
        brush_texture_for(style)  # a bad brush fails here (the texture is cached for the pass)

    @classmethod
    def reads_for(cls, style, **options) -> tuple[str, ...]:
        base = ("base_color",) if style.brush.needs_base_color else ()
        return ("normal", "depth", "uv", "uv_deriv", *base, OUTPUT)

    def buffer_resources(self) -> dict:
        return {"brush_texels": self.texel_buffer}

    def _upload(self, texture: BrushTexture) -> None:
        """Upload a brush texture (into a new buffer where its size changed)."""
        texels = np.concatenate([np.ascontiguousarray(level, np.float32).reshape(-1) for level in texture.levels])
        self.texel_buffer = upload_storage_buffer(self.ctx, self.texel_buffer, texels)
        self.texture = texture

    def set_style(self, style) -> None:
        old, self.style = self.style, style
        if style.brush.texture_params() != old.brush.texture_params():
            self._upload(brush_texture_for(style))

    def params(self, frame: FrameInputs) -> BrushParams:
        style, brush = frame.style, frame.style.brush
        return BrushParams(
            **lighting_params(style, frame.lighting),
            material=frame.lighting.material.color,
            scale=brush.scale,
            offset_scale=self.texture.offset_scale,
            texture_size=self.texture.size,
            level_count=len(self.texture.levels),
            source=colour_source(brush, frame.mesh_textured),
            light=brush.light,
            jitter=brush.jitter,
            tone=int(brush.tone),
            ground=int(brush.ground == "surface"),
            over=int(brush.hatching),
        )

    def close(self) -> None:
        if self.texel_buffer is not None:
            self.texel_buffer.close()
