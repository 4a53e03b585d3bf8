// Texel buffers: the stroke passes read their textures from storage buffers (on lavapipe a
// buffer load costs less than a texelFetch through a sampler: the threshold pass ran about
// 22 % faster), every mip level one after another, level 0 first, each row-major
// (vkhatch/passes/stroke.py: level_texels).

// Index of the first texel of the level of edge `size` (the texels of the finer levels:
// base^2 + base^2 / 4 + ... = 4/3 (base^2 - size^2)).
int level_offset(int size, int base_size) { return (base_size * base_size - size * size) / 3 * 4; }

// A bilinear, wrapping read of one level of edge `size` (a power of two) at uv, so that the
// NumPy reference (vkhatch/reference/sampling.py: bilinear_level, stroke_lod) follows the same
// arithmetic: the four texels' row-major indices within the level (x, y: the lower row, left
// and right; z, w: the upper row) and, in f, the weights. Texel (x, y) has its centre at
// uv = ((x + 0.5) / size, (y + 0.5) / size).
ivec4 bilinear_taps(vec2 uv, int size, out vec2 f) {
    vec2 p = fract(uv) * float(size) - 0.5;
    vec2 cell = floor(p);
    f = p - cell;
    ivec2 i = ivec2(cell);
    int m = size - 1;  // sizes are powers of two: wrapping is a mask
    ivec2 lo = i & m;
    ivec2 hi = (i + ivec2(1)) & m;
    return ivec4(lo.y * size + lo.x, lo.y * size + hi.x, hi.y * size + lo.x, hi.y * size + hi.x);
}

// The four texels of bilinear_taps mixed by its weights.
vec4 bilinear_mix(vec4 a, vec4 b, vec4 c, vec4 d, vec2 f) { return mix(mix(a, b, f.x), mix(c, d, f.x), f.y); }
vec2 bilinear_mix(vec2 a, vec2 b, vec2 c, vec2 d, vec2 f) { return mix(mix(a, b, f.x), mix(c, d, f.x), f.y); }

// Level of detail from a footprint of `texels` level-0 texels per pixel.
// NaN (broken derivatives) and -inf (zero ones, log2(0)) pick level 0, +inf the coarsest
// level: written out, since max() and clamp() of a NaN are undefined.
float footprint_lod(float texels, int level_count) {
    if (isnan(texels)) return 0.0;
    float lod = log2(texels);
    if (!(lod > 0.0)) return 0.0;
    return min(lod, float(level_count - 1));
}

// Level of detail from the UV derivatives of one pixel, in level-0 texels: the largest
// (the brush pass, whose footprints are round).
float stroke_lod(vec4 uv_deriv, float texture_size, int level_count) {
    vec4 d = uv_deriv * texture_size;
    float along_x = length(d.xy);
    float along_y = length(d.zw);
    if (isnan(along_x) || isnan(along_y)) return 0.0;  // max() of a NaN is undefined: say it
    return footprint_lod(max(along_x, along_y), level_count);
}

// Level of detail from a footprint of `texels` level-0 texels per pixel, continued below
// level 0 for the hatching passes (magnified: a texel covers several pixels), down to
// -MAGNIFY_LEVELS: level -k is level 0 at 2^k times the frequency (level_uv), so a stroke
// keeps its width in pixels however close the surface comes, as fractal dithering
// (Johansen 2025) adds levels of dots. NaN, zero (log2: -inf) and footprints under
// DEGENERATE_FOOTPRINT (rounding noise where the coordinate across the strokes is constant
// over a face, not a magnification) pick level 0, as footprint_lod does.
float magnified_lod(float texels, int level_count) {
    if (!(texels >= DEGENERATE_FOOTPRINT)) return 0.0;
    float lod = log2(texels);
    return clamp(lod, -float(MAGNIFY_LEVELS), float(level_count - 1));
}

// Where level `level` (of a hatching pass: below 0 allowed) is read for texture coordinate
// uv and an application's offset: levels 0 and up at uv + offset, level -k (k > 0) is level
// 0 read at uv * 2^k + offset (ldexp: exact; the offset after the scaling, so layers stay
// apart by theirs). It reads stored level max(level, 0).
vec2 level_uv(vec2 uv, vec2 offset, int level) { return (level < 0 ? ldexp(uv, ivec2(-level)) : uv) + offset; }

// Level of detail of a hatching application from the rate of change on screen of the
// texture coordinate *across* its strokes (strokes run along the stroke texture's u, so
// across is v; for a swapped application it is the surface's u): `rate` = the length of
// that coordinate's screen gradient, in texture repeats per pixel. A stroke then keeps
// its on-screen width however the UVs stretch along it; its length follows the stretch.
// Below level 0 it continues (magnified_lod).
float across_lod(float rate, float texture_size, int level_count) {
    return magnified_lod(rate * texture_size, level_count);
}
