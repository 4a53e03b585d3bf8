// Every compute pass runs 8x8 workgroups over the image; dispatches round up,
// so each pass guards invocations that fall outside the image.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
