// The G-buffer's packed normal (twin: vkhatch/reference/packing.py): a unit view-space normal
// in two signed 16-bit normalized values, its octahedral coordinates halved, so that every
// normal lies in |x|, |y| <= 1/2 and (1, 1), which the raster pass clears to, is the
// background. load_normal / covered_at need the pass's normal_image; the raster pass uses
// pack_normal only (define OCTAHEDRAL_PACK_ONLY before including).

#ifndef OCTAHEDRAL_GLSL
#define OCTAHEDRAL_GLSL
vec2 sign_not_zero(vec2 v) { return vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0); }

// A direction's stored value (any length: the octahedral projection divides by the L1
// length): octahedral coordinates in [-1, 1], halved.
vec2 pack_normal(vec3 n) {
    vec2 p = n.xy * (0.5 / (abs(n.x) + abs(n.y) + abs(n.z)));
    return n.z < 0.0 ? (0.5 - abs(p.yx)) * sign_not_zero(p) : p;
}

// The unit vector of a stored value (of a covered pixel).
vec3 unpack_normal(vec2 e) {
    vec2 p = 2.0 * e;
    vec3 n = vec3(p, 1.0 - abs(p.x) - abs(p.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(p.yx)) * sign_not_zero(p);
    return normalize(n);
}

#ifndef OCTAHEDRAL_PACK_ONLY
// Covered: the stored x is at most 1/2 (the background reads 1).
bool covered_at(ivec2 q) { return imageLoad(normal_image, q).x < 0.75; }

// The normal channel as the passes use it: xyz the unit normal, w = coverage (1 on the mesh,
// 0 on the background, whose xyz is 0).
vec4 load_normal(ivec2 q) {
    vec2 e = imageLoad(normal_image, q).xy;
    return e.x < 0.75 ? vec4(unpack_normal(e), 1.0) : vec4(0.0);
}
#endif
#endif  // OCTAHEDRAL_GLSL
