// G-buffer channels as the hatching passes bind them (vkhatch/passes/base.py: CHANNEL_BINDINGS).
// base_color is bound to a 1x1 placeholder when the style does not call for it; it is then
// never read (FLAG_SURFACE_FROM_BASE and FLAG_SHADES_OF_BASE are off).
layout(binding = 0, rgba16f) uniform readonly image2D g_normal;
layout(binding = 1, rg32f) uniform readonly image2D g_uv;
layout(binding = 2, rgba16f) uniform readonly image2D g_uv_deriv;
layout(binding = 8, r32f) uniform readonly image2D g_depth;
layout(binding = 9, rgba8) uniform readonly image2D g_base_color;
layout(binding = 4, rgba8) uniform writeonly image2D out_color;
