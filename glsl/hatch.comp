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
    if (any(greaterThanEqual(pixel, size))) return;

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
        // The two levels around the level of detail are thresholded each on its own and
        // the results mixed (as the lookup pass does): a stroke only the finer level holds
        // fades out; mixing its threshold with the paper's 0 before thresholding would thin
        // it and lighten the tone between levels (by up to 0.1, issue 11).
        int level0 = int(floor(lod));
        int level1 = min(level0 + 1, params.level_count - 1);
        float t = lod - float(level0);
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
            vec3 factor[2];
            float cover[2];
            for (int j = 0; j < 2; ++j) {
                // At a whole level of detail t is exactly 0: the coarser level is not read.
                if (j == 1 && t == 0.0) {
                    factor[1] = factor[0];
                    cover[1] = cover[0];
                    break;
                }
                vec4 stroke = stroke_sample(uv_k, float(j == 0 ? level0 : level1), params.texture_size,
                                            params.level_count);
                float threshold = start + stroke.a * (end - start);
                float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
                factor[j] = vec3(1.0);
                if (dark_here && intensity < threshold) {
                    factor[j] = shades ? vec3(mix(1.0, params.dark_shade, coverage)) : stroke.rgb;
                }
                cover[j] = light_here && highlight > 1.0 - threshold ? coverage : 0.0;
            }
            color = mix(color * mix(factor[0], factor[1], t), light_color, mix(cover[0], cover[1], t));
        }
    }
    imageStore(color_image, pixel, vec4(color, 1.0));
}
