#version 450
#extension GL_GOOGLE_include_directive : require
// Pass-through floor for benchmarks: reads every G-buffer channel the (fused) hatching
// pass reads and writes the picture, doing no hatching. Its time is the cost of moving
// the hatching pass's data, over the whole screen or over the covered tiles.
#include "generated/floor.glsl"  // written by tools/floor_pass.py

void main() {
    ivec2 pixel = pass_pixel();
    if (any(greaterThanEqual(pixel, imageSize(color_image)))) return;
    vec4 n = imageLoad(normal_image, pixel);
    vec2 uv = imageLoad(uv_image, pixel).xy;
    vec4 d = imageLoad(uv_deriv_image, pixel);
    float depth = texelFetch(depth_texture, pixel, 0).r;  // the stored value: no reconstruction
    // Every value read reaches the output, so the compiler cannot drop a load.
    imageStore(color_image, pixel, vec4(n.xyz * 0.5 + 0.5, fract(uv.x + uv.y + d.x + d.y + d.z + d.w + depth)));
}
