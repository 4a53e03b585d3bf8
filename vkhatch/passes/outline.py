"""Outline pass (glsl/outline.comp): ink lines along silhouettes and creases, drawn in
place over the picture, over the covered tiles. Twin: vkhatch/reference/outline.py.

In image space, after Saito and Takahashi's G-buffer edges: for each mesh pixel the pass
walks up to `reach` pixels along 8 directions and stops at the first edge between two
consecutive pixels of the walk:
- a silhouette where the next pixel is background or farther by more than DEPTH_JUMP
  (relative to the depth, so near and far objects are treated alike): the line lies on the
  near side, `width` pixels wide;
- a crease where the normals' angle exceeds `crease_angle`: the line is centred on it.
A pixel whose centre lies at distance d from the edge is covered clamp(w - d + 0.5, 0, 1)
(w/2 for creases): antialiased, and exact in width. The width scales with the image height
(`outline_width` is in pixels at 1080p), is thinner on lit sides (times 1 - LIT_THINNING x
intensity), and with `outline_wobble` varies and shifts with value noise of the surface's
UVs, so the wobble stays on the surface when the camera moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vkhatch.gpu.std140 import uniform
from vkhatch.graph.edges import EDGE_TILES
from vkhatch.graph.pass_interface import (
    DEPTH_TEXTURE,
    GROUP,
    GROUP_SLOTS,
    OBJECT_GROUPS,
    OBJECT_ID,
    OUTPUT,
    SHADOW_RADIUS,
    SHADOW_SLOT,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    ComputePass,
    Constant,
    FrameInputs,
    FrameRequest,
    ImageSlot,
    channel,
)
from vkhatch.graph.registry import register_pass
from vkhatch.model.effects import DEPTH_JUMP, EDGE_CELL, LIT_THINNING, NOISE_PER_REPEAT, line_width, reach
from vkhatch.passes.params import (
    FLAG_SHADES_OF_BASE,
    FLAG_SURFACE_FROM_BASE,
    LightingParams,
    lighting_params,
    style_flags,
)


@dataclass(frozen=True)
class OutlineParams(LightingParams):
    width: float = uniform("float", 2.0, doc="line width in pixels at this image height")
    cos_crease: float = uniform("float", 0.5, doc="cos of the crease angle")
    depth_jump: float = uniform("float", DEPTH_JUMP)
    wobble: float = uniform("float", 0.0)
    reach: int = uniform("int", 3, doc="pixels searched along each direction")
    flags: int = uniform("int", 0, doc="FLAG_* bits (surface and shades of base)")
    lit_thinning: float = uniform("float", LIT_THINNING)
    noise_scale: float = uniform("float", NOISE_PER_REPEAT, doc="noise cells per unit of UV")
    ink: tuple = uniform("vec3", (0.0, 0.0, 0.0), doc="line colour unless shades of base")
    dark_shade: float = uniform("float", 0.3)
    paper: tuple = uniform("vec3", (1.0, 1.0, 1.0), doc="surface tone unless from base colour")


OBJECT_BORDERS = Constant("OBJECT_BORDERS", "bool", False)


@register_pass
class OutlinePass(ComputePass):
    name = "outline"
    shader = "outline"
    images = (
        channel("normal"),
        channel("uv"),
        channel("base_color"),
        ImageSlot(OUTPUT, "rgba8", "read_write"),
        *GROUP_SLOTS,
    )
    buffers = (TILE_LIST, OBJECT_GROUPS, EDGE_TILES)  # edge_tiles: where walks may find an edge
    constants = (GROUP, SPECULAR, OBJECT_BORDERS, SHADOWS, SHADOW_RADIUS)
    textures = (DEPTH_TEXTURE, SHADOW_SLOT)
    Params = OutlineParams
    order = 10  # over the strokes
    twin = "vkhatch.reference.outline:outline"
    stage = 40
    style_key = "outline"
    borders_from_object_ids = True

    object_borders = False  # scenes of several objects: borders between objects are silhouettes
    # Only the tiles near an edge (vkhatch/graph/edges.py): from the others no walk finds one.
    tiles = "near_edge"

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        return style.lines.draw

    @classmethod
    def left_out(cls, style, request: FrameRequest) -> str | None:
        return "the style has outline = false"

    def configure(self, specular: bool, object_ids: bool) -> None:
        super().configure(specular, object_ids)
        self.object_borders = object_ids  # borders between objects, where the object ids are rasterized

    def reads(self) -> tuple[str, ...]:
        own = super().reads()
        return (*own, OBJECT_ID) if self.object_borders and OBJECT_ID not in own else own

    def variant(self) -> dict:
        return {OBJECT_BORDERS.name: self.object_borders}

    @classmethod
    def reads_for(cls, style, **options) -> tuple[str, ...]:
        base = ("base_color",) if style.colours.surface == "base" else ()
        return ("normal", "depth", "uv", *base, OUTPUT)

    def near_edge(self, frame: FrameInputs) -> tuple[int, float]:
        """The edge cells a walk crosses at most (its reach), and the crease cosine: as `params` has them."""
        style = frame.style
        walk = reach(line_width(style, frame.height), style.lines.wobble)
        return -(-walk // EDGE_CELL), math.cos(math.radians(style.lines.crease_angle))

    def params(self, frame: FrameInputs) -> OutlineParams:
        style = frame.style
        width = line_width(style, frame.height)
        return OutlineParams(
            **lighting_params(style, frame.lighting),
            width=width,
            cos_crease=math.cos(math.radians(style.lines.crease_angle)),
            wobble=style.lines.wobble,
            reach=reach(width, style.lines.wobble),
            flags=style_flags(style) & (FLAG_SURFACE_FROM_BASE | FLAG_SHADES_OF_BASE),
            noise_scale=NOISE_PER_REPEAT * style.uv_scale,
            ink=style.colours.ink,
            dark_shade=style.colours.dark_shade,
            paper=style.colours.paper,
        )
