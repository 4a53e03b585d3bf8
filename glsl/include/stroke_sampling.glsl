// Trilinear sampling of a stroke texture whose mip levels were each generated
// (strokes of the same texel width on every level), written out by hand so that the
// NumPy reference (vkhatch/reference/sampling.py) can follow it operation for operation.
// The texels come from a storage buffer (every level, packed rgba8; unpackUnorm4x8 gives
// c / 255 as a UNORM texelFetch does): on lavapipe (Mesa 25) that made the hatching pass
// about 22 % faster than texelFetch through the sampler. HARDWARE_FILTER = true uses the
// sampler instead: faster still, but its filtering precision is the driver's.
//
// Needs: `uniform sampler2D stroke_texture` (REPEAT, linear, all levels), the buffer
//        `stroke_texels` and `const bool HARDWARE_FILTER`.

// One texel of level `level` (size `size`) from the texel buffer: every level's texels,
// level 0 first, each row-major, as packed rgba8.
vec4 texel(ivec2 p, int level, int size, int base_size) {
    int offset = (base_size * base_size - size * size) / 3 * 4;  // texels of the finer levels
    return unpackUnorm4x8(stroke_texels.texels[offset + p.y * size + p.x]);
}

vec4 bilinear_texels(vec2 uv, int level, int base_size) {
    int size = base_size >> level;
    vec2 p = fract(uv) * float(size) - 0.5;
    vec2 cell = floor(p);
    vec2 f = p - cell;
    ivec2 i = ivec2(cell);
    int m = size - 1;
    vec4 a = texel(i & m, level, size, base_size);
    vec4 b = texel((i + ivec2(1, 0)) & m, level, size, base_size);
    vec4 c = texel((i + ivec2(0, 1)) & m, level, size, base_size);
    vec4 d = texel((i + ivec2(1, 1)) & m, level, size, base_size);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

vec4 stroke_sample(vec2 uv, float lod, int base_size, int level_count) {
    if (HARDWARE_FILTER) {
        return textureLod(stroke_texture, uv, lod);
    }
    int level0 = int(floor(lod));
    int level1 = min(level0 + 1, level_count - 1);
    float t = lod - float(level0);
    vec4 fine = bilinear_texels(uv, level0, base_size);
    // At a clamped level of detail (magnified, or past the coarsest level) t is exactly 0
    // and mix() returns `fine` exactly: the coarse level's reads can be skipped.
    if (t == 0.0) return fine;
    vec4 coarse = bilinear_texels(uv, level1, base_size);
    return mix(fine, coarse, t);
}
