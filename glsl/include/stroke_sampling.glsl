// Trilinear sampling of a stroke texture whose mip levels were each generated
// (strokes of the same texel width on every level), written out by hand so that the
// NumPy reference (vkhatch/reference/sampling.py) can follow it operation for operation.
// The texels come from a storage buffer (every level, packed rgba8, as
// include/level_sampling.glsl lays it out; unpackUnorm4x8 gives c / 255 as a UNORM
// texelFetch does): on lavapipe (Mesa 25) that made the hatching pass about 22 % faster
// than texelFetch through the sampler. The constant FILTER picks the
// filter (FILTER_* in generated/constants.glsl, the style's `filter`): FILTER_EXACT the
// trilinear filter by hand; FILTER_HARDWARE the sampler (faster, its precision the
// driver's; magnified, below level 0, two reads of its level 0 mixed); FILTER_NEAREST the nearest texel of the nearest level; FILTER_BILINEAR
// bilinear in the nearest level; FILTER_ANISO trilinear taps along the major axis of the
// pixel's UV footprint, the level of detail from its minor axis (stroke_sample_aniso).
//
// Needs: `uniform sampler2D stroke_texture` (REPEAT, linear, all levels), the buffer
//        `stroke_texels`, `const int FILTER` and include/level_sampling.glsl (texel-buffer layout, magnified_lod, level_uv).

// One texel of the texel buffer, at `index` (level_offset + row-major index in its level), as rgba8.
vec4 texel(int index) { return unpackUnorm4x8(stroke_texels.texels[index]); }

vec4 bilinear_texels(vec2 uv, int level, int base_size) {
    int size = base_size >> level;
    int offset = level_offset(size, base_size);
    vec2 f;
    ivec4 tap = bilinear_taps(uv, size, f) + offset;
    return bilinear_mix(texel(tap.x), texel(tap.y), texel(tap.z), texel(tap.w), f);
}

vec4 nearest_texel(vec2 uv, int level, int base_size) {
    int size = base_size >> level;
    ivec2 i = ivec2(floor(fract(uv) * float(size))) & (size - 1);
    return texel(level_offset(size, base_size) + i.y * size + i.x);
}

// The level nearest to `lod` (which lies in [-MAGNIFY_LEVELS, level_count - 1]).
int nearest_level(float lod) { return int(floor(lod + 0.5)); }

// One level (below 0: level 0 at a multiple of the frequency, level_uv) read by the filter
// of one level: bilinear (FILTER_EXACT, FILTER_BILINEAR, FILTER_ANISO's taps), the nearest
// texel, or the sampler's level (FILTER_HARDWARE).
vec4 level_sample(vec2 uv, vec2 offset, int level, int base_size) {
    vec2 at = level_uv(uv, offset, level);
    int stored = max(level, 0);
    if (FILTER == FILTER_HARDWARE) return textureLod(stroke_texture, at, float(stored));
    if (FILTER == FILTER_NEAREST) return nearest_texel(at, stored, base_size);
    return bilinear_texels(at, stored, base_size);
}

// The style's filter (all but FILTER_ANISO) at texture coordinate uv plus an application's
// offset (level_uv), level of detail lod in [-MAGNIFY_LEVELS, level_count - 1].
vec4 stroke_sample(vec2 uv, vec2 offset, float lod, int base_size, int level_count) {
    if (FILTER == FILTER_HARDWARE && lod >= 0.0) {
        return textureLod(stroke_texture, uv + offset, lod);
    }
    if (FILTER == FILTER_NEAREST || FILTER == FILTER_BILINEAR) {
        return level_sample(uv, offset, nearest_level(lod), base_size);
    }
    int level0 = int(floor(lod));
    int level1 = min(level0 + 1, level_count - 1);
    float t = lod - float(level0);
    vec4 fine = level_sample(uv, offset, level0, base_size);
    // At a whole level of detail (or past the coarsest level) t is exactly 0 and mix()
    // returns `fine` exactly: the coarse level's reads can be skipped.
    if (t == 0.0) return fine;
    vec4 coarse = level_sample(uv, offset, level1, base_size);
    return mix(fine, coarse, t);
}

// The anisotropic footprint of one pixel from its scaled UV derivatives: xy the major axis
// (in UV units), z the number of taps along it (ceil(major / minor), at most
// MAX_ANISO_TAPS), w the level of detail of max(minor, major / MAX_ANISO_TAPS).
// Non-finite derivatives: one tap, at stroke_lod's level.
vec4 aniso_footprint(vec4 d, float texture_size, int level_count) {
    float along_x = length(d.xy) * texture_size;
    float along_y = length(d.zw) * texture_size;
    if (isnan(along_x) || isnan(along_y)) return vec4(0.0, 0.0, 1.0, 0.0);
    float major = max(along_x, along_y);
    float minor = min(along_x, along_y);
    if (isinf(major)) return vec4(0.0, 0.0, 1.0, float(level_count - 1));
    float taps = minor > 0.0 ? min(ceil(major / minor), float(MAX_ANISO_TAPS)) : (major > 0.0 ? float(MAX_ANISO_TAPS) : 1.0);
    float lod = magnified_lod(max(minor, major / float(MAX_ANISO_TAPS)), level_count);
    return vec4(along_x >= along_y ? d.xy : d.zw, taps, lod);
}

// `taps` trilinear samples spread evenly over the major axis (centred on uv), averaged.
vec4 stroke_sample_aniso(vec2 uv, vec2 offset, vec2 axis, float taps, float lod, int base_size, int level_count) {
    vec4 sum = vec4(0.0);
    int n = int(taps);
    for (int i = 0; i < n; ++i) {
        float s = (float(i) + 0.5) / taps - 0.5;
        sum += stroke_sample(uv + axis * s, offset, lod, base_size, level_count);
    }
    return sum / taps;
}
