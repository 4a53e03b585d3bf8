#version 450
// G-buffer raster pass, vertex stage: transform to view and clip space.

layout(std140, binding = 0) uniform Camera {
    mat4 model_view;
    mat4 projection;
    mat4 normal_matrix;  // inverse transpose of model_view (upper 3x3 used)
    vec4 material_color;
} camera;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_color;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) out vec3 v_position;
layout(location = 3) out vec4 v_color;

void main() {
    vec4 view = camera.model_view * vec4(in_position, 1.0);
    v_position = view.xyz;
    v_normal = mat3(camera.normal_matrix) * in_normal;
    v_uv = in_uv;
    v_color = in_color * camera.material_color;
    gl_Position = camera.projection * view;
}
