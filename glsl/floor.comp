#version 450
#extension GL_GOOGLE_include_directive : require
// Pass-through floor for benchmarks: reads every G-buffer channel the hatching
// pass reads and writes the output image, doing no hatching. Its time is the
// cost of moving the hatching pass's data; bindings match hatch.comp.
#include "include/workgroup.glsl"

layout(binding = 0, rgba16f) uniform readonly image2D g_normal;
layout(binding = 1, rg32f) uniform readonly image2D g_uv;
layout(binding = 2, rgba16f) uniform readonly image2D g_uv_deriv;
layout(binding = 4, rgba8) uniform writeonly image2D out_color;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(out_color)))) return;
    vec4 n = imageLoad(g_normal, pixel);
    vec2 uv = imageLoad(g_uv, pixel).xy;
    vec4 d = imageLoad(g_uv_deriv, pixel);
    // Every value read reaches the output, so the compiler cannot drop a load.
    imageStore(out_color, pixel, vec4(n.xyz * 0.5 + 0.5, fract(uv.x + uv.y + d.x + d.y + d.z + d.w)));
}
