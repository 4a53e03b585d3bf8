#version 450
#extension GL_GOOGLE_include_directive : require
// Brush pass (Buchin & Walther, "Stroke Colors & Pointillism"): uni-coloured strokes.
// Each texel of the offset brush texture stores its offset to its stroke's anchor, so every
// pixel of a stroke reads the base colour at the same point:
//     offset = (offset_texture(Tex * scale).xy - 0.5) * offset_scale / scale
//     newTex = Tex + offset
// The lookup takes the nearest texel of the nearest level (offsets are never filtered: the
// mean of two strokes' offsets points to neither anchor) and continues its offset linearly
// inside the stroke, as bilinear filtering would there. Drawn in place over the picture.
// See vkhatch/passes/brush.py. Twin: vkhatch/reference/brush.py.
#include "generated/brush.glsl"
#include "include/octahedral.glsl"
#include "include/lighting.glsl"
#include "include/level_sampling.glsl"
#include "include/value_noise.glsl"

// Offset of a level's first texel in brush_texels (levels are stored one after another).
int level_base(int level) {
    int base = 0;
    for (int l = 0; l < level; ++l) {
        int s = params.texture_size >> l;
        base += s * s;
    }
    return base;
}

int wrap(int i, int n) { return i < 0 ? i + n : (i >= n ? i - n : i); }

// The mesh's own texture at uv, bilinear and wrapping, written out with texelFetch so that the
// twin follows the same arithmetic; times the material colour.
vec3 mesh_color(vec2 uv) {
    ivec2 size = textureSize(mesh_texture, 0);
    vec2 p = fract(uv) * vec2(size) - 0.5;
    vec2 cell = floor(p);
    vec2 f = p - cell;
    ivec2 i = ivec2(cell);
    int x0 = wrap(i.x, size.x), x1 = wrap(i.x + 1, size.x);
    int y0 = wrap(i.y, size.y), y1 = wrap(i.y + 1, size.y);
    vec3 a = texelFetch(mesh_texture, ivec2(x0, y0), 0).rgb;
    vec3 b = texelFetch(mesh_texture, ivec2(x1, y0), 0).rgb;
    vec3 c = texelFetch(mesh_texture, ivec2(x0, y1), 0).rgb;
    vec3 d = texelFetch(mesh_texture, ivec2(x1, y1), 0).rgb;
    return params.material * mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

bool on_mesh(ivec2 q, ivec2 size) {
    return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, size)) && covered_at(q);
}

bool first_in_rows(ivec2 a, ivec2 b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }

// The step from q toward the pixel of newTex, J(q)^-1 (newTex - uv(q)), J the UV derivatives
// at q; false where J is degenerate or the step reaches too far.
bool step_toward(ivec2 q, vec2 new_tex, out vec2 dp) {
    vec4 d = imageLoad(uv_deriv_image, q);
    float det = d.x * d.w - d.z * d.y;
    dp = vec2(0.0);
    if (abs(det) < 1e-30) return false;
    vec2 o = new_tex - imageLoad(uv_image, q).xy;
    dp = vec2(d.w * o.x - d.z * o.y, d.x * o.y - d.y * o.x) / det;
    return max(abs(dp.x), abs(dp.y)) <= params.max_reach;
}

// The pixel of a stroke's anchor: the pixel whose UV is nearest to newTex, by Newton steps
// on the G-buffer from the pixel itself. Every pixel of a stroke converges to the same pixel
// (one step suffices where the UVs are affine in screen space). Near the border of pixels
// several may settle (each by its own derivatives): then, of the 2x2 around the anchor, the
// one whose own step is shortest, ties by row order; two pixels stepping to each other: the
// first in row order.
// The pixel itself where a step is degenerate, reaches too far, leaves the image or the
// mesh, or the steps do not settle (the anchor is hidden or out of view).
ivec2 anchor_pixel(ivec2 pixel, ivec2 size, vec2 new_tex) {
    ivec2 q = pixel;
    ivec2 previous = ivec2(-1);
    for (int k = 0; k < ANCHOR_STEPS; ++k) {
        vec2 dp;
        if (!step_toward(q, new_tex, dp)) return pixel;
        ivec2 step = ivec2(floor(dp + 0.5));
        if (step == ivec2(0)) {
            // Settled. Pixels near the anchor may settle too (each by its own derivatives):
            // of the 2x2 pixels around the anchor, the settling one with the shortest own
            // step, ties by row order.
            ivec2 block = q + ivec2(floor(dp));
            ivec2 best = q;
            float shortest = max(abs(dp.x), abs(dp.y));
            for (int j = 0; j < 4; ++j) {
                ivec2 b = block + ivec2(j & 1, j >> 1);
                vec2 db;
                if (b == q || !on_mesh(b, size) || !step_toward(b, new_tex, db)) continue;
                if (ivec2(floor(db + 0.5)) != ivec2(0)) continue;
                float length = max(abs(db.x), abs(db.y));
                if (length < shortest || (length == shortest && first_in_rows(b, best))) {
                    best = b;
                    shortest = length;
                }
            }
            return best;
        }
        if (q + step == previous) return first_in_rows(q, previous) ? q : previous;
        previous = q;
        q += step;
        if (!on_mesh(q, size)) return pixel;
    }
    return pixel;
}

vec2 lit_at(ivec2 q, ivec2 size) {
    vec3 n = load_normal(q).xyz;
    float depth = load_depth(q);
    return light_pixel(q, size, n, depth);
}

vec3 shade(vec3 base, vec2 lit) {
    return clamp(clamp(base, 0.0, 1.0) * mix(1.0, lit.x, params.light) + params.light * lit.y, 0.0, 1.0);
}

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(color_image);
    if (any(greaterThanEqual(pixel, size)) || !pass_in_group(pixel)) return;
    if (!covered_at(pixel)) return;

    vec2 uv = imageLoad(uv_image, pixel).xy;
    vec4 deriv = imageLoad(uv_deriv_image, pixel);
    int levels = params.level_count;
    float lod = stroke_lod(deriv * params.scale, float(params.texture_size), levels);
    int level = min(int(floor(lod + 0.5)), levels - 1);  // the nearest level: never two mixed
    int s = params.texture_size >> level;
    vec2 f = fract(uv * params.scale);
    ivec2 texel = ivec2(floor(f * float(s))) & (s - 1);
    vec4 brush = brush_texels.texels[level_base(level) + texel.y * s + texel.x];

    vec3 paint;
    bool painted = false;
    if (brush.a > 0.5) {
        vec2 centre = (vec2(texel) + 0.5) / float(s);
        vec2 lookup = brush.xy - (f - centre) / params.offset_scale;  // continued linearly inside the stroke
        vec2 offset = (lookup - 0.5) * params.offset_scale / params.scale;
        vec2 new_tex = uv + offset;
        // The anchor's pixel only where it is read: screen colours, light or tone.
        bool at_anchor = params.source == SOURCE_SCREEN || params.light > 0.0 || params.tone != 0;
        ivec2 anchor = at_anchor ? anchor_pixel(pixel, size, new_tex) : pixel;
        vec2 lit = at_anchor ? lit_at(anchor, size) : vec2(1.0, 0.0);
        if (params.tone == 0 || lit.x < brush.b) {
            vec3 base = params.source == SOURCE_SCREEN ? imageLoad(base_color_image, anchor).rgb : mesh_color(new_tex);
            if (params.jitter > 0.0) {  // by the anchor's level-0 texel: the same on every level
                vec2 a = fract(centre + (brush.xy - 0.5) * params.offset_scale);
                ivec2 j = ivec2(floor(a * float(params.texture_size))) & (params.texture_size - 1);
                vec3 noise = vec3(lattice_value(j), lattice_value(j + ivec2(7717, 3371)),
                                  lattice_value(j + ivec2(15434, 6742)));
                base += params.jitter * (noise - 0.5);
            }
            paint = shade(base, lit);
            painted = true;
        }
    }
    if (!painted) {
        if (params.ground == 0) return;  // the paper (or the hatching) shows between strokes
        vec3 base = params.source == SOURCE_SCREEN ? imageLoad(base_color_image, pixel).rgb : mesh_color(uv);
        paint = shade(base, lit_at(pixel, size));
    }
    vec3 color = params.over != 0 ? paint * imageLoad(color_image, pixel).rgb : paint;
    imageStore(color_image, pixel, vec4(color, 1.0));
}
