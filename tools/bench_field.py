#!/usr/bin/env python3
"""What `uv = "field"` costs per mesh: the direction field, the field UVs, and a read back
from the disk cache (vkhatch/geometry/field_mesh.py).

    .venv/bin/python tools/bench_field.py [--triangles 100000,1000000] [--runs 3] [--shared ../shared/meshes]

Generates a bumpy torus per triangle count (anisotropic curvature everywhere, ripples that
the field has to smooth), adds the shared research meshes where the folder exists, and
prints per mesh the medians over the runs of: the field (weld, curvature, smoothing), the
UVs (patches, combing, the sparse solve), their sum against the goal (3 s for 100k
triangles: the goal scales with the face count), and a cached load (hash and read, goal
0.1 s). Each computing run starts from an empty cache folder.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from vkhatch.geometry import direction_field, field_uv
from vkhatch.geometry.field_mesh import field_data
from vkhatch.io.mesh_file import load_mesh, prepare_mesh
from vkhatch.model.mesh import MeshData
from vkhatch.textures import disk_cache

GOAL_PER_100K = 3.0  # seconds for 100k triangles (the goal)
CACHED_GOAL = 0.1


def bumpy_torus(count: int) -> trimesh.Trimesh:
    """A torus of about `count` triangles with ripples along its tube."""
    minor = max(8, int(np.sqrt(count / 4)))
    major = max(8, count // (2 * minor))
    torus = trimesh.creation.torus(1.0, 0.35, major_sections=major, minor_sections=minor)
    angle = np.arctan2(torus.vertices[:, 1], torus.vertices[:, 0])
    radial = torus.vertices.copy()
    radial[:, 2] = 0
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    tube = torus.vertices - radial
    torus.vertices = radial + tube * (1.0 + 0.08 * np.sin(12 * angle))[:, None]
    return torus


def time_once(mesh: MeshData) -> tuple[float, float]:
    extent = float(np.max(mesh.bounds[1] - mesh.bounds[0]))
    start = time.perf_counter()
    welded = direction_field.weld(mesh.vertices)
    frames = direction_field.face_frames(welded, extent)
    field = direction_field.direction_field(welded, extent)
    middle = time.perf_counter()
    field_uv.field_uv(welded, frames, field, extent)
    return middle - start, time.perf_counter() - middle


def cached_load(mesh: MeshData, runs: int) -> float:
    with tempfile.TemporaryDirectory() as folder:
        previous = disk_cache.os.environ.get(disk_cache.CACHE_ENV)
        disk_cache.os.environ[disk_cache.CACHE_ENV] = folder
        try:
            field_data(mesh)  # written
            times = []
            for _ in range(runs):
                start = time.perf_counter()
                field_data(mesh)
                times.append(time.perf_counter() - start)
        finally:
            if previous is None:
                del disk_cache.os.environ[disk_cache.CACHE_ENV]
            else:
                disk_cache.os.environ[disk_cache.CACHE_ENV] = previous
    return statistics.median(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triangles", default="100000,1000000")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[1].parent / "shared" / "meshes")
    args = parser.parse_args(argv)
    meshes = [(f"bumpy torus {int(n) // 1000}k", prepare_mesh(bumpy_torus(int(n)))) for n in args.triangles.split(",")]
    for path in sorted(args.shared.glob("*.obj")) if args.shared.is_dir() else []:
        meshes.append((path.stem, load_mesh(path)))
    print(f"{'mesh':<20} {'faces':>9} {'field s':>8} {'uv s':>7} {'total s':>8} {'goal s':>7} {'ratio':>6} "
          f"{'cached s':>9}")  # fmt: skip
    for name, mesh in meshes:
        runs = args.runs if mesh.face_count <= 200_000 else 1
        timings = [time_once(mesh) for _ in range(runs)]
        field_s = statistics.median(t[0] for t in timings)
        uv_s = statistics.median(t[1] for t in timings)
        total = statistics.median(t[0] + t[1] for t in timings)
        goal = GOAL_PER_100K * mesh.face_count / 100_000
        cached = cached_load(mesh, args.runs)
        print(f"{name:<20} {mesh.face_count:>9} {field_s:>8.2f} {uv_s:>7.2f} {total:>8.2f} {goal:>7.2f} "
              f"{total / goal:>6.2f} {cached:>9.3f}", flush=True)  # fmt: skip
    print(f"runs: {args.runs} (1 above 200k faces); cached goal {CACHED_GOAL} s; {sys.platform}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
