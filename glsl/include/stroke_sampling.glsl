// Trilinear sampling of a stroke texture whose mip levels were each generated
// (strokes of the same texel width on every level), written out by hand with
// texelFetch so that the NumPy reference (vkhatch/reference/sampling.py) can
// follow it operation for operation. HARDWARE_FILTER = true uses the sampler
// instead: faster on some devices, but its filtering precision is the driver's.
//
// Needs: `uniform sampler2D stroke_texture` (REPEAT, linear, all levels),
//        `const bool HARDWARE_FILTER`.

// Level of detail from the UV derivatives of one pixel, in level-0 texels.
float stroke_lod(vec4 uv_deriv, float texture_size, int level_count) {
    vec4 d = uv_deriv * texture_size;
    float rho = max(length(d.xy), length(d.zw));
    return clamp(log2(rho), 0.0, float(level_count - 1));
}

vec4 stroke_texel(ivec2 p, int level, int size) {
    return texelFetch(stroke_texture, p & (size - 1), level);
}

vec4 stroke_bilinear(vec2 uv, int level, int base_size) {
    int size = base_size >> level;
    vec2 p = fract(uv) * float(size) - 0.5;
    vec2 cell = floor(p);
    vec2 f = p - cell;
    ivec2 i = ivec2(cell);
    vec4 a = stroke_texel(i, level, size);
    vec4 b = stroke_texel(i + ivec2(1, 0), level, size);
    vec4 c = stroke_texel(i + ivec2(0, 1), level, size);
    vec4 d = stroke_texel(i + ivec2(1, 1), level, size);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

vec4 stroke_sample(vec2 uv, float lod, int base_size, int level_count) {
    if (HARDWARE_FILTER) {
        return textureLod(stroke_texture, uv, lod);
    }
    int level0 = int(floor(lod));
    int level1 = min(level0 + 1, level_count - 1);
    float t = lod - float(level0);
    return mix(stroke_bilinear(uv, level0, base_size), stroke_bilinear(uv, level1, base_size), t);
}
