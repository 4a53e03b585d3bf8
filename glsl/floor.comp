#version 450
#extension GL_GOOGLE_include_directive : require
// Pass-through floor for benchmarks: reads every G-buffer channel the hatching
// pass reads and writes the output image, doing no hatching. Its time is the
// cost of moving the hatching pass's data; bindings match hatch.comp.
#include "include/workgroup.glsl"
#include "include/gbuffer_bindings.glsl"

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(out_color)))) return;
    vec4 n = imageLoad(g_normal, pixel);
    vec2 uv = imageLoad(g_uv, pixel).xy;
    vec4 d = imageLoad(g_uv_deriv, pixel);
    float depth = imageLoad(g_depth, pixel).r;
    // Every value read reaches the output, so the compiler cannot drop a load.
    imageStore(out_color, pixel, vec4(n.xyz * 0.5 + 0.5, fract(uv.x + uv.y + d.x + d.y + d.z + d.w + depth)));
}
