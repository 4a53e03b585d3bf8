#version 450
#extension GL_GOOGLE_include_directive : require
// Lighting pass: the lit surface of every covered pixel, once, for every effect that
// reads it: light_image.x = intensity (dark strokes), .y = highlight (light strokes),
// NO_SURFACE where no mesh is. Twin: vkhatch/reference/lighting.py (light_image).
#include "generated/lighting.glsl"
#include "include/octahedral.glsl"
#include "include/lighting.glsl"

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(light_image);
    if (any(greaterThanEqual(pixel, size)) || !pass_in_group(pixel)) return;

    vec4 normal = load_normal(pixel);
    vec2 lit = vec2(NO_SURFACE);
    if (normal.w > 0.5) {
        lit = light_pixel(pixel, size, normal.xyz, load_depth(pixel));
    }
    imageStore(light_image, pixel, vec4(lit, 0.0, 0.0));
}
