// Cast shadows: how much of light i reaches a view-space point, from its shadow-map layers
// (vkhatch/rendering/shadows.py renders them; vkhatch/model/shadows.py states the bias and
// its bounds). A layer stores the nearest caster's depth (d / far, or a point light's
// perspective depth, turned back into d / far here); the receiver at depth d_r is lit by a tap whose
// occluder depth d_o satisfies d_r - bias <= d_o, with the slope-scaled bias
//   bias = unit * (SHADOW_BIAS_CONSTANT + (r + 0.5) sqrt(2) * min(tan theta, SHADOW_MAX_BIAS_TAN)),
// and the visibility is the lit fraction of the (2r+1)^2 taps around the receiver's texel
// (percentage-closer filtering). A point outside every layer, beyond far or not finite is lit.
// Needs the SHADOWS and SHADOW_RADIUS constants, the shadow_map sampler2DArray and the Params
// members shadow_size, shadow_view, shadow_frame, shadow_unit.
// Twin: vkhatch/reference/shadows.py (ray casting against the same triangles).

// The receiver's geometric normal (view space, toward the camera), from the positions of its
// neighbours in x and y: on each axis the next pixel, or the previous one, whichever first has
// a shading normal within 25 degrees of the pixel's (so not across a silhouette or a crease);
// 0 where it cannot be told. A shading normal interpolated across a sharp edge can lean far toward the
// light from the face it lies on: the bias's slope takes the steeper of the two.
// Needs view_position (include/lighting.glsl), normal_image and load_depth (include/depth.glsl).
vec3 shadow_receiver_normal = vec3(0.0);
ivec2 shadow_receiver_pixel = ivec2(-1);  // set by light_pixel: the pixel being lit
ivec2 shadow_receiver_size = ivec2(0);
bool shadow_receiver_found = true;  // light_surface called without light_pixel: the shading normal alone

void shadow_receiver(vec3 p, vec3 n) {
    ivec2 pixel = shadow_receiver_pixel;
    ivec2 size = shadow_receiver_size;
    shadow_receiver_found = true;
    vec3 axis[2];
    for (int k = 0; k < 2; ++k) {
        ivec2 step = k == 0 ? ivec2(1, 0) : ivec2(0, 1);
        axis[k] = vec3(0.0);
        for (int s = 1; s >= -1; s -= 2) {  // the next pixel; the previous one only if that one will not do
            ivec2 q = pixel + s * step;
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
            vec4 nq = load_normal(q);
            if (!(nq.w > 0.5) || !(dot(nq.xyz, n) > 0.9)) continue;
            float d = load_depth(q);
            if (!(d > 0.0)) continue;
            axis[k] = (view_position(q, size, d) - p) * float(s);
            break;
        }
    }
    vec3 g = cross(axis[0], axis[1]);
    float len = length(g);
    shadow_receiver_normal = len > 0.0 ? g / len * (dot(g, p) > 0.0 ? -1.0 : 1.0) : vec3(0.0);
}

float shadow_visibility(int first, int count, vec3 p, float n_dot_l) {
    for (int t = first; t < first + count; ++t) {
        vec3 q = (params.shadow_view[t] * vec4(p, 1.0)).xyz;
        vec4 frame = params.shadow_frame[t];
        float d = -q.z;
        vec2 uv = q.xy * frame.xy;
        float unit = params.shadow_unit[t].x;
        if (frame.w > 0.5) {  // a cube face: the one the point lies in front of
            if (!(d > 0.0) || abs(q.x) > d || abs(q.y) > d) continue;
            uv /= d;
            unit *= d * frame.z;
        }
        float depth = d * frame.z;
        if (!(depth >= 0.0 && depth <= 1.0)) return 1.0;  // beyond the layer, or NaN
        int size = params.shadow_size;
        vec2 texel = (uv * 0.5 + 0.5) * float(size);
        if (!(all(greaterThanEqual(texel, vec2(0.0))) && all(lessThan(texel, vec2(size))))) return 1.0;
        float c = clamp(n_dot_l, 1e-6, 1.0);
        float tan_theta = min(sqrt(max(1.0 - c * c, 0.0)) / c, SHADOW_MAX_BIAS_TAN);
        float near = params.shadow_unit[t].y;  // a point light's near plane over its far
        const int r = SHADOW_RADIUS;  // a specialization constant: the loops below unroll
        float slope = (float(r) + 0.5) * 1.41421356;
        float biased = depth - unit * (SHADOW_BIAS_CONSTANT + slope * tan_theta);
        ivec2 centre = ivec2(texel);
        float lit = 0.0;
        for (int dy = -r; dy <= r; ++dy) {
            for (int dx = -r; dx <= r; ++dx) {
                ivec2 tap = clamp(centre + ivec2(dx, dy), ivec2(0), ivec2(size - 1));
                float occluder = texelFetch(shadow_map, ivec3(tap, t), 0).r;
                if (frame.w > 0.5) occluder = near / (1.0 - occluder * (1.0 - near));  // perspective depth -> d / far
                if (biased <= occluder) lit += 1.0;
            }
        }
        return lit / float((2 * r + 1) * (2 * r + 1));
    }
    return 1.0;
}
