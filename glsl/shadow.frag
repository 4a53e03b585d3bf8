#version 450
#extension GL_GOOGLE_include_directive : require
// Shadow-map pass (vkhatch/rendering/shadows.py), fragment stage of billboards, after
// glsl/gbuffer.vert with the light's view as model_view: a billboard casts from its drawing's
// coverage (meshes are drawn depth only, with no fragment stage). The layer keeps the depth.
#include "generated/gbuffer_camera.glsl"

// The vertex stage's outputs, declared whether read or not (the interfaces must match).
#include "include/raster_varyings.glsl"

void main() {
    vec2 v_uv = vec2(v_normal_u.w, v_position_v.w);  // include/raster_varyings.glsl
    vec2 texcoord = v_uv * camera.texture_transform.xy + camera.texture_transform.zw;
    if (texture(base_texture, texcoord).a < 0.5) discard;  // the cut-out drawing's silhouette
}
