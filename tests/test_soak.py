"""Soak: a long-running renderer's memory stays flat (tools/soak.py runs thousands of frames).

Resident memory is measured after a warm-up (first frames fill caches and allocator pools),
then over SOAK_FRAMES relit frames and SOAK_RASTER_FRAMES re-rasterized ones. The bound,
MAX_GROWTH_MB, is about 1/20 of what Mesa 22.3.6's lavapipe leaked over the same frames with
the renderer before the frame graph (measured: +272 KiB per relit frame, +447 KiB per
rasterized one at 320x180; this test failed there, as an expected failure). Since the frame
graph, neither driver leaks: Mesa 25.0.7 +0.0 to +0.05 KiB per frame, Mesa 22.3.6 +0.07 KiB.
"""

from __future__ import annotations

import resource

from vkhatch import Light
from vkhatch.rendering.renderer import Renderer

WARMUP_FRAMES = 40
SOAK_FRAMES = 300
SOAK_RASTER_FRAMES = 100
MAX_GROWTH_MB = 4.0
LIGHTS = (Light(), Light(direction=(0.55, 0.7, 0.45)))


def rss_mb() -> float:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() / 2**20


def test_memory_stays_flat_over_hundreds_of_frames(gpu):
    with Renderer((160, 120), context=gpu) as renderer:
        renderer.set_mesh(None)
        for i in range(WARMUP_FRAMES):
            renderer.set_camera(renderer.camera)
            renderer.render(light=LIGHTS[i % 2])
        start = rss_mb()
        for i in range(SOAK_FRAMES):
            renderer.render(light=LIGHTS[i % 2])
        relit = rss_mb()
        for _ in range(SOAK_RASTER_FRAMES):
            renderer.set_camera(renderer.camera)
            renderer.render()
        end = rss_mb()
    print(f"RSS {start:.1f} MB -> {relit:.1f} MB after {SOAK_FRAMES} relit frames -> {end:.1f} MB after "
          f"{SOAK_RASTER_FRAMES} rasterized ones ({gpu.device_info.driver_info})")  # fmt: skip
    assert end - start <= MAX_GROWTH_MB, (
        f"memory grew by {end - start:.1f} MB over {SOAK_FRAMES + SOAK_RASTER_FRAMES} frames"
    )
