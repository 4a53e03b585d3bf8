#ifndef DEPTH_GLSL
#define DEPTH_GLSL
// The depth channel: the G-buffer raster's reversed-Z depth attachment, sampled
// (depth_texture), turned back into linear view depth with the params' depth_terms
// (P, Q) = (1/near - 1/far, 1/far): D = 1 / (P d + Q); d == 0 (the clear value) reads as
// 0, the background; d <= -Q/P (a stored infinite or negative depth, -inf) as +inf.
// Twin: vkhatch/reference/packing.py (unpack_depth).
float load_depth(ivec2 pixel) {
    float d = texelFetch(depth_texture, pixel, 0).r;
    if (d == 0.0) return 0.0;
    return 1.0 / max(params.depth_terms.x * d + params.depth_terms.y, 0.0);
}
#endif
