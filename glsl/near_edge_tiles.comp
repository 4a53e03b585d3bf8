#version 450
#extension GL_GOOGLE_include_directive : require
// The tiles near an edge: one invocation per tile of the G-buffer (as the classification).
// A covered tile goes into near_edge_tiles when a tile within RADIUS tiles of it may hold
// an edge (glsl/edge_tiles.comp: a boundary pair, a pair of normals whose cosine is below
// COS_CREASE, or no covered pixel), so a pass that walks at most
// RADIUS * TILE_SIZE pixels (the outline pass) is dispatched over these tiles only: from
// the others no walk can find an edge. The list is laid out as the covered one (a
// VkDispatchIndirectCommand, then the tiles packed x | y << 16, in no fixed order).
// Twin: vkhatch/reference/tiles.py (near_edge_tiles).
#include "generated/near_edge_tiles.glsl"
#include "include/ordered_float.glsl"

void main() {
    ivec2 size = imageSize(normal_image);
    ivec2 tiles = (size + ivec2(int(TILE_SIZE) - 1)) / int(TILE_SIZE);
    ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(tile, tiles))) return;
    int total = tiles.x * tiles.y;
    uint crease = ordered_float(COS_CREASE);
    if ((edge_tiles.words[tile.y * tiles.x + tile.x] & COVERED_TILE) == 0u) return;
    ivec2 lo = max(tile - ivec2(RADIUS), ivec2(0));
    ivec2 hi = min(tile + ivec2(RADIUS), tiles - 1);
    for (int y = lo.y; y <= hi.y; ++y) {
        for (int x = lo.x; x <= hi.x; ++x) {
            int t = y * tiles.x + x;
            if (edge_tiles.words[t] != COVERED_TILE || edge_tiles.words[total + t] < crease) {
                near_edge_tiles.tile_list[atomicAdd(near_edge_tiles.tile_count.x, 1u)] = uint(tile.x) | (uint(tile.y) << 16);
                return;
            }
        }
    }
}
