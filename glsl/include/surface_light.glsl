// A hatching pass's lit surface at one pixel: from the lighting pass's image, or, in the
// fused variant (FUSED_LIGHTING), lit here from the normal and depth channels.
// False where no mesh is. Needs include/lighting.glsl and the hatching passes' bindings.
bool surface_light(ivec2 pixel, ivec2 size, out float intensity, out float highlight) {
    if (FUSED_LIGHTING) {
        vec4 normal = load_normal(pixel);
        if (normal.w <= 0.5) return false;
        vec2 lit = light_pixel(pixel, size, normal.xyz, load_depth(pixel));
        intensity = lit.x;
        highlight = lit.y;
        return true;
    }
    vec2 lit = imageLoad(light_image, pixel).xy;
    intensity = lit.x;
    highlight = lit.y;
    return lit.x != NO_SURFACE;
}
