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
// Over a triplanar parametrization the three projections are hatched each and blended
// by their weights (include/surface_uv.glsl).
// Twin: vkhatch/reference/hatching.py.
#include "generated/hatch.glsl"
#include "include/lighting.glsl"
#include "include/surface_light.glsl"
#include "include/level_sampling.glsl"
#include "include/stroke_sampling.glsl"
#include "include/surface_uv.glsl"

bool has_flag(int flag) { return (params.flags & flag) != 0; }

// Every application over one parametrization (uv, across rates as surface_uvs gives them).
vec3 hatch_layer(vec2 uv, vec2 rate, vec3 surface, vec3 light_color, float intensity, float highlight) {
    bool shades = has_flag(FLAG_SHADES_OF_BASE);
    bool dark = has_flag(FLAG_DARK_STROKES);
    bool light = has_flag(FLAG_LIGHT_STROKES);
    // Strokes run along the texture's u: each application takes its level of detail from
    // the rate across its strokes, v's for an unswapped one, u's for a swapped one.
    float lod_plain = across_lod(rate.x, float(params.texture_size), params.level_count);
    float lod_swapped = across_lod(rate.y, float(params.texture_size), params.level_count);
    vec3 color = surface;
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
        // The two levels around the level of detail are thresholded each on its own and
        // the results mixed (as the lookup pass does): a stroke only the finer level holds
        // fades out; mixing its threshold with the paper's 0 before thresholding would thin
        // it and lighten the tone between levels (by up to 0.06, issue 11).
        float lod = swap ? lod_swapped : lod_plain;
        int level0 = int(floor(lod));
        int level1 = min(level0 + 1, params.level_count - 1);
        float t = lod - float(level0);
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
    return color;
}

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(color_image);
    if (any(greaterThanEqual(pixel, size)) || !pass_in_group(pixel)) return;

    vec3 color = params.paper;
    float intensity, highlight;
    if (surface_light(pixel, size, intensity, highlight)) {
        vec3 surface = has_flag(FLAG_SURFACE_FROM_BASE) ? imageLoad(base_color_image, pixel).rgb : params.paper;
        vec3 light_color = has_flag(FLAG_SHADES_OF_BASE) ? mix(surface, vec3(1.0), params.light_shade)
                                                          : params.highlight;
        vec2 uv[3], rate[3];
        float weight[3];
        int count = surface_uvs(pixel, uv, rate, weight);
        color = vec3(0.0);
        for (int i = 0; i < count; ++i) {
            if (weight[i] == 0.0) continue;  // a projection of weight 0 adds nothing: skip its reads
            color += weight[i] * hatch_layer(uv[i], rate[i], surface, light_color, intensity, highlight);
        }
    }
    imageStore(color_image, pixel, vec4(color, 1.0));
}
