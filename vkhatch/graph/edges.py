"""Where outlines may fall (glsl/edge_tiles.comp): per EDGE_CELL x EDGE_CELL cell of the
covered tiles, whether a pair of neighbouring pixels looked at from it is a boundary (one
covered and one not, a depth jump either way, or two objects), and the smallest cosine
between the normals of two neighbouring covered pixels there. The outline pass walks from a
pixel only where a cell within its reach holds such a pair, or was not looked at (its tile
has no covered pixel, so a pair of its pixels may be a silhouette): elsewhere no walk can
find an edge, so the pixels it skips are left exactly as a walk would leave them. The
near-edge tiles (glsl/near_edge_tiles.comp) list the covered tiles with such a cell within
the outline's reach: the outline pass is dispatched over those only.

Run by the graph after the classification (over the covered tiles), when a pass of the
frame binds `edge_tiles`. Each pixel looks at its four forward neighbours, so every pair a
walk can cross is looked at from the cell of its first pixel. Twin: vkhatch/reference/tiles.py
(edge_tiles, near_edge_tiles).
"""

from __future__ import annotations

from dataclasses import dataclass

from vkhatch.gpu.std140 import uniform
from vkhatch.graph.pass_interface import DEPTH_TEXTURE, TILE_LIST, BufferSlot, ComputePass, Constant, channel
from vkhatch.graph.registry import register_pass
from vkhatch.model.effects import BOUNDARY_TILE, COVERED_TILE, DEPTH_JUMP, EDGE_CELL, LEAST_CREASE_COS

# One word per cell of flags (BOUNDARY_TILE, COVERED_TILE), then one per cell of the
# smallest cosine as an order-preserving integer (include/ordered_float.glsl); the graph
# fills them with 0 and 0xFFFFFFFF (no pair) before each run.
EDGE_TILES = BufferSlot("edge_tiles", "uint words[];", "read_write")
HAS_IDS = Constant("HAS_IDS", "bool", False)


@dataclass(frozen=True)
class EdgeTilesParams:
    """The depth channel's reversed-Z terms (include/depth.glsl): the G-buffer's, written by
    the graph (FrameGraph.write_params), which runs the pass."""

    depth_terms: tuple = uniform("vec2", (1.0, 0.0), doc="(1/near - 1/far, 1/far): linear depth = 1 / (P d + Q)")


@register_pass
class EdgeTilesPass(ComputePass):
    name = "edge_tiles"
    shader = "edge_tiles"
    images = (channel("normal"), channel("object_id"))
    textures = (DEPTH_TEXTURE,)
    Params = EdgeTilesParams
    buffers = (TILE_LIST, EDGE_TILES)
    constants = (HAS_IDS,)
    tiles = "covered"
    twin = "vkhatch.reference.tiles:edge_tiles"
    stage = None  # run by the graph after each classification, not planned
    shared_constants = {
        "DEPTH_JUMP": ("float", DEPTH_JUMP, "a neighbour this much farther (relative) is across a silhouette"),
        # No style creases where two normals' cosine is at least cos(MIN_CREASE_ANGLE): such
        # pairs are not recorded (most pixels of a smooth surface: no atomic for them).
        "LEAST_CREASE_COS": ("float", LEAST_CREASE_COS, "cosine of the smallest crease angle a style may set"),
        "BOUNDARY_TILE": ("uint", BOUNDARY_TILE, "edge_tiles flag: a boundary pair is looked at from the tile"),
        "COVERED_TILE": (
            "uint",
            COVERED_TILE,
            "edge_tiles flag: the cell was looked at (its tile has a covered pixel)",
        ),
        "EDGE_CELL": ("int", EDGE_CELL, "pixels per side of the cells the edge flags are kept for"),
    }

    def __init__(self, ctx, style, has_ids: bool = False) -> None:
        super().__init__(ctx, style)
        self.has_ids = has_ids

    def reads(self) -> tuple[str, ...]:
        return ("normal", "depth", "object_id") if self.has_ids else ("normal", "depth")

    def variant(self) -> dict:
        return {HAS_IDS.name: self.has_ids}


NEAR_EDGE_TILES = BufferSlot("near_edge_tiles", "uvec4 tile_count; uint tile_list[];", "read_write")
RADIUS = Constant("RADIUS", "int", 1)
COS_CREASE = Constant("COS_CREASE", "float", 1.0)


@register_pass
class NearEdgeTilesPass(ComputePass):
    """The tiles near an edge (glsl/near_edge_tiles.comp): the covered tiles within `radius`
    edge cells of a cell that may hold an edge (a boundary pair, two normals whose cosine is below
    `cos_crease`, or no covered pixel), listed for the passes dispatched over "near_edge"
    tiles (the outline pass). Run by the graph after the edge tiles, with the largest radius
    and cosine the frame's passes ask for (`ComputePass.near_edge`). Twin:
    vkhatch/reference/tiles.py (near_edge_tiles)."""

    name = "near_edge_tiles"
    shader = "near_edge_tiles"
    images = (channel("normal"),)
    buffers = (EDGE_TILES, NEAR_EDGE_TILES)
    constants = (RADIUS, COS_CREASE)
    tiles = "all"
    twin = "vkhatch.reference.tiles:near_edge_tiles"
    stage = None  # run by the graph after the edge tiles, not planned

    def __init__(self, ctx, style, radius: int = 1, cos_crease: float = 1.0) -> None:
        super().__init__(ctx, style)
        self.radius, self.cos_crease = radius, cos_crease

    def variant(self) -> dict:
        return {RADIUS.name: self.radius, COS_CREASE.name: float(self.cos_crease)}
