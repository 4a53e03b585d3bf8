#version 450
#extension GL_GOOGLE_include_directive : require
// Outline pass: ink lines along silhouettes (depth jumps, the near side) and creases (the
// normal turning by more than the crease angle, centred), drawn in place over the picture.
// Each mesh pixel walks up to params.reach pixels along 8 directions and stops at the first
// edge between two consecutive pixels of the walk; its distance d to the nearest edge gives
// coverage clamp(w - d + 0.5, 0, 1), or clamp(w/2 - d + 0.5, 0, 1) for creases. See vkhatch/passes/outline.py.
// In a scene of several objects (OBJECT_BORDERS) the border with another object counts as a
// silhouette too, drawn on the nearer object's side (both sides where the depths are equal):
// objects touching without a depth jump are still drawn apart.
// Twin: vkhatch/reference/outline.py.
#include "generated/outline.glsl"
#include "include/octahedral.glsl"
#include "include/lighting.glsl"
#include "include/value_noise.glsl"
#include "include/ordered_float.glsl"

const ivec2 DIRECTIONS[8] = ivec2[8](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1),
                                     ivec2(1, 1), ivec2(-1, 1), ivec2(1, -1), ivec2(-1, -1));
const float NO_EDGE = 1e9;
const int CELL = EDGE_CELL;

// Whether edge cell `c` may hold an edge a walk stops at: it holds a boundary pair or a
// crease sharper than the crease angle, or was not looked at (glsl/edge_tiles.comp, run
// after each classification; a cell whose tile has no covered pixel may hold a silhouette).
bool cell_may_hold_edge(int c, int total, uint crease) {
    return edge_tiles.words[c] != COVERED_TILE || edge_tiles.words[total + c] < crease;
}

// Whether a cell of the rectangle from cell a to cell b (inclusive, clamped to the grid) may
// hold an edge. A pair of pixels is recorded in the cell of one of them, so a walk whose
// pixels all lie in cells that hold none finds no edge.
bool edge_in_cells(ivec2 a, ivec2 b, ivec2 cells, uint crease) {
    ivec2 lo = clamp(min(a, b), ivec2(0), cells - 1);
    ivec2 hi = clamp(max(a, b), ivec2(0), cells - 1);
    int total = cells.x * cells.y;
    for (int y = lo.y; y <= hi.y; ++y) {
        for (int x = lo.x; x <= hi.x; ++x) {
            if (cell_may_hold_edge(y * cells.x + x, total, crease)) return true;
        }
    }
    return false;
}

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(color_image);
    ivec2 cells = (size + ivec2(CELL - 1)) / CELL;
    ivec2 cell = pixel / CELL;
    uint cos_crease_code = ordered_float(params.cos_crease);
    // No cell within this pixel's reach may hold an edge: nothing to draw here. (Floor
    // division: a window reaching past the top or left edge starts at cell 0.)
    ivec2 reach = ivec2(params.reach);
    if (any(greaterThanEqual(pixel, size)) || !edge_in_cells(max(pixel - reach, 0) / CELL, (pixel + reach) / CELL, cells, cos_crease_code)
        || !pass_in_group(pixel)) return;
    vec4 normal = load_normal(pixel);
    if (normal.w <= 0.5) return;
    float depth = load_depth(pixel);
    float own = OBJECT_BORDERS ? imageLoad(object_id_image, pixel).x : 0.0;

    float silhouette = NO_EDGE;  // distance to the nearest silhouette, pixel centre to edge
    float crease = NO_EDGE;
    for (int j = 0; j < 8; ++j) {
        // A walk through cells none of which may hold an edge finds none: skip its loads.
        if (!edge_in_cells(cell, (pixel + DIRECTIONS[j] * params.reach) / CELL, cells, cos_crease_code)) continue;
        float step_length = j < 4 ? 1.0 : 1.4142135623730951;
        vec3 n_prev = normal.xyz;  // the edge is looked for between consecutive pixels of the walk
        float d_prev = depth;
        for (int k = 1; k <= params.reach; ++k) {
            ivec2 q = pixel + DIRECTIONS[j] * k;
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) break;  // no edge at the border
            float distance = (float(k) - 0.5) * step_length;
            vec4 nq = load_normal(q);
            float dq = load_depth(q);
            if (nq.w <= 0.5 || dq > d_prev * (1.0 + params.depth_jump)) {
                silhouette = min(silhouette, distance);
                break;
            }
            if (dq * (1.0 + params.depth_jump) < d_prev) break;  // q is in front: its own silhouette
            if (OBJECT_BORDERS && imageLoad(object_id_image, q).x != own) {  // another object's border
                if (dq >= d_prev) silhouette = min(silhouette, distance);  // else the nearer one draws it
                break;
            }
            if (dot(n_prev, nq.xyz) < params.cos_crease) {
                crease = min(crease, distance);
                break;
            }
            n_prev = nq.xyz;
            d_prev = dq;
        }
    }
    if (silhouette == NO_EDGE && crease == NO_EDGE) return;

    // Width: thinner where lit, varied and shifted by noise attached to the surface.
    vec2 lit = light_pixel(pixel, size, normal.xyz, depth);
    float width = params.width * (1.0 - params.lit_thinning * lit.x);
    float shift = 0.0;
    if (params.wobble > 0.0) {
        vec2 uv = imageLoad(uv_image, pixel).xy * params.noise_scale;
        width *= 1.0 + params.wobble * (2.0 * value_noise(uv) - 1.0);
        shift = 0.5 * params.wobble * params.width * (2.0 * value_noise(uv + vec2(17.25, 5.5)) - 1.0);
    }
    float coverage = max(clamp(width - (silhouette - shift) + 0.5, 0.0, 1.0),
                         clamp(0.5 * width - (crease - shift) + 0.5, 0.0, 1.0));
    if (coverage <= 0.0) return;

    vec3 surface = (params.flags & FLAG_SURFACE_FROM_BASE) != 0 ? imageLoad(base_color_image, pixel).rgb : params.paper;
    vec3 ink = (params.flags & FLAG_SHADES_OF_BASE) != 0 ? params.dark_shade * surface : params.ink;
    vec3 color = imageLoad(color_image, pixel).rgb;
    imageStore(color_image, pixel, vec4(mix(color, ink, coverage), 1.0));
}
