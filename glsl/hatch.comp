#version 450
#extension GL_GOOGLE_include_directive : require
// Lighting + thresholding pass (Buchin & Walther, "Our Thresholding Scheme").
// One prioritized stroke texture (ink in rgb, threshold in alpha) is applied
// N times with translated / swapped coordinates; application k owns the
// intensity interval [start_k, end_k] and darkens the paper by its stroke
// colour where  intensity < start_k + t * (end_k - start_k).
// Twin: vkhatch/reference/hatching.py.
#include "include/workgroup.glsl"
#include "include/lighting.glsl"

#define MAX_APPLICATIONS 8

layout(constant_id = 0) const bool HARDWARE_FILTER = false;

layout(binding = 0, rgba16f) uniform readonly image2D g_normal;
layout(binding = 1, rg32f) uniform readonly image2D g_uv;
layout(binding = 2, rgba16f) uniform readonly image2D g_uv_deriv;
layout(binding = 3) uniform sampler2D stroke_texture;
layout(binding = 4, rgba8) uniform writeonly image2D out_color;
layout(std140, binding = 5) uniform Params {
    vec4 paper;          // rgb: paper (background) colour
    vec4 settings;       // x: ambient, y: uv scale, z: stroke texture size (level 0), w: level count
    ivec4 counts;        // x: lights, y: applications
    vec4 lights[MAX_LIGHTS];                 // xyz: unit direction to the light (view space), w: intensity
    vec4 app_transform[MAX_APPLICATIONS];    // xy: offset, z: 1 = swap u and v
    vec4 app_interval[MAX_APPLICATIONS];     // x: start, y: end
} params;

#include "include/level_sampling.glsl"
#include "include/stroke_sampling.glsl"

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
        // Swapping and translating the coordinates keeps the derivative lengths,
        // so one level of detail serves every application.
        float lod = stroke_lod(imageLoad(g_uv_deriv, pixel) * scale, float(size), levels);
        for (int k = 0; k < params.counts.y; ++k) {
            float start = params.app_interval[k].x;
            float end = params.app_interval[k].y;
            // Every threshold of this application is <= end: at or above it nothing is
            // drawn, so skip the texture reads (exact, not an approximation).
            if (intensity >= end) continue;
            vec4 transform = params.app_transform[k];
            vec2 uv_k = (transform.z > 0.5 ? uv.yx : uv) + transform.xy;
            vec4 stroke = stroke_sample(uv_k, lod, size, levels);
            if (intensity < start + stroke.a * (end - start)) color *= stroke.rgb;
        }
    }
    imageStore(out_color, pixel, vec4(color, 1.0));
}
