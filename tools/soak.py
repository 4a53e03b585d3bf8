#!/usr/bin/env python3
"""Soak a renderer: many frames, preset changes or renderers in one process, and the memory
each adds after warm-up.

    .venv/bin/python tools/soak.py [--mode light|camera|style|presets|renderers] [--count N]
                                   [--size 640x360] [--device NAME] [--checkpoints 10]
                                   [--context own|shared] [--warmup N]

Modes (each after a warm-up that fills caches and allocator pools):
- `light` relights (compute passes + readback), `camera` moves the camera (raster + compute),
  `style` switches between two stroke-lookup presets: N frames (default 5000) in one renderer,
  after WARMUP_FRAMES frames.
- `presets`: N preset changes (default 900), each drawing a frame, cycling through every
  preset, after the first frame and one round of every preset.
- `renderers`: N renderers (default 100) made, drawing one frame of the teapot (loaded once)
  and closed, one after another, after --warmup of them (default 10); each with a context of
  its own (`--context own`, as `vkhatch.render` does) or all on one (`shared`).

At each checkpoint (after gc.collect()): resident memory (RSS, /proc/self/statm), the Python
heap (tracemalloc: bytes allocated through Python's allocators, numpy's arrays included,
still alive), the C heap (glibc's mallinfo2: bytes malloc has handed out and not had back,
Vulkan driver and numpy data included, tracemalloc's own traces not) and the Vulkan objects
created (GpuContext.created). Prints a table against the count, then the growth per step
(frame, change or renderer) in bytes: the median over checkpoint intervals and the
least-squares slope. RSS moves in pages and in the allocator's steps (an arena or its top
growing by 128 KiB or more at once), so a growth of a few hundred bytes per step shows in
the two heaps, not in RSS; tests/test_soak.py holds the heaps and the Vulkan objects to the
goals below.
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import resource
import time
import tracemalloc
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from vkhatch import Light, Renderer
from vkhatch.app.cli import parse_size_arg
from vkhatch.gpu.context import GpuContext
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.presets import PRESETS

WARMUP_FRAMES = 50
LIGHTS = (Light(), Light(direction=(0.55, 0.7, 0.45)))
DEFAULT_COUNTS = {"light": 5000, "camera": 5000, "style": 5000, "presets": 900, "renderers": 100}
STEP_NAMES = {"light": "frame", "camera": "frame", "style": "frame", "presets": "preset change",
              "renderers": "renderer"}  # fmt: skip
# Issue 24's goals, in bytes per step after warm-up (and no Vulkan object per preset change).
GOALS = {"presets": 1024, "renderers": 20 * 1024}


MALLINFO2_FIELDS = "arena ordblks smblks hblks hblkhd usmblks fsmblks uordblks fordblks keepcost"  # glibc's order


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in MALLINFO2_FIELDS.split()]


def _mallinfo2():
    try:
        function = ctypes.CDLL(None).mallinfo2  # glibc >= 2.33
    except (AttributeError, OSError):
        return None
    function.restype = _MallInfo2
    return function


_MALLINFO2 = _mallinfo2()


def rss_bytes() -> int:
    """Resident set size of this process in bytes (Linux)."""
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize()


def c_heap_bytes() -> int | None:
    """Bytes malloc has handed out and not had back (in its arenas and in mmapped chunks),
    less what tracemalloc keeps its traces in; None where the C library has no mallinfo2 (not glibc >= 2.33)."""
    if _MALLINFO2 is None:
        return None
    info = _MALLINFO2()
    return int(info.uordblks + info.hblkhd) - tracemalloc.get_tracemalloc_memory()  # less tracemalloc's traces


@dataclass(frozen=True)
class Sample:
    """Memory at one checkpoint, `count` steps after warm-up."""

    count: int
    rss: int  # bytes
    python: int | None  # bytes traced by tracemalloc (None when it is not tracing)
    c_heap: int | None  # bytes (None without mallinfo2)
    vulkan: int  # Vulkan objects created since warm-up


def sample(count: int, vulkan: int = 0) -> Sample:
    gc.collect()  # reference cycles (trimesh's caches, tracebacks) are no growth
    python = tracemalloc.get_traced_memory()[0] if tracemalloc.is_tracing() else None
    return Sample(count, rss_bytes(), python, c_heap_bytes(), vulkan)


MEASURES = {"rss": "RSS", "python": "Python heap (tracemalloc)", "c_heap": "C heap in use (mallinfo2)"}


def growth_per_step(samples: Sequence[Sample], measure: str) -> tuple[float, float] | None:
    """(median over checkpoint intervals, least-squares slope) of a measure's growth per
    step, in bytes; None when it was not measured. The median shrugs off a one-time step (an
    allocator pool growing) or a transient at one checkpoint; the slope does not."""
    points = [(s.count, getattr(s, measure)) for s in samples if getattr(s, measure) is not None]
    if len(points) < 2:
        return None
    x, y = (np.array(v, dtype=np.float64) for v in zip(*points, strict=True))
    median = float(np.median(np.diff(y) / np.diff(x)))
    return median, float(np.polyfit(x, y, 1)[0])


def _created(ctx: GpuContext) -> int:
    return sum(ctx.created.values())


def _steps(count: int, checkpoints: int, step: int = 1) -> list[int]:
    """The counts at which to sample: `checkpoints` of them up to `count`, multiples of `step`."""
    every = max(step, -(-count // checkpoints // step) * step)
    return sorted({*range(every, count + 1, every), count})


def soak_preset_changes(renderer: Renderer, changes: int, checkpoints: int,
                        presets: Sequence[str] = tuple(PRESETS)) -> list[Sample]:  # fmt: skip
    """Change the preset `changes` times (cycling through `presets`, each change a frame) on
    a renderer that has drawn one round of them; checkpoints at whole rounds."""
    base = _created(renderer.ctx)
    samples = [sample(0)]
    done = 0
    for target in _steps(changes, checkpoints, len(presets)):
        for i in range(done, target):
            renderer.render(style=presets[i % len(presets)])
        done = target
        samples.append(sample(done, _created(renderer.ctx) - base))
    return samples


def soak_renderers(make: Callable[[], Renderer], count: int, checkpoints: int,
                   shared: GpuContext | None = None) -> list[Sample]:  # fmt: skip
    """Make `count` renderers with `make` (on the context `shared`, or each on its own),
    each drawing a frame, and close them; the Vulkan objects column counts what they
    created (a renderer makes its own objects, and closing it frees them)."""
    base = _created(shared) if shared is not None else 0
    created = 0
    samples = [sample(0)]
    done = 0
    for target in _steps(count, checkpoints):
        for _ in range(done, target):
            with make() as renderer:
                renderer.render()
                created += _created(renderer.ctx) if shared is None else 0
        done = target
        samples.append(sample(done, created if shared is None else _created(shared) - base))
    return samples


def soak_frames(renderer: Renderer, mode: str, frames: int, checkpoints: int) -> list[Sample]:
    action = frame_action(renderer, mode)
    for i in range(WARMUP_FRAMES):
        action(i)
    base = _created(renderer.ctx)
    samples = [sample(0)]
    done = 0
    for target in _steps(frames, checkpoints):
        for i in range(done, target):
            action(i + 1)
        done = target
        samples.append(sample(done, _created(renderer.ctx) - base))
    return samples


def frame_action(renderer: Renderer, mode: str):
    """A callable rendering frame i in the given mode."""
    if mode == "light":
        return lambda i: renderer.render(light=LIGHTS[i % 2])
    if mode == "camera":

        def move(i: int):
            renderer.set_camera(renderer.camera)  # same camera: the G-buffer is rasterized again
            return renderer.render()

        return move
    styles = (PRESETS["pencil"], PRESETS["ink"])
    return lambda i: renderer.render(style=styles[i % 2])


def soak(mode: str, count: int, size: tuple[int, int], device: str | None, checkpoints: int,
         context: str = "own", warmup: int = 10) -> tuple[list[Sample], str, str]:  # fmt: skip
    """Samples, the driver's line, and what the warm-up was."""
    tracemalloc.start()  # before anything: an object made before it and replaced after would count as growth
    try:
        return _soak(mode, count, size, device, checkpoints, context, warmup)
    finally:
        tracemalloc.stop()


def _soak(mode: str, count: int, size: tuple[int, int], device: str | None, checkpoints: int, context: str,
          warmup: int) -> tuple[list[Sample], str, str]:  # fmt: skip
    mesh = load_mesh(None)
    if mode == "renderers":
        shared = GpuContext(device=device, validation=False) if context == "shared" else None

        def make() -> Renderer:
            renderer = Renderer(size, device=device, validation=False, context=shared)
            renderer.set_mesh(mesh)
            return renderer

        try:
            for _ in range(warmup):
                with make() as renderer:
                    renderer.render()
                    driver = renderer.ctx.device_info.line()
            samples = soak_renderers(make, count, checkpoints, shared)
        finally:
            if shared is not None:
                shared.close()
        where = "one context for all" if shared is not None else "each with a context of its own"
        return samples, driver, f"{warmup} renderers made and closed first; {where}"
    with Renderer(size, device=device, validation=False) as renderer:
        renderer.set_mesh(mesh)
        renderer.render()
        driver = renderer.ctx.device_info.line()
        if mode == "presets":
            for name in PRESETS:
                renderer.render(style=name)
            samples = soak_preset_changes(renderer, count, checkpoints)
            return samples, driver, f"the first frame and one round of the {len(PRESETS)} presets"
        return soak_frames(renderer, mode, count, checkpoints), driver, f"{WARMUP_FRAMES} warm-up frames"


def _kib(value: int | None, base: int | None) -> str:
    return "–" if value is None or base is None else f"{(value - base) / 1024:+.1f}"


def report(mode: str, samples: Sequence[Sample]) -> list[str]:
    """The table and the per-step growth, as markdown lines."""
    step = STEP_NAMES[mode]
    first = samples[0]
    lines = [
        f"| {step}s | RSS MiB | RSS growth KiB | Python heap growth KiB | C heap growth KiB | Vulkan objects created |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for s in samples:
        lines.append(f"| {s.count} | {s.rss / 2**20:.1f} | {_kib(s.rss, first.rss)} | {_kib(s.python, first.python)} "
                     f"| {_kib(s.c_heap, first.c_heap)} | {s.vulkan} |")  # fmt: skip
    lines += ["", f"Growth per {step} after warm-up, bytes:", "",
              "| measure | median over checkpoint intervals | least-squares slope |", "|---|---:|---:|"]  # fmt: skip
    for measure, label in MEASURES.items():
        growth = growth_per_step(samples, measure)
        if growth is not None:
            lines.append(f"| {label} | {growth[0]:+.0f} | {growth[1]:+.0f} |")
    last = samples[-1]
    lines.append(f"| Vulkan objects created per {step} | {last.vulkan / max(last.count, 1):.2f} | |")
    goal = GOALS.get(mode)
    if goal is not None:
        heaps = [growth_per_step(samples, m) for m in ("python", "c_heap")]
        met = all(g is None or g[0] < goal for g in heaps)
        objects = "; no Vulkan object" if mode == "presets" else ""
        met = met and (mode != "presets" or last.vulkan == 0)
        lines += ["", f"Goal: < {goal} bytes per {step} (the heaps' medians){objects}: {'met' if met else 'NOT met'}"]
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=tuple(DEFAULT_COUNTS), default="light")
    parser.add_argument("--count", "--frames", dest="count", type=int, default=None,
                        help="frames, preset changes or renderers after warm-up (default by mode)")  # fmt: skip
    parser.add_argument("--size", type=parse_size_arg, default=(640, 360))  # the CLI's --size rules
    parser.add_argument("--device", default=None)
    parser.add_argument("--checkpoints", type=int, default=10)
    parser.add_argument("--context", choices=("own", "shared"), default="own", help="renderers mode")
    parser.add_argument("--warmup", type=int, default=10, help="renderers made and closed before measuring")
    args = parser.parse_args(argv)
    count = args.count if args.count is not None else DEFAULT_COUNTS[args.mode]
    if count < 1 or args.checkpoints < 1 or args.warmup < 0:
        parser.error("--count and --checkpoints must be at least 1, --warmup at least 0")
    start = time.perf_counter()
    samples, driver, warmup = soak(args.mode, count, args.size, args.device, args.checkpoints, args.context,
                                   args.warmup)  # fmt: skip
    seconds = time.perf_counter() - start
    width, height = args.size
    print(f"## soak: {count} {STEP_NAMES[args.mode]}s ({args.mode}), teapot {width}x{height}, after {warmup}")
    print(f"device {driver}; {seconds:.0f} s")
    print()
    print("\n".join(report(args.mode, samples)))


if __name__ == "__main__":
    main()
