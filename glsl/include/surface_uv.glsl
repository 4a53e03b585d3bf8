// The surface parametrizations of one pixel that the hatching passes draw with (docs/styles.md,
// "Parametrizations"; twin: vkhatch/reference/surface_uv.py), by the style's `uv`:
//   UV_MESH       the uv channel (the mesh's UVs; the box projection for meshes without):
//                 one parametrization of weight 1.
//   UV_BOX        the object-space position projected along the dominant axis of the
//                 object-space normal: one, of weight 1.
//                 (object_position.xyz: position in box units, .w: the normal's x;
//                 object_rate.xyz: its gradient lengths, .w: the normal's y; the weights
//                 need only squares, n_z^2 = 1 - n_x^2 - n_y^2.)
//   UV_TRIPLANAR  all three axis projections, weighted by n_a^4 / sum_b n_b^4 (continuous
//                 in the normal, summing to one): seamless where the normal is continuous;
//                 a weight below TRIPLANAR_CUTOFF of the sum is 0 (and the rest renormalized).
// Projection along axis a keeps the two other coordinates in axis order: x -> (y, z),
// y -> (x, z), z -> (x, y), so each projection has its own stroke directions.
// Per parametrization: uv (reduced to one repeat), rate.x / rate.y = the screen-space rate
// of v / of u in repeats per pixel (what an unswapped / swapped application's level of
// detail is chosen from, include/level_sampling.glsl: across_lod), and its weight.
// Needs: const int UV_MODE, params.uv_scale and the uv, uv_deriv, object_position and
//        object_rate images.
// UV_MESH, UV_BOX, UV_TRIPLANAR: glsl/generated/constants.glsl (vkhatch.model.style.UV_MODES).

// The projection along `axis` of the position p (and of its per-axis rates r).
vec2 projected(vec3 p, int axis) { return axis == 0 ? p.yz : (axis == 1 ? p.xz : p.xy); }

// The axis of the largest squared normal component (ties: the first).
int dominant_axis(vec3 n2) {
    if (n2.x >= n2.y && n2.x >= n2.z) return 0;
    return n2.y >= n2.z ? 1 : 2;
}

int surface_uvs(ivec2 pixel, out vec2 uv[3], out vec2 rate[3], out float weight[3]) {
    float scale = params.uv_scale;
    if (UV_MODE == UV_MESH) {
        // Reduced to one repeat before the offsets are added: float32 keeps the pattern at large UVs.
        uv[0] = fract(imageLoad(uv_image, pixel).xy * scale);
        vec4 d = imageLoad(uv_deriv_image, pixel) * scale;
        rate[0] = vec2(length(d.yw), length(d.xz));
        weight[0] = 1.0;
        return 1;
    }
    vec4 position = imageLoad(object_position_image, pixel);
    vec4 rates = imageLoad(object_rate_image, pixel);
    vec3 p = position.xyz * scale;
    vec3 r = rates.xyz * scale;
    vec2 nxy = vec2(position.w, rates.w);
    vec3 n2 = vec3(nxy * nxy, 0.0);
    float z2 = 1.0 - n2.x - n2.y;
    n2.z = z2 > 0.0 ? z2 : 0.0;  // written out: max() of a NaN is undefined
    if (UV_MODE == UV_BOX) {
        int axis = dominant_axis(n2);
        uv[0] = fract(projected(p, axis));
        rate[0] = projected(r, axis).yx;
        weight[0] = 1.0;
        return 1;
    }
    vec3 w = n2 * n2;
    float total = w.x + w.y + w.z;
    // A projection weighing less than TRIPLANAR_CUTOFF of the sum is left out (its reads
    // skipped), the others renormalized; where none is, the weights are as without the cutoff.
    bvec3 dropped = lessThan(w, vec3(TRIPLANAR_CUTOFF * total));
    if (any(dropped)) {
        w = mix(w, vec3(0.0), dropped);
        total = w.x + w.y + w.z;
    }
    // A zero or broken normal has no direction: all weight on the dominant axis' fallback, z.
    w = total > 0.0 ? w / total : vec3(0.0, 0.0, 1.0);
    for (int axis = 0; axis < 3; ++axis) {
        uv[axis] = fract(projected(p, axis));
        rate[axis] = projected(r, axis).yx;
        weight[axis] = w[axis];
    }
    return 3;
}
