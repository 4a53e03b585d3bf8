#version 450
#extension GL_GOOGLE_include_directive : require
// Tile classification: one workgroup per TILE_SIZE x TILE_SIZE tile of the G-buffer.
// A tile with any covered pixel (normal.w > 0.5) is appended to covered_tiles, any other
// to background_tiles; each list starts with its VkDispatchIndirectCommand (x = count),
// so the effect passes are dispatched over exactly their tiles. Entries pack the tile
// as x | y << 16; their order is not fixed (atomics), the pictures do not depend on it.
// Twin: vkhatch/reference/tiles.py (classify_tiles).
#include "generated/classify.glsl"

shared uint tile_covered;

void main() {
    if (gl_LocalInvocationIndex == 0) tile_covered = 0u;
    barrier();
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(normal_image);
    if (all(lessThan(pixel, size)) && imageLoad(normal_image, pixel).w > 0.5) atomicOr(tile_covered, 1u);
    barrier();
    if (gl_LocalInvocationIndex != 0) return;
    uint entry = gl_WorkGroupID.x | (gl_WorkGroupID.y << 16);
    if (tile_covered != 0u) {
        covered_tiles.tile_list[atomicAdd(covered_tiles.tile_count.x, 1u)] = entry;
    } else {
        background_tiles.tile_list[atomicAdd(background_tiles.tile_count.x, 1u)] = entry;
    }
}
