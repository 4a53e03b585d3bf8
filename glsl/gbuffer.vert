#version 450
#extension GL_GOOGLE_include_directive : require
// G-buffer raster pass, vertex stage: transform to view and clip space.
#include "generated/gbuffer_camera.glsl"
#include "generated/gbuffer_vertex.glsl"

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) out vec3 v_position;
layout(location = 3) out vec4 v_color;
layout(location = 4) out vec3 v_box;  // object-space position in box units
layout(location = 5) out vec3 v_object_normal;

void main() {
    vec4 view = camera.model_view * vec4(in_position, 1.0);
    v_position = view.xyz;
    v_normal = mat3(camera.normal_matrix) * in_normal;
    v_uv = in_uv;
    v_color = in_color * camera.material_color;
    v_box = (in_position - camera.box_frame.xyz) * camera.box_frame.w;
    v_object_normal = in_normal;
    gl_Position = camera.projection * view;
}
