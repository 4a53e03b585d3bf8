// A float as an unsigned integer of the same order (negative below positive), so that
// atomicMin / < on the integers order the floats; a NaN of either sign lands at an end.
uint ordered_float(float x) {
    uint bits = floatBitsToUint(x);
    return (bits & 0x80000000u) != 0u ? ~bits : bits | 0x80000000u;
}
