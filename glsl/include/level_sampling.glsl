// Bilinear, wrapping read of one mip level, written out with texelFetch so that the
// NumPy reference (vkhatch/reference/sampling.py: bilinear_level, stroke_lod) follows the same
// arithmetic. Texel (x, y) has its centre at uv = ((x + 0.5) / size, (y + 0.5) / size).
vec4 bilinear_level(sampler2D tex, vec2 uv, int level, int size) {
    vec2 p = fract(uv) * float(size) - 0.5;
    vec2 cell = floor(p);
    vec2 f = p - cell;
    ivec2 i = ivec2(cell);
    int m = size - 1;  // sizes are powers of two: wrapping is a mask
    vec4 a = texelFetch(tex, i & m, level);
    vec4 b = texelFetch(tex, (i + ivec2(1, 0)) & m, level);
    vec4 c = texelFetch(tex, (i + ivec2(0, 1)) & m, level);
    vec4 d = texelFetch(tex, (i + ivec2(1, 1)) & m, level);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// Level of detail from the UV derivatives of one pixel, in level-0 texels.
float stroke_lod(vec4 uv_deriv, float texture_size, int level_count) {
    vec4 d = uv_deriv * texture_size;
    float rho = max(length(d.xy), length(d.zw));
    return clamp(log2(rho), 0.0, float(level_count - 1));
}
