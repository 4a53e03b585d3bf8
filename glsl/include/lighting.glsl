// Blinn-Phong lighting of a view-space surface point by directional and point lights.
//   intensity = clamp(ambient + sum_i I_i a_i max(n.l_i, 0), 0, 1)       -> dark strokes
//   highlight = clamp(specular * sum_i I_i a_i max(n.h_i, 0)^shininess, 0, 1)  -> light strokes
// where a_i = 1 / (1 + d^2 / range^2) for point lights with a range, else 1, and the
// specular term counts only where n.l_i > 0. Values outside [0, 1] are clamped, never wrapped.
// A NaN n.l or n.h (a broken normal, a pixel at depth 0 or infinity), or a NaN term (a light
// of strength 0 times an infinite n.l), adds nothing.
// A light that casts shadows (its b.z = first shadow-map layer + 1, b.w = its layers) has its
// diffuse and specular terms scaled by its visibility (include/shadows.glsl) where SHADOWS.
// Needs a Params block with the LightingParams members (vkhatch/passes/params.py) and the
// SPECULAR and SHADOWS specialization constants.
// Twin: vkhatch/reference/lighting.py.

// View-space position of a pixel's surface from its linear depth.
vec3 view_position(ivec2 pixel, ivec2 size, float depth) {
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
    return vec3(ndc.x * params.view_tan.x * depth, -ndc.y * params.view_tan.y * depth, -depth);
}

#include "depth.glsl"
#include "shadows.glsl"

vec2 light_surface(vec3 n, vec3 p) {
    vec3 to_eye = normalize(-p);
    float diffuse = 0.0;
    float specular = 0.0;
    for (int i = 0; i < params.light_count; ++i) {
        vec4 a = params.lights[2 * i];
        vec4 b = params.lights[2 * i + 1];
        vec3 l = a.xyz;
        float strength = a.w;
        if (b.x > 0.5) {  // point light
            vec3 to_light = a.xyz - p;
            float d2 = dot(to_light, to_light);
            l = to_light * inversesqrt(d2);
            strength /= 1.0 + d2 * b.y;
        }
        float n_dot_l = dot(n, l);
        if (!(n_dot_l > 0.0)) continue;  // unlit, or NaN (a broken normal or position): no light
        if (SHADOWS && b.z > 0.5) {  // SHADOWS false: the code is left out
            // The bias's slope: the steeper of the shading and the geometric normal's.
            if (!shadow_receiver_found) shadow_receiver(p, n);  // once per pixel, where a casting light reaches
            float slope_cos = shadow_receiver_normal == vec3(0.0) ? n_dot_l : min(n_dot_l, dot(shadow_receiver_normal, l));
            strength *= shadow_visibility(int(b.z) - 1, int(b.w), p, slope_cos);
        }
        float lit = strength * n_dot_l;  // NaN for a light of strength 0 on an infinite n.l
        if (lit > 0.0) diffuse += lit;
        if (SPECULAR && params.specular > 0.0) {  // SPECULAR false: the code is left out
            vec3 h = normalize(l + to_eye);
            float n_dot_h = dot(n, h);  // NaN where the position is not finite (depth 0 or inf)
            float shine = strength * pow(n_dot_h, params.shininess);
            if (n_dot_h > 0.0 && shine > 0.0) specular += shine;
        }
    }
    return vec2(clamp(params.ambient + diffuse, 0.0, 1.0), clamp(params.specular * specular, 0.0, 1.0));
}

// The lit surface of a pixel from its normal and linear depth (where a casting light reaches
// it, its receiver's geometric normal is found from the neighbouring pixels).
vec2 light_pixel(ivec2 pixel, ivec2 size, vec3 n, float depth) {
    vec3 p = view_position(pixel, size, depth);
    if (SHADOWS) {  // where the receiver's geometric normal is looked for, if a casting light reaches it
        shadow_receiver_pixel = pixel;
        shadow_receiver_size = size;
        shadow_receiver_found = false;
    }
    return light_surface(n, p);
}
