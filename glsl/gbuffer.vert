#version 450
#extension GL_GOOGLE_include_directive : require
// G-buffer raster pass, vertex stage: transform to view and clip space.
#include "generated/gbuffer_camera.glsl"
#include "generated/gbuffer_vertex.glsl"

// The fragment stages' inputs: include/raster_varyings.glsl (the UVs in the w of the first two).
layout(location = 0) out vec4 v_normal_u;
layout(location = 1) out vec4 v_position_v;
layout(location = 2) out vec4 v_color;
layout(location = 3) out vec3 v_box;  // object-space position in box units
layout(location = 4) out vec3 v_object_normal;

void main() {
    vec4 view = camera.model_view * vec4(in_position, 1.0);
    v_normal_u = vec4(mat3(camera.normal_matrix) * in_normal, in_uv.x);
    v_position_v = vec4(view.xyz, in_uv.y);
    v_color = in_color * camera.material_color;
    v_box = (in_position - camera.box_frame.xyz) * camera.box_frame.w;
    v_object_normal = in_normal;
    gl_Position = camera.projection * view;
}
