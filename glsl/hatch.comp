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
// ANTIALIAS = true replaces the hard step by a ramp as wide as the screen-space change of
// (threshold - intensity) over one pixel (after Freudenberg et al. 2002): the threshold's
// change is measured by sampling the stroke texture again at uv + dUV/dx and uv + dUV/dy
// (forward differences along the G-buffer's derivatives, same filter); the intensity's is
// left out (it changes over tens of pixels, the threshold over one or two).
// Twin: vkhatch/reference/hatching.py.
#include "generated/hatch.glsl"
#include "include/octahedral.glsl"
#include "include/lighting.glsl"
#include "include/surface_light.glsl"
#include "include/level_sampling.glsl"
#include "include/stroke_sampling.glsl"
#include "include/surface_uv.glsl"

bool has_flag(int flag) { return (params.flags & flag) != 0; }

// How much of a stroke a pixel gets: the hard step x > 0, or with a width w > 0 the ramp
// clamp(x / w + 0.5, 0, 1) (written out: a NaN x gets nothing, as in the hard step).
float stroke_weight(float x, float w) {
    if (!(w > 0.0)) return x > 0.0 ? 1.0 : 0.0;
    float r = x / w + 0.5;
    return r > 0.0 ? min(r, 1.0) : 0.0;
}

// What a dark stroke multiplies the colour by: the stroke's ink, or a darker shade of the
// surface as dark as the stroke's coverage.
vec3 dark_factor(vec4 stroke, float coverage, bool shades) {
    return shades ? vec3(mix(1.0, params.dark_shade, coverage)) : stroke.rgb;
}

// The style's filter at uv plus an application's offset (include/level_sampling.glsl: level_uv).
vec4 filtered_stroke(vec2 uv, vec2 offset, vec4 footprint, float lod) {
    if (FILTER == FILTER_ANISO) {
        return stroke_sample_aniso(uv, offset, footprint.xy, footprint.z, footprint.w, params.texture_size,
                                   params.level_count);
    }
    return stroke_sample(uv, offset, lod, params.texture_size, params.level_count);
}

// One application with the hard step and a trilinear filter (exact or hardware): the two
// levels around the level of detail are thresholded each on its own and the results mixed
// (as the lookup pass does). A stroke only the finer level holds fades out; thresholding one
// trilinear sample mixed its threshold with the paper's 0 and lightened the tone between
// whole levels by up to 0.06. Below level 0 (magnified) the levels are level 0 at 2, 4, ...
// times the frequency (include/level_sampling.glsl: level_uv), mixed the same way.
vec3 two_level_step(vec3 color, vec2 uv_k, vec2 offset, float lod, float start, float end, bool dark_here, bool light_here,
                    bool shades, vec3 light_color, float intensity, float highlight) {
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
        vec4 stroke = stroke_sample(uv_k, offset, float(j == 0 ? level0 : level1), params.texture_size,
                                    params.level_count);
        float threshold = start + stroke.a * (end - start);
        float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
        factor[j] = vec3(1.0);
        if (dark_here && intensity < threshold) {
            factor[j] = dark_factor(stroke, coverage, shades);
        }
        cover[j] = light_here && highlight > 1.0 - threshold ? coverage : 0.0;
    }
    return mix(color * mix(factor[0], factor[1], t), light_color, mix(cover[0], cover[1], t));
}

// Every application over one parametrization (uv, across rates as surface_uvs gives them).
// deriv: the pixel's scaled dUV/dx (xy) and dUV/dy (zw), read only for the aniso filter and
// the smooth step (both need the mesh's UVs: the style refuses them with box or triplanar).
vec3 hatch_layer(vec2 uv, vec2 rate, vec4 deriv, vec3 surface, vec3 light_color, float intensity, float highlight) {
    bool shades = has_flag(FLAG_SHADES_OF_BASE);
    bool dark = has_flag(FLAG_DARK_STROKES);
    bool light = has_flag(FLAG_LIGHT_STROKES);
    // Strokes run along the texture's u: each application takes its level of detail from
    // the rate across its strokes, v's for an unswapped one, u's for a swapped one; with
    // supersampling, that of the output pixel (footprint_scale times the render pixel's).
    float lod_plain = across_lod(rate.x * params.footprint_scale, float(params.texture_size), params.level_count);
    float lod_swapped = across_lod(rate.y * params.footprint_scale, float(params.texture_size), params.level_count);
    vec4 footprint = FILTER == FILTER_ANISO
                         ? aniso_footprint(deriv * params.footprint_scale, float(params.texture_size), params.level_count)
                         : vec4(0.0);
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
        // The application's coordinates before its offset (added where a level is read: level_uv).
        vec2 uv_k = swap ? uv.yx : uv;
        vec2 offset = transform.xy;
        float lod = swap ? lod_swapped : lod_plain;
        if (!ANTIALIAS && (FILTER == FILTER_EXACT || FILTER == FILTER_HARDWARE)) {
            color = two_level_step(color, uv_k, offset, lod, start, end, dark_here, light_here, shades, light_color,
                                   intensity, highlight);
            continue;
        }
        vec4 footprint_k = vec4(swap ? footprint.yx : footprint.xy, footprint.zw);
        vec4 stroke = filtered_stroke(uv_k, offset, footprint_k, lod);
        float threshold = start + stroke.a * (end - start);
        float coverage = 1.0 - (stroke.r + stroke.g + stroke.b) / 3.0;
        if (ANTIALIAS) {
            vec4 deriv_k = swap ? deriv.yxwz : deriv;  // the application's dUV/dx (xy) and dUV/dy (zw)
            float across_x = filtered_stroke(uv_k + deriv_k.xy, offset, footprint_k, lod).a - stroke.a;
            float across_y = filtered_stroke(uv_k + deriv_k.zw, offset, footprint_k, lod).a - stroke.a;
            float width = (abs(across_x) + abs(across_y)) * (end - start);
            vec3 factor = dark_factor(stroke, coverage, shades);
            if (dark_here) color *= mix(vec3(1.0), factor, stroke_weight(threshold - intensity, width));
            if (light_here) {
                color = mix(color, light_color, coverage * stroke_weight(highlight - (1.0 - threshold), width));
            }
        } else {
            if (dark_here && intensity < threshold) {
                color *= dark_factor(stroke, coverage, shades);
            }
            if (light_here && highlight > 1.0 - threshold) {
                color = mix(color, light_color, coverage);
            }
        }
    }
    return color;
}

// The aniso filter and the smooth step read the mesh UVs' derivatives (UV_MESH only).
#define STROKE_DERIV (UV_MODE == UV_MESH && (FILTER == FILTER_ANISO || ANTIALIAS))
#define stroke_layer hatch_layer
#include "include/stroke_main.glsl"
