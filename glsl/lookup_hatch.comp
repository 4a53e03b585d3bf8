#version 450
#extension GL_GOOGLE_include_directive : require
// Stroke-lookup pass (Buchin & Walther, "Varying The Line Style").
// A stroke-lookup texture holds, per texel, lookup coordinates (r, g) into a
// single-stroke texture, the stroke's threshold (b) and a stencil (a); an index
// texture says which single stroke each stroke uses. The look of the strokes is
// data: switching single strokes restyles the picture without new geometry.
// Application k owns [start_k, end_k] as in the thresholding pass.
//
// Each of the two mip levels around the pixel's level of detail is evaluated on
// its own (stencil, threshold, single-stroke read) and the two results are mixed,
// so strokes that exist only on the finer level fade out instead of cutting off.
// Twin: vkhatch/reference/lookup.py.
#include "include/workgroup.glsl"
#include "include/lighting.glsl"
#include "include/level_sampling.glsl"

#define MAX_APPLICATIONS 8
#define STENCIL_MIN 0.99  // the seed's a > 0.99: only texels whose four neighbours are all stroke

layout(binding = 0, rgba16f) uniform readonly image2D g_normal;
layout(binding = 1, rg32f) uniform readonly image2D g_uv;
layout(binding = 2, rgba16f) uniform readonly image2D g_uv_deriv;
layout(binding = 3) uniform sampler2D lookup_texture;    // rgba32f, all levels
layout(binding = 4, rgba8) uniform writeonly image2D out_color;
layout(std140, binding = 5) uniform Params {
    vec4 paper;          // rgb: paper colour
    vec4 settings;       // x: ambient, y: uv scale, z: lookup texture size (level 0), w: level count
    ivec4 counts;        // x: lights, y: applications, z: single-stroke kinds
    vec4 ink;            // rgb: ink colour of the single strokes
    vec4 lights[MAX_LIGHTS];
    vec4 app_transform[MAX_APPLICATIONS];    // xy: offset, z: 1 = swap u and v
    vec4 app_interval[MAX_APPLICATIONS];     // x: start, y: end
} params;
layout(binding = 6) uniform usampler2D index_texture;     // r8ui, all levels
layout(binding = 7) uniform sampler2DArray single_strokes; // rgba8, one layer per kind

// A single stroke read bilinearly at lookup (s, t); white (no ink) outside [0, 1]^2.
vec3 single_stroke(vec2 st, int kind) {
    ivec2 size = textureSize(single_strokes, 0).xy;
    vec2 p = st * vec2(size) - 0.5;
    vec2 cell = floor(p);
    vec2 f = p - cell;
    ivec2 i = ivec2(cell);
    vec3 texel[4];
    for (int k = 0; k < 4; ++k) {
        ivec2 q = i + ivec2(k & 1, k >> 1);
        bool inside = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, size));
        texel[k] = inside ? texelFetch(single_strokes, ivec3(q, kind), 0).rgb : vec3(1.0);
    }
    return mix(mix(texel[0], texel[1], f.x), mix(texel[2], texel[3], f.x), f.y);
}

// The colour one application contributes at one level: 1 where it draws nothing.
vec3 level_stroke(vec2 uv, int level, int size, float intensity, float start, float end) {
    vec4 lookup = bilinear_level(lookup_texture, uv, level, size);
    if (lookup.a <= STENCIL_MIN) return vec3(1.0);
    if (!(intensity < start + lookup.b * (end - start))) return vec3(1.0);
    ivec2 texel = ivec2(floor(fract(uv) * float(size))) & (size - 1);
    int kind = min(int(texelFetch(index_texture, texel, level).r), params.counts.z - 1);
    vec2 st = (lookup.rg - 0.25) * 2.0;  // stored in [0, 1], meaning [-0.5, 1.5]
    vec3 stroke = single_stroke(st, kind);
    return mix(vec3(1.0), params.ink.rgb, 1.0 - stroke);
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(out_color)))) return;

    vec4 normal = imageLoad(g_normal, pixel);
    vec3 color = params.paper.rgb;
    if (normal.w > 0.5) {
        float intensity = lambert_intensity(normal.xyz, params.settings.x, params.counts.x, params.lights);
        float scale = params.settings.y;
        int size = int(params.settings.z);
        int levels = int(params.settings.w);
        vec2 uv = imageLoad(g_uv, pixel).xy * scale;
        float lod = stroke_lod(imageLoad(g_uv_deriv, pixel) * scale, float(size), levels);
        int level0 = int(floor(lod));
        int level1 = min(level0 + 1, levels - 1);
        float t = lod - float(level0);
        for (int k = 0; k < params.counts.y; ++k) {
            float start = params.app_interval[k].x;
            float end = params.app_interval[k].y;
            if (intensity >= end) continue;  // no threshold exceeds end: nothing to draw
            vec4 transform = params.app_transform[k];
            vec2 uv_k = (transform.z > 0.5 ? uv.yx : uv) + transform.xy;
            vec3 fine = level_stroke(uv_k, level0, size >> level0, intensity, start, end);
            vec3 coarse = level_stroke(uv_k, level1, size >> level1, intensity, start, end);
            color *= mix(fine, coarse, t);
        }
    }
    imageStore(out_color, pixel, vec4(color, 1.0));
}
