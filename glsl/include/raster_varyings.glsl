// What glsl/gbuffer.vert passes to the raster pass's fragment stages (gbuffer.frag,
// shadow.frag, tools/raster_floor.frag). The mesh UVs ride in the w of the normal and the
// view position, so every plan interpolates two vec4s where it would three vectors: lavapipe
// sets up each varying of each triangle, and a 1M-triangle mesh rasterized 0.89x as fast as
// with a vec3, a vec2 and a vec3 (docs/benchmarks.md, "Big meshes"). Unpacked at the top of
// main() into v_normal, v_uv and v_position.
layout(location = 0) in vec4 v_normal_u;    // view-space normal (xyz), u (w)
layout(location = 1) in vec4 v_position_v;  // view-space position (xyz), v (w)
layout(location = 2) in vec4 v_color;
layout(location = 3) in vec3 v_box;           // object-space position in box units
layout(location = 4) in vec3 v_object_normal;
