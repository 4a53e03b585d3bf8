#!/usr/bin/env python3
"""How long large meshes take: loading, a whole `vkhatch render` through the CLI, and a
frame against the teapot's.

    .venv/bin/python tools/bench_meshes.py [--triangles 10000,100000,1000000] [--size 1920x1080] [--runs 3]
    .venv/bin/python tools/bench_meshes.py --frame-only [--frames 9]   # only the frame against the teapot's

Generates a subdivided sphere per triangle count (a PLY without normals, so vkhatch
computes them), then times `load_mesh` in this process and `vkhatch render` as a new
process (process start included: what a user waits for). Medians over the runs. Then, in
one process, whole frames (raster, classification, every pass of the default preset,
readback) of the largest sphere and of the teapot, alternately, each framed by the
default camera: the speed issue's goal is the largest at most 2x the teapot's at 1M
triangles.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from vkhatch.io.mesh_file import load_mesh
from vkhatch.rendering.renderer import Renderer

FRAME_GOAL = 2.0  # the speed issue: a 1M-triangle mesh's whole frame at most 2x the teapot's


def sphere_with_triangles(count: int) -> trimesh.Trimesh:
    """A UV sphere with about `count` triangles (about 4 * rings * segments)."""
    rings = max(3, int(np.sqrt(count / 8)))
    segments = max(3, count // (4 * rings))
    return trimesh.creation.uv_sphere(count=[rings, segments])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triangles", default="10000,100000,1000000")
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--frames", type=int, default=9, help="alternated whole frames per mesh (default 9)")
    parser.add_argument(
        "--frame-only", action="store_true", help="only the largest sphere's frame against the teapot's"
    )
    args = parser.parse_args(argv)
    counts = [int(v) for v in args.triangles.split(",")]
    if args.frame_only:
        frame_against_teapot(sphere_with_triangles(max(counts)), args.size, args.frames)
        return
    print(f"## vkhatch large meshes: PLY without normals, render at {args.size}, median of {args.runs} runs")
    print()
    print("| triangles | file MB | load_mesh s | vkhatch render s (new process) |")
    print("|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for count in counts:
            mesh = sphere_with_triangles(count)
            path = Path(tmp) / f"sphere_{count}.ply"
            mesh.export(path, include_attributes=False)
            loads, renders = [], []
            for _ in range(args.runs):
                start = time.perf_counter()
                load_mesh(path)
                loads.append(time.perf_counter() - start)
                start = time.perf_counter()
                out = Path(tmp) / "out.png"
                cmd = [sys.executable, "-m", "vkhatch", "render", str(path), "-o", str(out), "--size", args.size]
                subprocess.run(cmd, check=True, capture_output=True)
                renders.append(time.perf_counter() - start)
            print(
                f"| {len(mesh.faces):,} | {path.stat().st_size / 1e6:.1f} | {statistics.median(loads):.2f} "
                f"| {statistics.median(renders):.2f} |"
            )
    frame_against_teapot(sphere_with_triangles(max(counts)), args.size, args.frames)


def frame_against_teapot(mesh: trimesh.Trimesh, size: str, frames: int) -> None:
    """Whole frames of `mesh` and of the teapot in two renderers of one process, alternated,
    so the machine's noise falls on both alike; prints the medians and the median ratio."""
    width, height = (int(v) for v in size.split("x"))
    renderers = {
        "teapot": Renderer(size=(width, height)),
        f"{len(mesh.faces):,} triangles": Renderer(size=(width, height)),
    }
    renderers["teapot"].set_mesh(None)
    list(renderers.values())[1].set_mesh(load_mesh(mesh))
    times: dict[str, list[float]] = {name: [] for name in renderers}
    raster: dict[str, list[float]] = {name: [] for name in renderers}
    passes: dict[str, dict[str, list[float]]] = {name: {} for name in renderers}  # GPU ms by pass
    for r in renderers.values():
        r.render()
    for _ in range(frames):
        for name, r in renderers.items():
            r.set_camera(r.camera)  # the camera "changes": a whole frame, rasterized again
            start = time.perf_counter()
            r.render()
            times[name].append((time.perf_counter() - start) * 1000)
            raster[name].append(r.timings_ms["raster"])
            for pass_name, ms in r.timings_ms.items():
                passes[name].setdefault(pass_name, []).append(ms)
    big = list(renderers)[1]
    ratio = statistics.median(b / t for b, t in zip(times[big], times["teapot"], strict=True))
    print()
    print(f"## whole frame at {size}, default preset, medians of {frames} alternated frames")
    print()
    print("| mesh | whole frame ms | raster pass ms | frame against the teapot's |")
    print("|---|---:|---:|---:|")
    for name in renderers:
        own = statistics.median(a / t for a, t in zip(times[name], times["teapot"], strict=True))
        print(f"| {name} | {statistics.median(times[name]):.0f} | {statistics.median(raster[name]):.0f} | {own:.2f}x |")
    print()
    print(
        f"goal: {big} at most {FRAME_GOAL}x the teapot's frame: {ratio:.2f}x ({'met' if ratio <= FRAME_GOAL else 'not met'})"
    )
    print()
    print("Where the difference goes (GPU timestamps per pass, medians):")
    print()
    print(f"| pass | teapot ms | {big} ms | difference ms |")
    print("|---|---:|---:|---:|")
    for pass_name in passes[big]:
        small, large = (statistics.median(passes[name].get(pass_name, [0.0])) for name in ("teapot", big))
        print(f"| {pass_name} | {small:.1f} | {large:.1f} | {large - small:+.1f} |")
    whole = [statistics.median(times[name]) for name in ("teapot", big)]
    print(f"| whole frame (host) | {whole[0]:.1f} | {whole[1]:.1f} | {whole[1] - whole[0]:+.1f} |")
    for r in renderers.values():
        r.close()


if __name__ == "__main__":
    main()
