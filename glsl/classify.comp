#version 450
#extension GL_GOOGLE_include_directive : require
// Tile classification: one invocation per TILE_SIZE x TILE_SIZE tile of the G-buffer
// (no barrier, no shared memory: on llvmpipe a workgroup barrier costs more than the
// loads). A tile with any covered pixel (normal.w > 0.5) is appended to covered_tiles,
// any other to background_tiles; each list starts with its VkDispatchIndirectCommand
// (x = count), so the effect passes are dispatched over exactly their tiles. Entries pack
// the tile as x | y << 16; their order is not fixed (atomics), and no picture depends on it.
// With GROUP_COUNT > 0 (a scene of several groups) the tile is also appended to the list of
// every group it holds a pixel of: group g's list starts at word g * GROUP_LIST_WORDS of
// group_tiles, laid out like the others.
// Twin: vkhatch/reference/tiles.py (classify_tiles, classify_group_tiles).
#include "generated/classify.glsl"
#include "include/octahedral.glsl"

uint group_list_words(uint tile_count) {
    return (4u + tile_count + GROUP_LIST_ALIGN - 1u) / GROUP_LIST_ALIGN * GROUP_LIST_ALIGN;
}

void main() {
    ivec2 size = imageSize(normal_image);
    uvec2 tiles = (uvec2(size) + TILE_SIZE - 1u) / TILE_SIZE;
    uvec2 tile = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(tile, tiles))) return;
    ivec2 origin = ivec2(tile * TILE_SIZE);
    ivec2 end = min(origin + ivec2(TILE_SIZE), size);
    bool covered = false;
    uint groups = 0u;  // bit g: the tile holds a pixel of group g
    bool scan = true;
    for (int y = origin.y; y < end.y && scan; ++y) {
        for (int x = origin.x; x < end.x && scan; ++x) {
            if (covered_at(ivec2(x, y))) {
                covered = true;
                if (GROUP_COUNT > 0) {
                    uint id = uint(imageLoad(object_id_image, ivec2(x, y)).x + 0.5);
                    uint g = id > 0u ? object_groups.group_of[id] : 0xffffffffu;
                    if (g < uint(GROUP_COUNT)) groups |= 1u << g;
                }
            }
            scan = GROUP_COUNT > 0 || !covered;
        }
    }
    uint entry = tile.x | (tile.y << 16);
    if (covered) {
        covered_tiles.tile_list[atomicAdd(covered_tiles.tile_count.x, 1u)] = entry;
    } else {
        background_tiles.tile_list[atomicAdd(background_tiles.tile_count.x, 1u)] = entry;
    }
    uint stride = group_list_words(tiles.x * tiles.y);
    for (int g = 0; g < GROUP_COUNT; ++g) {
        if ((groups & (1u << uint(g))) == 0u) continue;
        uint base = uint(g) * stride;
        group_tiles.words[base + 4u + atomicAdd(group_tiles.words[base], 1u)] = entry;
    }
}
