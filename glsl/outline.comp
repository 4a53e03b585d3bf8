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
#include "include/lighting.glsl"
#include "include/value_noise.glsl"
#include "include/ordered_float.glsl"

const ivec2 DIRECTIONS[8] = ivec2[8](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1),
                                     ivec2(1, 1), ivec2(-1, 1), ivec2(1, -1), ivec2(-1, -1));
const float NO_EDGE = 1e9;
const int TILE = int(TILE_SIZE);

// Whether a tile within reach of this pixel's tile holds a boundary or a crease sharper than
// the crease angle, or has no covered pixel (glsl/edge_tiles.comp, run after each
// classification): if none does, no walk from here can find an edge; the pixel stays as it is.
bool edge_within_reach(ivec2 pixel, ivec2 size) {
    ivec2 tiles = (size + ivec2(TILE - 1)) / TILE;
    ivec2 tile = pixel / TILE;
    int r = (params.reach + TILE - 1) / TILE;
    int total = tiles.x * tiles.y;
    uint crease = ordered_float(params.cos_crease);
    for (int y = max(tile.y - r, 0); y <= min(tile.y + r, tiles.y - 1); ++y) {
        for (int x = max(tile.x - r, 0); x <= min(tile.x + r, tiles.x - 1); ++x) {
            int i = y * tiles.x + x;
            uint flags = edge_tiles.words[i];  // a tile not looked at may hold a silhouette
            if (flags != COVERED_TILE || edge_tiles.words[total + i] < crease) return true;
        }
    }
    return false;
}

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(color_image);
    if (any(greaterThanEqual(pixel, size)) || !edge_within_reach(pixel, size) || !pass_in_group(pixel)) return;
    vec4 normal = imageLoad(normal_image, pixel);
    if (normal.w <= 0.5) return;
    float depth = imageLoad(depth_image, pixel).r;
    float own = OBJECT_BORDERS ? imageLoad(object_id_image, pixel).x : 0.0;

    float silhouette = NO_EDGE;  // distance to the nearest silhouette, pixel centre to edge
    float crease = NO_EDGE;
    for (int j = 0; j < 8; ++j) {
        float step_length = j < 4 ? 1.0 : 1.4142135623730951;
        vec3 n_prev = normal.xyz;  // the edge is looked for between consecutive pixels of the walk
        float d_prev = depth;
        for (int k = 1; k <= params.reach; ++k) {
            ivec2 q = pixel + DIRECTIONS[j] * k;
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) break;  // no edge at the border
            float distance = (float(k) - 0.5) * step_length;
            vec4 nq = imageLoad(normal_image, q);
            float dq = imageLoad(depth_image, q).r;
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
