#!/usr/bin/env python3
"""Soak a renderer: many frames in one process, resident memory (RSS) after each checkpoint.

    .venv/bin/python tools/soak.py [--frames 5000] [--size 640x360] [--mode light|camera|style]
                                   [--device NAME] [--checkpoints 10]

`light` relights (compute passes + readback), `camera` moves the camera (raster + compute),
`style` switches between two stroke-lookup presets. Prints a table of RSS against frame
count and the growth per frame after warm-up (a least-squares slope), with the driver named.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from vkhatch import Light, Renderer
from vkhatch.app.cli import parse_size_arg
from vkhatch.model.presets import PRESETS

WARMUP_FRAMES = 50
LIGHTS = (Light(), Light(direction=(0.55, 0.7, 0.45)))


def rss_kb() -> int:
    """Resident set size of this process in KiB (Linux)."""
    with open("/proc/self/statm") as statm:
        pages = int(statm.read().split()[1])
    import resource

    return pages * resource.getpagesize() // 1024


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


def soak(frames: int, size: tuple[int, int], mode: str, device: str | None, checkpoints: int) -> list[tuple[int, int]]:
    """(frames rendered, RSS KiB) after warm-up and at each checkpoint."""
    with Renderer(size, device=device, validation=False) as renderer:
        renderer.set_mesh(None)
        action = frame_action(renderer, mode)
        for i in range(WARMUP_FRAMES):
            action(i)
        points = [(0, rss_kb())]
        step = max(1, frames // checkpoints)
        for i in range(1, frames + 1):
            action(i)
            if i % step == 0 or i == frames:
                points.append((i, rss_kb()))
        soak.driver = renderer.ctx.device_info.line()
    return points


def growth_per_frame_kb(points: Sequence[tuple[int, int]]) -> float:
    x, y = (np.array(v, dtype=np.float64) for v in zip(*points, strict=True))
    return float(np.polyfit(x, y, 1)[0]) if len(points) > 1 else 0.0


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5000)
    parser.add_argument("--size", type=parse_size_arg, default=(640, 360))  # the CLI's --size rules
    parser.add_argument("--mode", choices=("light", "camera", "style"), default="light")
    parser.add_argument("--device", default=None)
    parser.add_argument("--checkpoints", type=int, default=10)
    args = parser.parse_args(argv)
    if args.frames < 1 or args.checkpoints < 1:
        parser.error("--frames and --checkpoints must be at least 1")
    start = time.perf_counter()
    points = soak(args.frames, args.size, args.mode, args.device, args.checkpoints)
    seconds = time.perf_counter() - start
    width, height = args.size
    print(f"## soak: {args.frames} frames ({args.mode}), teapot {width}x{height}, after {WARMUP_FRAMES} warm-up frames")
    print(f"device {soak.driver}; {seconds:.0f} s")
    print()
    print("| frames | RSS MiB | growth since warm-up MiB |")
    print("|---:|---:|---:|")
    for count, kb in points:
        print(f"| {count} | {kb / 1024:.1f} | {(kb - points[0][1]) / 1024:+.1f} |")
    print()
    print(f"growth per frame (least-squares slope): {growth_per_frame_kb(points):+.2f} KiB")
    if len(points) > 2:  # a one-time step (allocator pools reaching their working size) is no leak
        later = points[1:]
        print(f"from frame {later[0][0]} on: {(later[-1][1] - later[0][1]) / 1024:+.1f} MiB, "
              f"slope {growth_per_frame_kb(later):+.2f} KiB per frame")  # fmt: skip


if __name__ == "__main__":
    main()
