#version 450
#extension GL_GOOGLE_include_directive : require
// Where outlines may fall: per EDGE_CELL x EDGE_CELL cell of a covered tile, whether a pair
// of neighbouring pixels looked at from it is a boundary (one pixel covered and one not, a depth jump either way, two
// objects), and the smallest cosine between the normals of two neighbouring covered pixels.
// Each pixel looks at its four forward neighbours; a pair whose first pixel lies in a tile
// this pass does not run over (no covered pixel) is the outline pass's to assume, from that
// cell's missing COVERED_TILE bit. The comparisons are the walk's own, so a pair the walk
// stops at is always recorded (vkhatch/graph/edges.py; twin: vkhatch/reference/tiles.py).
#include "generated/edge_tiles.glsl"
#include "include/octahedral.glsl"
#include "include/depth.glsl"
#include "include/ordered_float.glsl"

const int CELL = EDGE_CELL;
const ivec2 FORWARD[4] = ivec2[4](ivec2(1, 0), ivec2(0, 1), ivec2(1, 1), ivec2(-1, 1));

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(normal_image);
    if (any(greaterThanEqual(pixel, size))) return;
    vec4 normal = load_normal(pixel);
    bool covered = normal.w > 0.5;
    float depth = load_depth(pixel);
    float id = HAS_IDS ? imageLoad(object_id_image, pixel).x : 0.0;
    bool boundary = false;
    // The smallest cosine to a covered neighbour below the bound no style creases above (a
    // NaN cosine never creases, and never compares below it: it is not recorded).
    float least = LEAST_CREASE_COS;
    for (int k = 0; k < 4; ++k) {
        ivec2 q = pixel + FORWARD[k];
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;  // walks stop at the border
        vec4 nq = load_normal(q);
        bool covered_q = nq.w > 0.5;
        if (covered != covered_q) {
            boundary = true;
            continue;
        }
        if (!covered) continue;
        float dq = load_depth(q);
        if (dq > depth * (1.0 + DEPTH_JUMP) || depth > dq * (1.0 + DEPTH_JUMP)) boundary = true;
        if (HAS_IDS && imageLoad(object_id_image, q).x != id) boundary = true;
        float c = dot(normal.xyz, nq.xyz);
        if (c < least) least = c;
    }
    ivec2 cells = (size + CELL - 1) / CELL;
    ivec2 cell = pixel / CELL;
    uint index = uint(cell.y * cells.x + cell.x);
    bool first = all(equal(pixel % CELL, ivec2(0)));  // the cell's first pixel: the cell was looked at
    uint bits = (boundary ? BOUNDARY_TILE : 0u) | (first ? COVERED_TILE : 0u);
    if (bits != 0u) atomicOr(edge_tiles.words[index], bits);
    if (least < LEAST_CREASE_COS) {  // else no style's crease angle makes it a crease
        uint code = ordered_float(least);
        atomicMin(edge_tiles.words[uint(cells.x * cells.y) + index], code);
    }
}
