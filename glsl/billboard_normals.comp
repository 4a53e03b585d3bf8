#version 450
#extension GL_GOOGLE_include_directive : require
// Billboard normals: a billboard's primitives evaluated analytically into its normal map
// (once per shape, at the drawing's resolution). Per texel, a ray along -z from the viewer
// at the texel centre (drawing frame: origin at the centre, y up, units of the drawing's
// height); every primitive is convex, so each boundary piece it crosses (a quadric root on
// the piece, a face or cap inside its rim) is a candidate and the largest z wins, with that
// piece's outward normal. No hit: the billboard's own normal (0, 0, 1), depth 0.
// normal_map.xyz = unit normal (drawing frame), .w = depth above the plane.
// Twin: vkhatch/reference/billboard.py (primitive_normals), written crossing for crossing.
#include "generated/billboard_normals.glsl"

const float PARALLEL = 1e-12;

float best_s;
vec3 best_n;

void offer(float s, bool valid, vec3 n) {
    if (valid && s > best_s) {
        best_s = s;
        best_n = n;
    }
}

// Roots of a s^2 + 2 b s + c = 0 (linear where |a| < PARALLEL); false if none.
bool roots(float a, float b, float c, out float s1, out float s2) {
    if (abs(a) < PARALLEL) {
        s1 = -c / (2.0 * b);
        s2 = s1;
        return abs(b) > PARALLEL;
    }
    float disc = b * b - a * c;
    float root = sqrt(max(disc, 0.0));
    s1 = (-b - root) / a;
    s2 = (-b + root) / a;
    return disc >= 0.0;
}

// An ellipsoid of semi-axes e about centre; cap_sign != 0 keeps crossings with cap_sign * y >= cap_y.
void ellipsoid(vec3 o, vec3 d, vec3 e, vec3 centre, float cap_sign, float cap_y) {
    vec3 u0 = (o - centre) / e;
    vec3 u1 = d / e;
    float s[2];
    bool valid = roots(dot(u1, u1), dot(u0, u1), dot(u0, u0) - 1.0, s[0], s[1]);
    for (int i = 0; i < 2; ++i) {
        vec3 q = o + s[i] * d;
        bool keep = cap_sign == 0.0 || cap_sign * q.y >= cap_y;
        offer(s[i], valid && keep, (q - centre) / (e * e));
    }
}

// The side of a cylinder about the local y axis, between y_min and y_max.
void side(vec3 o, vec3 d, float radius, float y_min, float y_max) {
    float a = d.x * d.x + d.z * d.z;
    float s[2];
    bool valid = roots(a, o.x * d.x + o.z * d.z, o.x * o.x + o.z * o.z - radius * radius, s[0], s[1]);
    valid = valid && a >= PARALLEL;
    for (int i = 0; i < 2; ++i) {
        vec3 q = o + s[i] * d;
        offer(s[i], valid && q.y >= y_min && q.y <= y_max, vec3(q.x, 0.0, q.z));
    }
}

// Rims of a face: 0 = a box face (|other coordinates| <= e), 1 = a disc of radius e.x about y.
bool rim(vec3 q, int axis, int kind, vec3 e) {
    if (kind == 1) return q.x * q.x + q.z * q.z <= e.x * e.x;
    int a = (axis + 1) % 3;
    int b = (axis + 2) % 3;
    return abs(q[a]) <= e[a] && abs(q[b]) <= e[b];
}

void plane(vec3 o, vec3 d, int axis, float value, float sign_, int rim_kind, vec3 e) {
    bool valid = abs(d[axis]) >= PARALLEL;
    float s = (value - o[axis]) / d[axis];
    vec3 q = o + (valid ? s : 0.0) * d;
    vec3 n = vec3(0.0);
    n[axis] = sign_;
    offer(s, valid && rim(q, axis, rim_kind, e), n);
}

void cone(vec3 o, vec3 d, float radius, float height) {
    float k2 = (radius / height) * (radius / height);
    float apex = height / 2.0;
    float y0 = apex - o.y;
    float a = d.x * d.x + d.z * d.z - k2 * d.y * d.y;
    float b = o.x * d.x + o.z * d.z + k2 * y0 * d.y;
    float c = o.x * o.x + o.z * o.z - k2 * y0 * y0;
    float s[2];
    bool valid = roots(a, b, c, s[0], s[1]);
    for (int i = 0; i < 2; ++i) {
        vec3 q = o + s[i] * d;
        float big_y = apex - q.y;
        offer(s[i], valid && big_y >= 0.0 && big_y <= height, vec3(q.x, k2 * big_y, q.z));
    }
    plane(o, d, 1, -apex, -1.0, 1, vec3(radius));
}

void main() {
    ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(billboard_normals_image);
    if (any(greaterThanEqual(texel, size))) return;
    float h = float(size.y);
    vec3 origin = vec3((float(texel.x) + 0.5 - float(size.x) / 2.0) / h, (h / 2.0 - (float(texel.y) + 0.5)) / h, 0.0);

    float depth = -1.0 / 0.0;
    vec3 normal = vec3(0.0, 0.0, 1.0);
    bool covered = false;
    for (int i = 0; i < params.count; ++i) {
        mat4 m = params.to_local[i];
        vec3 o = (m * vec4(origin, 1.0)).xyz;
        vec3 d = mat3(m) * vec3(0.0, 0.0, 1.0);
        vec3 e = params.extent[i].xyz;
        int kind = int(params.extent[i].w);
        best_s = -1.0 / 0.0;
        best_n = vec3(0.0);
        if (kind == KIND_SPHERE || kind == KIND_ELLIPSOID) {
            ellipsoid(o, d, e, vec3(0.0), 0.0, 0.0);
        } else if (kind == KIND_BOX) {
            for (int axis = 0; axis < 3; ++axis) {
                plane(o, d, axis, -e[axis], -1.0, 0, e);
                plane(o, d, axis, e[axis], 1.0, 0, e);
            }
        } else if (kind == KIND_CYLINDER) {
            side(o, d, e.x, -e.y, e.y);
            plane(o, d, 1, -e.y, -1.0, 1, e);
            plane(o, d, 1, e.y, 1.0, 1, e);
        } else if (kind == KIND_CAPSULE) {
            side(o, d, e.x, -e.y, e.y);
            ellipsoid(o, d, vec3(e.x), vec3(0.0, -e.y, 0.0), -1.0, e.y);
            ellipsoid(o, d, vec3(e.x), vec3(0.0, e.y, 0.0), 1.0, e.y);
        } else if (kind == KIND_CONE) {
            cone(o, d, e.x, e.y);
        }
        if (best_s > depth) {
            depth = best_s;
            normal = transpose(mat3(m)) * best_n;  // local -> drawing frame (m's rotation is orthonormal)
            covered = true;
        }
    }
    vec4 result = covered ? vec4(normalize(normal), depth) : vec4(0.0, 0.0, 1.0, 0.0);
    imageStore(billboard_normals_image, texel, result);
}
