#version 450
#extension GL_GOOGLE_include_directive : require
// The tiles near an edge: one invocation per tile of the G-buffer (as the classification).
// A covered tile goes into near_edge_tiles when an edge cell within RADIUS cells of its own
// may hold an edge (glsl/edge_tiles.comp: a boundary pair, a pair of normals whose cosine is
// below COS_CREASE, or no covered pixel), so a pass that walks at most RADIUS * EDGE_CELL
// pixels (the outline pass) is dispatched over these tiles only: from the others no walk
// can find an edge. The list is laid out as the covered one (a
// VkDispatchIndirectCommand, then the tiles packed x | y << 16, in no fixed order).
// Twin: vkhatch/reference/tiles.py (near_edge_tiles).
#include "generated/near_edge_tiles.glsl"
#include "include/ordered_float.glsl"

const int CELL = EDGE_CELL;

void main() {
    ivec2 size = imageSize(normal_image);
    ivec2 tiles = (size + ivec2(int(TILE_SIZE) - 1)) / int(TILE_SIZE);
    ivec2 cells = (size + ivec2(CELL - 1)) / CELL;
    ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(tile, tiles))) return;
    int total = cells.x * cells.y;
    ivec2 first = tile * int(TILE_SIZE) / CELL;
    if ((edge_tiles.words[first.y * cells.x + first.x] & COVERED_TILE) == 0u) return;
    uint crease = ordered_float(COS_CREASE);
    ivec2 lo = max(first - ivec2(RADIUS), ivec2(0));
    ivec2 hi = min((tile * int(TILE_SIZE) + int(TILE_SIZE) - 1) / CELL + ivec2(RADIUS), cells - 1);
    for (int y = lo.y; y <= hi.y; ++y) {
        for (int x = lo.x; x <= hi.x; ++x) {
            int t = y * cells.x + x;
            if (edge_tiles.words[t] != COVERED_TILE || edge_tiles.words[total + t] < crease) {
                near_edge_tiles.tile_list[atomicAdd(near_edge_tiles.tile_count.x, 1u)] = uint(tile.x) | (uint(tile.y) << 16);
                return;
            }
        }
    }
}
