#version 450
#extension GL_GOOGLE_include_directive : require
// Stroke-lookup pass (Buchin & Walther, "Varying The Line Style").
// A stroke-lookup texture holds, per texel, lookup coordinates (r, g) into a
// single-stroke texture, the stroke's threshold (b) and a stencil (a); an index
// texture says which single stroke each stroke uses. The look of the strokes is
// data: switching single strokes restyles the picture without new geometry.
// Application k owns [start_k, end_k] as in the thresholding pass, for dark strokes
// (intensity below the threshold) and light strokes (highlight above one minus it).
//
// Each of the two mip levels around the pixel's level of detail is evaluated on
// its own (stencil, threshold, single-stroke read) and the two results are mixed,
// so strokes that exist only on the finer level fade out instead of cutting off.
// Over a triplanar parametrization the three projections are drawn each and blended
// by their weights (include/surface_uv.glsl).
// Twin: vkhatch/reference/lookup.py.
// The textures are read from storage buffers (include/level_sampling.glsl: every level, level 0
// first, each row-major): the lookup texture's float32 texels in two buffers, lookup_masks
// (b, a: threshold and stencil) and lookup_coords (r, g); index_texels,
// the index texture's bytes, four to a word (byte n in bits 8 (n % 4) of word n / 4);
// single_texels, the single strokes as packed rgba8, kind after kind, each
// SINGLE_STROKE_HEIGHT rows of SINGLE_STROKE_WIDTH texels inside a white border
// SINGLE_STROKE_PAD texels wide.
#include "generated/lookup_hatch.glsl"
#include "include/octahedral.glsl"
#include "include/lighting.glsl"
#include "include/surface_light.glsl"
#include "include/level_sampling.glsl"
#include "include/surface_uv.glsl"

bool has_flag(int flag) { return (params.flags & flag) != 0; }

// A single stroke read bilinearly at lookup (s, t); white (no ink) outside [0, 1]^2. The
// buffer holds each stroke with a white border SINGLE_STROKE_PAD (2) texels wide, so the
// cell is clamped instead of each texel tested: a cell clamped to -2 or to the width (height)
// reads only border texels, white, as every texel it stands for is outside.
vec3 single_stroke(vec2 st, int kind) {
    ivec2 size = ivec2(SINGLE_STROKE_WIDTH, SINGLE_STROKE_HEIGHT);
    ivec2 padded = size + 2 * SINGLE_STROKE_PAD;
    vec2 p = st * vec2(size) - 0.5;
    vec2 cell = floor(p);
    vec2 f = p - cell;
    ivec2 i = clamp(ivec2(cell), ivec2(-2), size) + SINGLE_STROKE_PAD;  // in the padded stroke
    int row = (kind * padded.y + i.y) * padded.x + i.x;
    vec3 a = unpackUnorm4x8(single_texels.texels[row]).rgb;
    vec3 b = unpackUnorm4x8(single_texels.texels[row + 1]).rgb;
    vec3 c = unpackUnorm4x8(single_texels.texels[row + padded.x]).rgb;
    vec3 d = unpackUnorm4x8(single_texels.texels[row + padded.x + 1]).rgb;
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// The index texture's byte `n` (level_offset + row-major index in its level).
uint index_texel(int n) { return (index_texels.words[n >> 2] >> (8 * (n & 3))) & 0xffu; }

// What one application draws at one stored level of edge `size`, at uv (the offset added,
// and for a level below 0 the frequency multiplied: include/level_sampling.glsl, level_uv):
// rgb = factor for dark strokes (1: none), a = coverage of a light stroke (0: none).
// Written as nested ifs, not early returns: llvmpipe jumps over an if's body that none of
// its SIMD lanes (a row of the tile) takes; so written, the pass ran about 4 % faster on it.
vec4 level_stroke(vec2 uv, int level, int size, float intensity, float highlight, float start, float end) {
    int offset = level_offset(size, params.texture_size);
    vec2 f;
    ivec4 tap = bilinear_taps(uv, size, f) + offset;
    // The threshold and the stencil first; the lookup coordinates only where a stroke is drawn.
    vec2 mask = bilinear_mix(lookup_masks.texels[tap.x], lookup_masks.texels[tap.y], lookup_masks.texels[tap.z],
                             lookup_masks.texels[tap.w], f);
    vec4 drawn = vec4(1.0, 1.0, 1.0, 0.0);
    if (!(mask.y <= STENCIL_MIN)) {
        float threshold = start + mask.x * (end - start);
        bool dark = has_flag(FLAG_DARK_STROKES) && intensity < threshold;
        bool light = has_flag(FLAG_LIGHT_STROKES) && highlight > 1.0 - threshold;
        if (dark || light) {
            // Which single stroke: the index texture's, read only where the style mixes several
            // (with one, min() gives 0 whatever the index holds).
            int kind = 0;
            if (params.stroke_kinds > 1) {
                ivec2 texel = ivec2(floor(fract(uv) * float(size))) & (size - 1);
                kind = min(int(index_texel(offset + texel.y * size + texel.x)), params.stroke_kinds - 1);
            }
            vec2 coords = bilinear_mix(lookup_coords.texels[tap.x], lookup_coords.texels[tap.y],
                                       lookup_coords.texels[tap.z], lookup_coords.texels[tap.w], f);
            vec2 st = (coords - 0.25) * 2.0;  // stored in [0, 1], meaning [-0.5, 1.5]
            vec3 stroke = single_stroke(st, kind);
            float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
            vec3 factor = vec3(1.0);
            if (dark) {
                factor = has_flag(FLAG_SHADES_OF_BASE) ? vec3(mix(1.0, params.dark_shade, coverage))
                                                        : mix(vec3(1.0), params.ink, vec3(1.0) - stroke);
            }
            drawn = vec4(factor, light ? coverage : 0.0);
        }
    }
    return drawn;
}

// Every application over one parametrization (uv, across rates as surface_uvs gives them).
vec3 lookup_layer(vec2 uv, vec2 rate, vec3 surface, vec3 light_color, float intensity, float highlight) {
    bool dark = has_flag(FLAG_DARK_STROKES);
    bool light = has_flag(FLAG_LIGHT_STROKES);
    int texture_size = params.texture_size;
    int levels = params.level_count;
    // Strokes run along the texture's u: each application takes its level of detail from
    // the rate across its strokes, v's for an unswapped one, u's for a swapped one.
    // With supersampling, the level of the output pixel (footprint_scale times the render pixel's).
    float lod_plain = across_lod(rate.x * params.footprint_scale, float(texture_size), levels);
    float lod_swapped = across_lod(rate.y * params.footprint_scale, float(texture_size), levels);
    vec3 color = surface;
    for (int k = 0; k < params.application_count; ++k) {
        float start = params.app_interval[k].x;
        float end = params.app_interval[k].y;
        if ((dark && intensity < end) || (light && highlight > 1.0 - end)) {
            vec4 transform = params.app_transform[k];
            bool swap = transform.z > 0.5;
            vec2 uv_k = swap ? uv.yx : uv;
            vec2 offset = transform.xy;
            float lod = swap ? lod_swapped : lod_plain;
            // Below level 0 (magnified) the levels are level 0 at 2, 4, ... times the frequency.
            int level0 = int(floor(lod));
            int level1 = min(level0 + 1, levels - 1);
            float t = lod - float(level0);
            int stored0 = max(level0, 0);
            vec4 fine = level_stroke(level_uv(uv_k, offset, level0), stored0, texture_size >> stored0, intensity,
                                     highlight, start, end);
            // At a whole level of detail (or past the coarsest level) t is exactly 0 and mix()
            // returns `fine` exactly: the coarse level is not read.
            vec4 mixed = fine;
            if (t != 0.0) {
                int stored1 = max(level1, 0);
                vec4 coarse = level_stroke(level_uv(uv_k, offset, level1), stored1, texture_size >> stored1,
                                           intensity, highlight, start, end);
                mixed = mix(fine, coarse, t);
            }
            color = mix(color * mixed.rgb, light_color, mixed.a);
        }
    }
    return color;
}

#define STROKE_DERIV false
vec3 stroke_layer(vec2 uv, vec2 rate, vec4 deriv, vec3 surface, vec3 light_color, float intensity, float highlight) {
    return lookup_layer(uv, rate, surface, light_color, intensity, highlight);
}
#include "include/stroke_main.glsl"
