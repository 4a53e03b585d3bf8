// main() of both hatching schemes (hatch.comp, lookup_hatch.comp): light the pixel, take the
// surface and light-stroke colours, and blend the strokes of each layer of the style's
// parametrization (surface_uv.glsl), weighted. Needs, from the including shader:
//   vec3 stroke_layer(vec2 uv, vec2 rate, vec4 deriv, vec3 surface, vec3 light_color,
//                     float intensity, float highlight)  the scheme's strokes of one layer
//   STROKE_DERIV  whether stroke_layer reads the mesh UVs' derivatives (else they are 0)

void main() {
    ivec2 pixel = pass_pixel();
    ivec2 size = imageSize(color_image);
    if (any(greaterThanEqual(pixel, size)) || !pass_in_group(pixel)) return;

    vec3 color = params.paper;
    float intensity, highlight;
    if (surface_light(pixel, size, intensity, highlight)) {
        vec3 surface = has_flag(FLAG_SURFACE_FROM_BASE) ? imageLoad(base_color_image, pixel).rgb : params.paper;
        vec3 light_color = has_flag(FLAG_SHADES_OF_BASE) ? mix(surface, vec3(1.0), params.light_shade)
                                                          : params.highlight;
        vec4 deriv = STROKE_DERIV ? imageLoad(uv_deriv_image, pixel) * params.uv_scale : vec4(0.0);
        vec2 uv[3], rate[3];
        float weight[3];
        int count = surface_uvs(pixel, uv, rate, weight);
        color = vec3(0.0);
        for (int i = 0; i < count; ++i) {
            if (weight[i] == 0.0) continue;  // a projection of weight 0 adds nothing: skip its reads
            color += weight[i] * stroke_layer(uv[i], rate[i], deriv, surface, light_color, intensity, highlight);
        }
    }
    imageStore(color_image, pixel, vec4(color, 1.0));
}
