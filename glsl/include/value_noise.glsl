// Value noise in [0, 1]: smoothly interpolated hashes of the integer lattice. The hash is
// integer arithmetic, so the float64 twin (vkhatch/reference/outline.py) reproduces it.
uint lattice_hash(ivec2 p) {
    uint h = uint(p.x) * 0x8da6b343u ^ uint(p.y) * 0xd8163841u;
    h ^= h >> 13;
    h *= 0x85ebca6bu;
    h ^= h >> 16;
    return h;
}

float lattice_value(ivec2 p) { return float(lattice_hash(p) & 0xffffu) / 65535.0; }

float value_noise(vec2 x) {
    vec2 cell = floor(x);
    vec2 f = x - cell;
    f = f * f * (3.0 - 2.0 * f);
    ivec2 i = ivec2(cell);
    float a = lattice_value(i);
    float b = lattice_value(i + ivec2(1, 0));
    float c = lattice_value(i + ivec2(0, 1));
    float d = lattice_value(i + ivec2(1, 1));
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}
