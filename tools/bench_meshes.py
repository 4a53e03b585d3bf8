#!/usr/bin/env python3
"""How long large meshes take: loading, and a whole `vkhatch render` through the CLI.

    .venv/bin/python tools/bench_meshes.py [--triangles 10000,100000,1000000] [--size 1920x1080] [--runs 3]

Generates a subdivided sphere per triangle count (a PLY without normals, so vkhatch
computes them), then times `load_mesh` in this process and `vkhatch render` as a new
process (process start included: what a user waits for). Medians over the runs.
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
    args = parser.parse_args(argv)
    counts = [int(v) for v in args.triangles.split(",")]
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


if __name__ == "__main__":
    main()
