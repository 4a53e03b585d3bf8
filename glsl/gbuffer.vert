#version 450
// G-buffer raster pass, vertex stage: transform to view and clip space.

layout(std140, binding = 0) uniform Camera {
    mat4 model_view;
    mat4 projection;
    mat4 normal_matrix;  // inverse transpose of model_view (upper 3x3 used)
} camera;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) out vec3 v_position;

void main() {
    vec4 view = camera.model_view * vec4(in_position, 1.0);
    v_position = view.xyz;
    v_normal = mat3(camera.normal_matrix) * in_normal;
    v_uv = in_uv;
    gl_Position = camera.projection * view;
}
