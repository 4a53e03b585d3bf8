#version 450
#extension GL_GOOGLE_include_directive : require
// Thresholding pass (Buchin & Walther, "Our Thresholding Scheme" and "Hatching With
// Specular Highlights").
// One prioritized stroke texture (ink in rgb, threshold in alpha) is applied N times
// with translated / swapped coordinates; application k owns the intensity interval
// [start_k, end_k]. A dark stroke of threshold t is drawn where
//     intensity < start_k + t * (end_k - start_k),
// a light stroke (same texture, threshold one minus the dark one) where
//     highlight > 1 - (start_k + t * (end_k - start_k)).
// Twin: vkhatch/reference/hatching.py.
#include "generated/hatch.glsl"
#include "include/lighting.glsl"
#include "include/surface_light.glsl"
#include "include/level_sampling.glsl"
#include "include/stroke_sampling.glsl"

bool has_flag(int flag) { return (params.flags & flag) != 0; }

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(color_image);
    if (any(greaterThanEqual(pixel, size)) || !pass_in_group(pixel)) return;

    vec3 color = params.paper;
    float intensity, highlight;
    if (surface_light(pixel, size, intensity, highlight)) {
        vec3 surface = has_flag(FLAG_SURFACE_FROM_BASE) ? imageLoad(base_color_image, pixel).rgb : params.paper;
        bool shades = has_flag(FLAG_SHADES_OF_BASE);
        vec3 light_color = shades ? mix(surface, vec3(1.0), params.light_shade) : params.highlight;
        bool dark = has_flag(FLAG_DARK_STROKES);
        bool light = has_flag(FLAG_LIGHT_STROKES);
        color = surface;

        // Reduced to one repeat before the offsets are added: float32 keeps the pattern at large UVs.
        vec2 uv = fract(imageLoad(uv_image, pixel).xy * params.uv_scale);
        // Swapping and translating the coordinates keeps the derivative lengths,
        // so one level of detail serves every application.
        float lod = stroke_lod(imageLoad(uv_deriv_image, pixel) * params.uv_scale, float(params.texture_size),
                               params.level_count);
        for (int k = 0; k < params.application_count; ++k) {
            float start = params.app_interval[k].x;
            float end = params.app_interval[k].y;
            // Every threshold of this application lies in [start, end]: outside the reach
            // of both comparisons, skip the texture reads (exact, not an approximation).
            bool dark_here = dark && intensity < end;
            bool light_here = light && highlight > 1.0 - end;
            if (!dark_here && !light_here) continue;
            vec4 transform = params.app_transform[k];
            vec2 uv_k = (transform.z > 0.5 ? uv.yx : uv) + transform.xy;
            vec4 stroke = stroke_sample(uv_k, lod, params.texture_size, params.level_count);
            float threshold = start + stroke.a * (end - start);
            float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
            if (dark_here && intensity < threshold) {
                color *= shades ? vec3(mix(1.0, params.dark_shade, coverage)) : stroke.rgb;
            }
            if (light_here && highlight > 1.0 - threshold) {
                color = mix(color, light_color, coverage);
            }
        }
    }
    imageStore(color_image, pixel, vec4(color, 1.0));
}
