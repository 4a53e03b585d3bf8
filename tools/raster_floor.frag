#version 450
#extension GL_GOOGLE_include_directive : require
// The benchmark's raster floor (tools/raster_floor.py): the G-buffer raster pass's inputs
// and outputs with nothing computed between them (no derivatives, no texture, no facing
// test), so tools/bench.py can time the raster pass against what its attachments cost.
#include "generated/gbuffer_layout.glsl"

#include "include/raster_varyings.glsl"

layout(location = GBUFFER_NORMAL) out vec2 out_normal;
layout(location = GBUFFER_UV) out vec2 out_uv;
layout(location = GBUFFER_UV_DERIV) out vec4 out_uv_deriv;
layout(location = GBUFFER_BASE_COLOR) out vec4 out_base_color;
layout(location = GBUFFER_OBJECT_ID) out float out_object_id;
layout(location = GBUFFER_OBJECT_POSITION) out vec4 out_object_position;
layout(location = GBUFFER_OBJECT_RATE) out vec4 out_object_rate;

void main() {
    vec3 v_normal = v_normal_u.xyz;  // include/raster_varyings.glsl
    vec2 v_uv = vec2(v_normal_u.w, v_position_v.w);
    vec3 v_position = v_position_v.xyz;
    out_normal = v_normal.xy + v_normal.z;  // every input component read, as before the packing
    out_uv = v_uv;
    out_uv_deriv = vec4(v_uv, v_uv);
    out_base_color = v_color;
    out_object_id = 1.0;
    out_object_position = vec4(v_box, v_object_normal.x);
    out_object_rate = vec4(v_object_normal, 0.0);
}
