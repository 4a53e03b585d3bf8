#version 450
#extension GL_GOOGLE_include_directive : require
// G-buffer raster pass, fragment stage: one output per channel. The render pass
// attaches only the channels the planned compute passes read; the rest are unused.
// Compiled twice (tools/build_shaders.py): for meshes, and with BILLBOARD defined for
// billboards (gbuffer_billboard.frag.spv), the only ones that discard and write their own
// depth: a shader writing gl_FragDepth turns off the early depth test for all it draws.
// WRITES_<CHANNEL> (specialization constants, generated/gbuffer_layout.glsl) say which
// channels the render pass attaches: what no attached channel needs is not computed. The
// depth channel is the depth attachment (reversed-Z, vkhatch/model/depth.py): only billboards
// write their own (gl_FragDepth).
#include "generated/gbuffer_layout.glsl"
#include "generated/gbuffer_camera.glsl"
#define OCTAHEDRAL_PACK_ONLY
#include "include/octahedral.glsl"

#include "include/raster_varyings.glsl"

layout(location = GBUFFER_NORMAL) out vec2 out_normal;  // packed: include/octahedral.glsl
layout(location = GBUFFER_UV) out vec2 out_uv;
layout(location = GBUFFER_UV_DERIV) out vec4 out_uv_deriv;
layout(location = GBUFFER_BASE_COLOR) out vec4 out_base_color;
layout(location = GBUFFER_OBJECT_ID) out float out_object_id;
layout(location = GBUFFER_OBJECT_POSITION) out vec4 out_object_position;
layout(location = GBUFFER_OBJECT_RATE) out vec4 out_object_rate;

// v scaled by a power of two to a largest component in [0.5, 1): exactly, so only signs of
// products of such vectors are kept, without the float32 overflow or underflow of a product
// of three view-space lengths (a scene 1e13 or 1e-13 units across).
vec3 unit_scaled(vec3 v) {
    int e;
    frexp(max(max(abs(v.x), abs(v.y)), abs(v.z)), e);
    return ldexp(v, ivec3(-e));
}

void main() {
    vec3 v_normal = v_normal_u.xyz;  // include/raster_varyings.glsl
    vec2 v_uv = vec2(v_normal_u.w, v_position_v.w);
    vec3 v_position = v_position_v.xyz;
    // Meshes come with either winding: orient the shading normal to the side of the
    // triangle that faces the camera (the geometric normal from position derivatives).
    vec3 geometric = unit_scaled(cross(unit_scaled(dFdx(v_position)), unit_scaled(dFdy(v_position))));
    vec3 to_camera = unit_scaled(-v_position);
    if (dot(geometric, to_camera) < 0.0) geometric = -geometric;
    // Not normalized: only signs of dot products with it are taken, and pack_normal divides
    // by its L1 length anyway.
    vec3 n = v_normal;
    if (dot(n, geometric) < 0.0) n = -n;

    vec2 texcoord = v_uv * camera.texture_transform.xy + camera.texture_transform.zw;
    vec4 base = vec4(1.0);
#ifndef BILLBOARD
    if (WRITES_BASE_COLOR) base = v_color * texture(base_texture, texcoord);
#endif
    float depth = -v_position.z;
#ifdef BILLBOARD
    {
        base = v_color * texture(base_texture, texcoord);
        // A billboard (vkhatch/model/billboard.py): its drawing's coverage cuts the quad out, and
        // its normal map (drawing frame: x right, y up, z out of the drawing) turns with it
        // to view space; seen from behind, the map is mirrored through the quad's plane.
        if (base.a < 0.5) discard;
        vec4 mapped = texture(normal_texture, texcoord);
        vec3 front = mat3(camera.normal_matrix) * vec3(0.0, 0.0, 1.0);
        if (dot(front, to_camera) < 0.0) mapped.z = -mapped.z;
        n = normalize(mat3(camera.normal_matrix) * mapped.xyz);
        depth -= mapped.w * camera.billboard.y;  // the shape's height above the quad, toward the viewer
        base.a = 1.0;
        // The depth test at the shape's surface, not at the quad's plane: the point of the view
        // ray at that depth, projected (a mesh through the bulge is hidden where it is behind it).
        vec4 clip = camera.projection * vec4(v_position * (depth / -v_position.z), 1.0);
        gl_FragDepth = clamp(clip.z / clip.w, 0.0, 1.0);
    }
#endif

    if (WRITES_NORMAL) out_normal = pack_normal(n);
    if (WRITES_UV) out_uv = v_uv;
    // Compute shaders have no implicit derivatives: the hatching pass picks its
    // stroke-texture mip level from these.
    if (WRITES_UV_DERIV) out_uv_deriv = vec4(dFdx(v_uv), dFdy(v_uv));
    if (WRITES_BASE_COLOR) out_base_color = base;
    if (WRITES_OBJECT_ID) out_object_id = camera.object_id;
    if (WRITES_OBJECT_POSITION || WRITES_OBJECT_RATE) {
        // Box and triplanar parametrizations (include/surface_uv.glsl): the position in box
        // units, the screen-space rate of each of its coordinates, and the object-space normal's
        // x and y (a normal interpolated to zero has no direction: 0, 0 reads as along z).
        float normal_length = length(v_object_normal);
        vec3 object_normal = normal_length > 0.0 ? v_object_normal / normal_length : vec3(0.0);
        vec3 dx = dFdx(v_box);
        vec3 dy = dFdy(v_box);
        out_object_position = vec4(v_box, object_normal.x);
        out_object_rate = vec4(sqrt(dx * dx + dy * dy), object_normal.y);
    }
}
