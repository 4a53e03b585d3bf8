#!/usr/bin/env python3
"""Benchmark the teapot: raster, hatching (both filters), floor and readback passes,
whole and compute-only frames, and the NumPy reference, all in one process.

    .venv/bin/python tools/bench.py [--size 1920x1080] [--frames 15] [--device NAME] [--reference-runs 3]

The machine this runs on is shared and noisy, so every row is a median over repeated
runs (with its spread), and every ratio compares numbers measured in this same run.
Each iteration measures all GPU variants back to back, so slow drift hits them alike.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from collections.abc import Callable, Sequence
from datetime import UTC, datetime

import numpy as np
import vulkan as vk

from vkhatch import Light, Renderer
from vkhatch.gpu.commands import CommandBuffer, Fence, TimestampQueries, image_barrier, memory_barrier, submit_and_wait
from vkhatch.passes.floor import FloorPass
from vkhatch.presets import PRESETS
from vkhatch.reference.hatching import hatch

WARMUP_ITERATIONS = 2
# Compute-only frames alternate between two lights, so every one of them really relights.
LIGHTS = (Light(), Light(direction=(0.55, 0.7, 0.45)))
HATCHING_GOAL = 2.0  # hatching pass within this factor of the floor pass
REFERENCE_GOAL = 20.0  # whole frame at least this many times faster than the NumPy reference


def parse_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1920x1080, got {text!r}") from None
    return width, height


def wall_ms(action: Callable[[], object]) -> float:
    start = time.perf_counter()
    action()
    return (time.perf_counter() - start) * 1e3


class FloorBench:
    """The pass-through floor pass over the renderer's G-buffer and output, timed by its own queries."""

    def __init__(self, renderer: Renderer) -> None:
        ctx = renderer.ctx
        self.ctx = ctx
        self.floor = FloorPass(ctx, renderer.gbuffer, renderer.output)
        self.queries = TimestampQueries(ctx, 2)
        self.fence = Fence(ctx)
        self.cmd = CommandBuffer(ctx)
        compute = vk.VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT
        with self.cmd.record() as cmd:
            self.queries.reset(cmd, 0, 2)
            # The renderer's last readback copy read the output image; its contents are not needed.
            image_barrier(
                cmd, renderer.output, vk.VK_IMAGE_LAYOUT_UNDEFINED, vk.VK_IMAGE_LAYOUT_GENERAL,
                vk.VK_PIPELINE_STAGE_TRANSFER_BIT, compute, 0, vk.VK_ACCESS_SHADER_WRITE_BIT,
            )  # fmt: skip
            self.queries.write(cmd, 0)
            self.floor.record(cmd)
            self.queries.write(cmd, 1)
            # Whatever the renderer submits next (raster writes, hatching writes) waits for the floor.
            memory_barrier(
                cmd, compute, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                vk.VK_ACCESS_SHADER_WRITE_BIT, vk.VK_ACCESS_MEMORY_READ_BIT | vk.VK_ACCESS_MEMORY_WRITE_BIT,
            )  # fmt: skip

    def run_ms(self) -> float:
        """Run the floor pass once; its GPU time in ms."""
        submit_and_wait(self.ctx, [self.cmd], self.fence)
        start, end = self.queries.read_ns(0, 2)
        return (end - start) / 1e6

    def close(self) -> None:
        for resource in (self.cmd, self.fence, self.queries, self.floor):
            resource.close()


@dataclasses.dataclass
class Samples:
    raster: list[float] = dataclasses.field(default_factory=list)
    hatching_exact: list[float] = dataclasses.field(default_factory=list)
    hatching_hardware: list[float] = dataclasses.field(default_factory=list)
    floor: list[float] = dataclasses.field(default_factory=list)
    readback: list[float] = dataclasses.field(default_factory=list)
    whole_frame: list[float] = dataclasses.field(default_factory=list)
    compute_frame: list[float] = dataclasses.field(default_factory=list)
    reference: list[float] = dataclasses.field(default_factory=list)
    style_change: list[float] = dataclasses.field(default_factory=list)
    lookup_frame: list[float] = dataclasses.field(default_factory=list)
    lookup_pass: list[float] = dataclasses.field(default_factory=list)


def measure_iteration(r: Renderer, floor: FloorBench, i: int, samples: Samples | None) -> None:
    """One of each measurement; `samples=None` is a warm-up iteration."""
    exact = dataclasses.replace(r.style, filter="exact")
    hardware = dataclasses.replace(r.style, filter="hardware")

    # Whole frame: the camera "changes", so the mesh is rasterized again.
    raster_passes = r.stats["raster_passes"]
    r.set_camera(r.camera)
    frame = wall_ms(r.render)
    if r.stats["raster_passes"] != raster_passes + 1 or "raster" not in r.timings_ms:
        raise RuntimeError("a frame after set_camera() did not rasterize")
    raster = r.timings_ms["raster"]

    # Compute-only frame: a light change; it must not rasterize.
    compute_frame = wall_ms(lambda: r.render(light=LIGHTS[i % 2]))
    check_no_raster(r, raster_passes + 1, "a light-only frame")
    hatching_exact, readback = r.timings_ms["hatching"], r.timings_ms["readback"]

    floor_ms = floor.run_ms()

    r.set_style(hardware)
    r.render(light=LIGHTS[i % 2])
    check_no_raster(r, raster_passes + 1, "a style-only frame")
    hatching_hardware = r.timings_ms["hatching"]
    r.set_style(exact)

    # A style change between two stroke-lookup presets (new single strokes and lookup texture
    # uploaded into the existing images, then compute + readback); it must not rasterize.
    r.set_style(PRESETS["pencil"] if i % 2 else PRESETS["ink"])
    r.render()
    style_change = wall_ms(lambda: r.render(style=PRESETS["ink"] if i % 2 else PRESETS["pencil"]))
    check_no_raster(r, raster_passes + 1, "a style change")
    lookup_pass = r.timings_ms["lookup_hatching"]
    r.set_camera(r.camera)
    lookup_frame = wall_ms(r.render)  # a whole frame in that style, rasterization included
    r.set_style(exact)

    if samples is not None:
        samples.style_change.append(style_change)
        samples.lookup_frame.append(lookup_frame)
        samples.lookup_pass.append(lookup_pass)
        samples.whole_frame.append(frame)
        samples.raster.append(raster)
        samples.compute_frame.append(compute_frame)
        samples.hatching_exact.append(hatching_exact)
        samples.readback.append(readback)
        samples.floor.append(floor_ms)
        samples.hatching_hardware.append(hatching_hardware)


def check_no_raster(r: Renderer, expected_raster_passes: int, what: str) -> None:
    if r.stats["raster_passes"] != expected_raster_passes or "raster" in r.timings_ms:
        raise RuntimeError(f"{what} rasterized the mesh again")


def mismatch(image: np.ndarray, reference: np.ndarray, covered: np.ndarray) -> tuple[float, float, int]:
    """Fractions of all and of mesh pixels whose 8-bit RGB is off by more than 1, and the largest difference."""
    diff = np.abs(image.astype(np.int32) - np.round(reference * 255).astype(np.int32)).max(axis=2)
    off = diff > 1
    return float(off.mean()), float(off[covered].mean()) if covered.any() else 0.0, int(diff.max())


def spread(values: Sequence[float]) -> tuple[str, str, str]:
    """Median, interquartile range and min–max, formatted in ms."""
    q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive") if len(values) > 1 else (values[0],) * 3
    return f"{statistics.median(values):.2f}", f"{q1:.2f}–{q3:.2f}", f"{min(values):.2f}–{max(values):.2f}"


def met(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(1920, 1080), help="WIDTHxHEIGHT (default 1920x1080)")
    parser.add_argument("--frames", type=int, default=15, help="measured iterations (default 15)")
    parser.add_argument("--device", default=None, help="Vulkan device: index or part of its name")
    parser.add_argument("--reference-runs", type=int, default=3, help="NumPy reference runs (default 3)")
    args = parser.parse_args(argv)
    if args.frames < 1 or args.reference_runs < 1:
        parser.error("--frames and --reference-runs must be at least 1")
    width, height = args.size

    samples = Samples()
    with Renderer((width, height), device=args.device, validation=False) as r:
        r.set_mesh(None)
        floor = FloorBench(r)
        try:
            for i in range(WARMUP_ITERATIONS):
                measure_iteration(r, floor, i, None)
            for i in range(args.frames):
                measure_iteration(r, floor, i, samples)

            # Accuracy: both filters with the default light on the G-buffer the reference reads.
            r.set_style(dataclasses.replace(r.style, filter="exact"))
            rasterized = r.stats["raster_passes"]
            images = {"exact": r.render(light=LIGHTS[0])}
            r.set_style(dataclasses.replace(r.style, filter="hardware"))
            images["hardware"] = r.render(light=LIGHTS[0])
            r.set_style(dataclasses.replace(r.style, filter="exact"))
            check_no_raster(r, rasterized, "an accuracy frame")
            gbuffer = r.gbuffer_arrays()
            texture = next(p for p in r.passes if p.name == "hatching").texture
            style, lighting = r.style, r.lighting
            # Each reference run is paired with a whole frame measured right before it, since the
            # machine's load drifts over the seconds a reference run takes.
            reference = np.zeros(0)
            paired_frames: list[float] = []
            for _ in range(args.reference_runs):
                r.set_camera(r.camera)
                paired_frames.append(wall_ms(r.render))
                start = time.perf_counter()
                reference = hatch(gbuffer, texture, style, lighting)
                samples.reference.append((time.perf_counter() - start) * 1e3)
            device = r.ctx.device_info
        finally:
            floor.close()

    covered = gbuffer["normal"][..., 3] > 0.5
    date = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"## vkhatch benchmark: teapot {width}x{height} on {device.name}, driver {device.driver_info}, {date}")
    print()
    print(f"{args.frames} measured iterations after {WARMUP_ITERATIONS} warm-up ones, "
          f"NumPy reference {args.reference_runs} runs; times in ms.")  # fmt: skip
    print()
    rows = [
        ("raster pass (GPU timestamps)", samples.raster),
        ("hatching pass, filter=exact (GPU timestamps)", samples.hatching_exact),
        ("hatching pass, filter=hardware (GPU timestamps)", samples.hatching_hardware),
        ("floor pass, pass-through (GPU timestamps)", samples.floor),
        ("readback copy (GPU timestamps)", samples.readback),
        ("whole frame with rasterization (host wall clock)", samples.whole_frame),
        ("compute-only frame, light change (host wall clock)", samples.compute_frame),
        ("stroke-lookup pass, pencil/ink (GPU timestamps)", samples.lookup_pass),
        ("style change pencil <-> ink: upload + compute + readback (host wall clock)", samples.style_change),
        ("whole frame in a stroke-lookup style (host wall clock)", samples.lookup_frame),
        ("NumPy reference, same G-buffer (host wall clock)", samples.reference),
    ]
    print("| measurement | median ms | IQR ms | min–max ms | n |")
    print("|---|---:|---:|---:|---:|")
    for name, values in rows:
        print(f"| {name} | {' | '.join(spread(values))} | {len(values)} |")
    print()

    # Paired per iteration (hatching and floor ran back to back), then the median.
    exact_ratio = statistics.median(h / f for h, f in zip(samples.hatching_exact, samples.floor, strict=True))
    hardware_ratio = statistics.median(h / f for h, f in zip(samples.hatching_hardware, samples.floor, strict=True))
    reference_ratio = statistics.median(ref / f for ref, f in zip(samples.reference, paired_frames, strict=True))
    change_vs_frame = statistics.median(c / f for c, f in zip(samples.style_change, samples.lookup_frame, strict=True))
    change_vs_floor = statistics.median(c / f for c, f in zip(samples.style_change, samples.floor, strict=True))
    print("### Ratios (medians, same run)")
    print()
    print(f"- hatching(exact) / floor: {exact_ratio:.2f}x (median of per-iteration ratios)")
    print(f"- hatching(hardware) / floor: {hardware_ratio:.2f}x (median of per-iteration ratios)")
    print(f"- reference / whole frame: {reference_ratio:.1f}x (median of each run / a frame timed next to it)")
    print(f"- style change / whole frame in that style: {change_vs_frame:.2f}x (a restyle skips the raster pass)")
    print(f"- style change / floor: {change_vs_floor:.2f}x (median of per-iteration ratios)")
    print()
    print(f"- goal \"hatching pass within {HATCHING_GOAL:g}x the floor\": "
          f"filter=exact {met(exact_ratio <= HATCHING_GOAL)} ({exact_ratio:.2f}x), "
          f"filter=hardware {met(hardware_ratio <= HATCHING_GOAL)} ({hardware_ratio:.2f}x)")  # fmt: skip
    print(f"- goal \"whole frame >= {REFERENCE_GOAL:g}x faster than the NumPy reference\": "
          f"{met(reference_ratio >= REFERENCE_GOAL)} ({reference_ratio:.1f}x)")  # fmt: skip
    print()

    print("### Accuracy vs time")
    print()
    print("Pixels whose 8-bit RGB differs from the reference (np.round(ref * 255)) by more than 1.")
    print()
    print("| filter | hatching pass median ms | off by > 1, all pixels | off by > 1, mesh pixels | max difference |")
    print("|---|---:|---:|---:|---:|")
    for name, pass_ms in (("exact", samples.hatching_exact), ("hardware", samples.hatching_hardware)):
        off_all, off_mesh, worst = mismatch(images[name], reference, covered)
        print(f"| {name} | {statistics.median(pass_ms):.2f} | {off_all:.4%} | {off_mesh:.4%} | {worst} |")


if __name__ == "__main__":
    main()
