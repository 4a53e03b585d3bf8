#version 450
#extension GL_GOOGLE_include_directive : require
// Resolve a supersampled picture: each pixel of `resolved` (its top-left corner, the render
// size divided by params.factor) is the mean of a factor x factor block of `color` (a box
// filter), stored as rgba8. Twin: vkhatch/reference/resolve.py.
#include "generated/resolve.glsl"

void main() {
    ivec2 pixel = pass_pixel();
    int k = params.factor;
    ivec2 size = imageSize(color_image) / k;
    if (any(greaterThanEqual(pixel, size))) return;
    vec4 sum = vec4(0.0);
    for (int y = 0; y < k; ++y) {
        for (int x = 0; x < k; ++x) {
            sum += imageLoad(color_image, pixel * k + ivec2(x, y));
        }
    }
    imageStore(resolved_image, pixel, sum / float(k * k));
}
