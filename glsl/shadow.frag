#version 450
#extension GL_GOOGLE_include_directive : require
// Shadow-map pass (vkhatch/rendering/shadows.py), fragment stage, after glsl/gbuffer.vert with
// the light's view as model_view: one layer of the shadow map stores 1 - d / far, d the
// distance from the light's near plane (directional) or along the cube face's axis (point),
// 1 / far in camera.billboard.z; cleared to 0 (nothing there). Compiled twice
// (tools/build_shaders.py): with BILLBOARD, a billboard casts from its drawing's coverage.
#include "generated/gbuffer_camera.glsl"

// The vertex stage's outputs, declared whether read or not (the interfaces must match).
layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 2) in vec3 v_position;
layout(location = 3) in vec4 v_color;
layout(location = 4) in vec3 v_box;
layout(location = 5) in vec3 v_object_normal;

layout(location = 0) out float out_depth;

void main() {
#ifdef BILLBOARD
    vec2 texcoord = v_uv * camera.texture_transform.xy + camera.texture_transform.zw;
    if (texture(base_texture, texcoord).a < 0.5) discard;  // the cut-out drawing's silhouette
#endif
    out_depth = 1.0 - (-v_position.z) * camera.billboard.z;
}
