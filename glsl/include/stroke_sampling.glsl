// Trilinear sampling of a stroke texture whose mip levels were each generated
// (strokes of the same texel width on every level), written out by hand with
// texelFetch so that the NumPy reference (vkhatch/reference/sampling.py) can
// follow it operation for operation. HARDWARE_FILTER = true uses the sampler
// instead: faster on some devices, but its filtering precision is the driver's.
//
// Needs: `uniform sampler2D stroke_texture` (REPEAT, linear, all levels),
//        `const bool HARDWARE_FILTER`, and include/level_sampling.glsl.

vec4 stroke_sample(vec2 uv, float lod, int base_size, int level_count) {
    if (HARDWARE_FILTER) {
        return textureLod(stroke_texture, uv, lod);
    }
    int level0 = int(floor(lod));
    int level1 = min(level0 + 1, level_count - 1);
    float t = lod - float(level0);
    vec4 fine = bilinear_level(stroke_texture, uv, level0, base_size >> level0);
    // At a clamped level of detail (magnified, or past the coarsest level) t is exactly 0
    // and mix() returns `fine` exactly: the coarse level's reads can be skipped.
    if (t == 0.0) return fine;
    vec4 coarse = bilinear_level(stroke_texture, uv, level1, base_size >> level1);
    return mix(fine, coarse, t);
}
