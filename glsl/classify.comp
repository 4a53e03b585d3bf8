#version 450
#extension GL_GOOGLE_include_directive : require
// Tile classification: one invocation per TILE_SIZE x TILE_SIZE tile of the G-buffer
// (no barrier, no shared memory: on llvmpipe a workgroup barrier costs more than the
// loads). A tile with any covered pixel (normal.w > 0.5) is appended to covered_tiles,
// any other to background_tiles; each list starts with its VkDispatchIndirectCommand
// (x = count), so the effect passes are dispatched over exactly their tiles. Entries pack
// the tile as x | y << 16; their order is not fixed (atomics), and no picture depends on it.
// Twin: vkhatch/reference/tiles.py (classify_tiles).
#include "generated/classify.glsl"

void main() {
    ivec2 size = imageSize(normal_image);
    uvec2 tiles = (uvec2(size) + TILE_SIZE - 1u) / TILE_SIZE;
    uvec2 tile = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(tile, tiles))) return;
    ivec2 origin = ivec2(tile * TILE_SIZE);
    ivec2 end = min(origin + ivec2(TILE_SIZE), size);
    bool covered = false;
    for (int y = origin.y; y < end.y && !covered; ++y) {
        for (int x = origin.x; x < end.x && !covered; ++x) {
            covered = imageLoad(normal_image, ivec2(x, y)).w > 0.5;
        }
    }
    uint entry = tile.x | (tile.y << 16);
    if (covered) {
        covered_tiles.tile_list[atomicAdd(covered_tiles.tile_count.x, 1u)] = entry;
    } else {
        background_tiles.tile_list[atomicAdd(background_tiles.tile_count.x, 1u)] = entry;
    }
}
