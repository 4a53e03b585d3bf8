"""Soak: a long-running renderer's memory stays flat (tools/soak.py runs thousands of frames).

Resident memory is measured after a warm-up (first frames fill caches and allocator pools),
then over SOAK_FRAMES relit frames and SOAK_RASTER_FRAMES re-rasterized ones. The bound,
MAX_GROWTH_MB, is about 1/20 of what Mesa 22.3.6's lavapipe leaked over the same frames with
the renderer before the frame graph (measured: +272 KiB per relit frame, +447 KiB per
rasterized one at 320x180; this test failed there, as an expected failure). Since the frame
graph, neither driver leaks: Mesa 25.0.7 +0.0 to +0.05 KiB per frame, Mesa 22.3.6 +0.07 KiB.

Issue 24's goals, with tools/soak.py's measures: after one round of every preset, a preset
change creates no Vulkan object and adds < 1 KB; a renderer made and closed once warm adds
< 20 KB (docs/benchmarks.md, Memory per change).
"""

from __future__ import annotations

import resource
import sys
import tracemalloc

import numpy as np
from conftest import TESTS

from vkhatch import Light
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.presets import PRESETS
from vkhatch.rendering.renderer import Renderer

sys.path.insert(0, str(TESTS.parent / "tools"))
import soak  # noqa: E402

WARMUP_FRAMES = 40
SOAK_FRAMES = 300
SOAK_RASTER_FRAMES = 100
MAX_GROWTH_MB = 4.0
LIGHTS = (Light(), Light(direction=(0.55, 0.7, 0.45)))
SIZE = (64, 48)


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


# Issue 24's goals, measured by tools/soak.py's own functions. Without the validation layer
# (whose bookkeeping grows by about 15 KB per renderer made and closed on one context: not the
# renderer's). Checkpoints after gc.collect(); the growth per step is the median over the
# checkpoint intervals, which a one-time step or a transient at one checkpoint does not move.
# RSS grows in pages and in the C allocator's steps (an arena, or its top, growing by 128 KiB
# or more at once), so it resolves only large leaks; the bytes come from the two heaps:
# Python's (tracemalloc) and C's (glibc's mallinfo2: the driver's, numpy's data). Both were
# measured below 250 bytes per preset change and below 1 KB per renderer (docs/benchmarks.md).
PRESET_ROUNDS = 10  # checkpoints, one per round of every preset
RENDERERS, RENDERER_CHECKPOINTS, RENDERER_WARMUP = 24, 8, 5


def _heaps_traced():
    """tracemalloc running for the measurement (left as it was found)."""
    was = tracemalloc.is_tracing()
    if not was:
        tracemalloc.start()
    return was


def _growth(samples, measure: str) -> float:
    median, _ = soak.growth_per_step(samples, measure)
    return median


def test_a_preset_change_after_one_round_makes_no_vulkan_object_and_adds_under_1_kb():
    mesh = load_mesh(None)
    with Renderer(SIZE, validation=False) as renderer:
        renderer.set_mesh(mesh)
        renderer.render()
        for name in PRESETS:  # the one warm-up round
            renderer.render(style=name)
        was = _heaps_traced()
        try:
            samples = soak.soak_preset_changes(renderer, PRESET_ROUNDS * len(PRESETS), PRESET_ROUNDS)
        finally:
            if not was:
                tracemalloc.stop()
    report = "\n".join(soak.report("presets", samples))
    print(report)
    assert samples[-1].vulkan == 0, f"preset changes after one round created Vulkan objects:\n{report}"
    for measure in ("python", "c_heap", "rss"):
        if getattr(samples[0], measure) is not None:  # the C heap needs glibc's mallinfo2
            assert _growth(samples, measure) < soak.GOALS["presets"], f"{measure} grows per preset change:\n{report}"


def test_making_and_closing_a_renderer_once_warm_adds_under_20_kb():
    """Each renderer with a context of its own, as vkhatch.render makes them; every one
    makes the same Vulkan objects (nothing accumulates in a cache across renderers)."""
    mesh = load_mesh(None)

    def make() -> Renderer:
        renderer = Renderer(SIZE, validation=False)
        renderer.set_mesh(mesh)
        return renderer

    for _ in range(RENDERER_WARMUP):
        with make() as renderer:
            renderer.render()
    was = _heaps_traced()
    try:
        samples = soak.soak_renderers(make, RENDERERS, RENDERER_CHECKPOINTS)
    finally:
        if not was:
            tracemalloc.stop()
    report = "\n".join(soak.report("renderers", samples))
    print(report)
    made = np.diff([s.vulkan for s in samples]) / np.diff([s.count for s in samples])
    assert made.min() == made.max() > 0, f"renderers made different numbers of Vulkan objects:\n{report}"
    for measure in ("python", "c_heap"):  # RSS: the allocator's arenas still settle here (see above)
        if getattr(samples[0], measure) is not None:
            assert _growth(samples, measure) < soak.GOALS["renderers"], f"{measure} grows per renderer:\n{report}"
