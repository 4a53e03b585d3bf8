// G-buffer channels: the fragment-shader output location of each channel.
// Must match vkhatch/gbuffer.py (CHANNELS).
#define GBUFFER_NORMAL 0    // rgba16f: view-space unit normal (facing the camera), w = coverage (1 on the mesh)
#define GBUFFER_UV 1        // rg32f:   surface UV as the mesh gives it
#define GBUFFER_UV_DERIV 2  // rgba16f: dUV/dx (xy) and dUV/dy (zw), per pixel
#define GBUFFER_DEPTH 3     // r32f:    linear view depth (distance in front of the camera), 0 = background
#define GBUFFER_BASE_COLOR 4  // rgba8:  material colour x vertex colour x texture
