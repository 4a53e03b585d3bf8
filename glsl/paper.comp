#version 450
#extension GL_GOOGLE_include_directive : require
// Paper pass: tiles that hold no mesh pixel get the paper colour, and nothing else runs
// there. Twin: vkhatch/reference/tiles.py (paper_tiles).
#include "generated/paper.glsl"

void main() {
    ivec2 pixel = pass_pixel();
    if (any(greaterThanEqual(pixel, imageSize(color_image)))) return;
    imageStore(color_image, pixel, vec4(params.paper, 1.0));
}
