#version 450
#extension GL_GOOGLE_include_directive : require
// Lighting + thresholding pass (Buchin & Walther, "Our Thresholding Scheme" and
// "Hatching With Specular Highlights").
// One prioritized stroke texture (ink in rgb, threshold in alpha) is applied N times
// with translated / swapped coordinates; application k owns the intensity interval
// [start_k, end_k]. A dark stroke of threshold t is drawn where
//     intensity < start_k + t * (end_k - start_k),
// a light stroke (same texture, threshold one minus the dark one) where
//     highlight > 1 - (start_k + t * (end_k - start_k)).
// Twin: vkhatch/reference/hatching.py.
#include "include/workgroup.glsl"
#include "include/params.glsl"
#include "include/lighting.glsl"
#include "include/level_sampling.glsl"
#include "include/gbuffer_bindings.glsl"

layout(constant_id = 0) const bool HARDWARE_FILTER = false;
layout(binding = 3) uniform sampler2D stroke_texture;

#include "include/stroke_sampling.glsl"

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(out_color);
    if (any(greaterThanEqual(pixel, size))) return;

    vec4 normal = imageLoad(g_normal, pixel);
    vec3 color = params.paper.rgb;
    if (normal.w > 0.5) {
        vec3 position = view_position(pixel, size, imageLoad(g_depth, pixel).r);
        vec2 lit = light_surface(normal.xyz, position);
        float intensity = lit.x;
        float highlight = lit.y;
        vec3 surface = has_flag(FLAG_SURFACE_FROM_BASE) ? imageLoad(g_base_color, pixel).rgb : params.paper.rgb;
        bool shades = has_flag(FLAG_SHADES_OF_BASE);
        vec3 light_color = shades ? mix(surface, vec3(1.0), params.material.w) : params.highlight.rgb;
        bool dark = has_flag(FLAG_DARK_STROKES);
        bool light = has_flag(FLAG_LIGHT_STROKES);
        color = surface;

        float scale = params.settings.y;
        int texture_size = int(params.settings.z);
        int levels = int(params.settings.w);
        vec2 uv = imageLoad(g_uv, pixel).xy * scale;
        // Swapping and translating the coordinates keeps the derivative lengths,
        // so one level of detail serves every application.
        float lod = stroke_lod(imageLoad(g_uv_deriv, pixel) * scale, float(texture_size), levels);
        for (int k = 0; k < params.counts.y; ++k) {
            float start = params.app_interval[k].x;
            float end = params.app_interval[k].y;
            // Every threshold of this application lies in [start, end]: outside the reach
            // of both comparisons, skip the texture reads (exact, not an approximation).
            bool dark_here = dark && intensity < end;
            bool light_here = light && highlight > 1.0 - end;
            if (!dark_here && !light_here) continue;
            vec4 transform = params.app_transform[k];
            vec2 uv_k = (transform.z > 0.5 ? uv.yx : uv) + transform.xy;
            vec4 stroke = stroke_sample(uv_k, lod, texture_size, levels);
            float threshold = start + stroke.a * (end - start);
            float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
            if (dark_here && intensity < threshold) {
                color *= shades ? vec3(mix(1.0, params.material.z, coverage)) : stroke.rgb;
            }
            if (light_here && highlight > 1.0 - threshold) {
                color = mix(color, light_color, coverage);
            }
        }
    }
    imageStore(out_color, pixel, vec4(color, 1.0));
}
