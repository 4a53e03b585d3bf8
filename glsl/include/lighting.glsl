// Lambert lighting of a view-space normal by directional lights, plus ambient.
// Intensities are clamped to [0, 1]: the thresholds live in that range.
// Twin: vkhatch/reference/lighting.py.
#define MAX_LIGHTS 8

float lambert_intensity(vec3 n, float ambient, int light_count, vec4 lights[MAX_LIGHTS]) {
    float intensity = ambient;
    for (int i = 0; i < light_count; ++i) {
        intensity += lights[i].w * max(dot(n, lights[i].xyz), 0.0);
    }
    return clamp(intensity, 0.0, 1.0);
}
