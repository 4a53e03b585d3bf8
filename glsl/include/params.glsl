// The Params block both hatching passes read (vkhatch/passes/params.py packs it).
#define MAX_LIGHTS 8
#define MAX_APPLICATIONS 8

#define FLAG_SURFACE_FROM_BASE 1  // surface tone = the G-buffer's base colour (else paper)
#define FLAG_SHADES_OF_BASE 2     // dark / light strokes = darker / lighter shades of the surface tone
#define FLAG_DARK_STROKES 4       // strokes where intensity falls below a threshold
#define FLAG_LIGHT_STROKES 8      // strokes where the highlight rises above one minus a threshold

layout(std140, binding = 5) uniform Params {
    vec4 paper;          // rgb: the page off the mesh, and the surface tone unless taken from base colour
    vec4 settings;       // x: ambient, y: uv scale, z: stroke texture size (level 0), w: level count
    ivec4 counts;        // x: lights, y: applications, z: single-stroke kinds, w: FLAG_* bits
    vec4 material;       // x: specular strength, y: shininess, z: dark shade, w: light shade
    vec4 highlight;      // rgb: colour of light strokes (unless shades of base)
    vec4 view;           // xy: tan of half the field of view in x and y (positions from depth)
    vec4 ink;            // rgb: ink of single strokes (stroke-lookup pass)
    vec4 lights[2 * MAX_LIGHTS];             // per light: (xyz, intensity), (kind, 1/range^2, 0, 0)
    vec4 app_transform[MAX_APPLICATIONS];    // xy: offset, z: 1 = swap u and v
    vec4 app_interval[MAX_APPLICATIONS];     // x: start, y: end
} params;

bool has_flag(int flag) { return (params.counts.w & flag) != 0; }
