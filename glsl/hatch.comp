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
// ANTIALIAS = true replaces the hard step by a ramp as wide as the screen-space change of
// (threshold - intensity) over one pixel (after Freudenberg et al. 2002): the threshold's
// change is measured by sampling the stroke texture again at uv + dUV/dx and uv + dUV/dy
// (forward differences along the G-buffer's derivatives, same filter); the intensity's is
// left out (it changes over tens of pixels, the threshold over one or two).
// Twin: vkhatch/reference/hatching.py.
#include "generated/hatch.glsl"
#include "include/lighting.glsl"
#include "include/surface_light.glsl"
#include "include/level_sampling.glsl"
#include "include/stroke_sampling.glsl"

bool has_flag(int flag) { return (params.flags & flag) != 0; }

// How much of a stroke a pixel gets: the hard step x > 0, or with a width w > 0 the ramp
// clamp(x / w + 0.5, 0, 1) (written out: a NaN x gets nothing, as in the hard step).
float stroke_weight(float x, float w) {
    if (!(w > 0.0)) return x > 0.0 ? 1.0 : 0.0;
    float r = x / w + 0.5;
    return r > 0.0 ? min(r, 1.0) : 0.0;
}

vec4 filtered_stroke(vec2 uv, vec4 footprint, float lod) {
    if (FILTER == FILTER_ANISO) {
        return stroke_sample_aniso(uv, footprint.xy, footprint.z, footprint.w, params.texture_size, params.level_count);
    }
    return stroke_sample(uv, lod, params.texture_size, params.level_count);
}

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
        vec4 deriv = imageLoad(uv_deriv_image, pixel) * params.uv_scale;
        // The level of detail (and the anisotropic footprint) of the output pixel: with
        // supersampling, footprint_scale times the render pixel's.
        vec4 pixel_deriv = deriv * params.footprint_scale;
        float lod = stroke_lod(pixel_deriv, float(params.texture_size), params.level_count);
        vec4 footprint = FILTER == FILTER_ANISO
                             ? aniso_footprint(pixel_deriv, float(params.texture_size), params.level_count)
                             : vec4(0.0);
        for (int k = 0; k < params.application_count; ++k) {
            float start = params.app_interval[k].x;
            float end = params.app_interval[k].y;
            // Every threshold of this application lies in [start, end]: outside the reach
            // of both comparisons, skip the texture reads (exact, not an approximation).
            bool dark_here = dark && intensity < end;
            bool light_here = light && highlight > 1.0 - end;
            if (!dark_here && !light_here) continue;
            vec4 transform = params.app_transform[k];
            bool swap = transform.z > 0.5;
            vec2 uv_k = (swap ? uv.yx : uv) + transform.xy;
            vec4 footprint_k = vec4(swap ? footprint.yx : footprint.xy, footprint.zw);
            vec4 stroke = filtered_stroke(uv_k, footprint_k, lod);
            float threshold = start + stroke.a * (end - start);
            float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
            if (ANTIALIAS) {
                vec4 deriv_k = swap ? deriv.yxwz : deriv;  // the application's dUV/dx (xy) and dUV/dy (zw)
                float across_x = filtered_stroke(uv_k + deriv_k.xy, footprint_k, lod).a - stroke.a;
                float across_y = filtered_stroke(uv_k + deriv_k.zw, footprint_k, lod).a - stroke.a;
                float width = (abs(across_x) + abs(across_y)) * (end - start);
                vec3 factor = shades ? vec3(mix(1.0, params.dark_shade, coverage)) : stroke.rgb;
                if (dark_here) color *= mix(vec3(1.0), factor, stroke_weight(threshold - intensity, width));
                if (light_here) {
                    color = mix(color, light_color, coverage * stroke_weight(highlight - (1.0 - threshold), width));
                }
            } else {
                if (dark_here && intensity < threshold) {
                    color *= shades ? vec3(mix(1.0, params.dark_shade, coverage)) : stroke.rgb;
                }
                if (light_here && highlight > 1.0 - threshold) {
                    color = mix(color, light_color, coverage);
                }
            }
        }
    }
    imageStore(color_image, pixel, vec4(color, 1.0));
}
