#!/usr/bin/env python3
"""Animation and batch benchmark: temporal coherence (flicker) per style, turntable
encoding overlap, and batch throughput (one process, a local pool, Ray).

    .venv/bin/python tools/bench_animation.py [--size 480x320] [--frames 25] [--meshes 50]
        [--batch-size 512x512] [--seeds 1] [--skip-flicker] [--skip-speeds] [--skip-batch] [--skip-ray]

Flicker: the mean absolute difference between consecutive frames (grey levels 0-255 over
every pixel), for each preset and for the plain shading of the same G-buffer (intensity
plus highlight from the float64 lighting twin, as tools/gallery.py draws it), over three
slow motions of the teapot: a camera orbit (0.5 degree per frame: a slow turntable), a light
orbit (1 degree per frame, camera still) and a dolly (the camera backing away to 2.5 times
its distance: every pixel's level of detail moves through about 1.3 mip levels). "pixels"
compares the pictures as they are; "tone" compares them after an 8x8 box filter (about two
stroke spacings), the flicker a viewer sees as the picture brightening and darkening rather
than as strokes moving. Medians over the frame pairs; ratios are style / shading.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import multiprocessing
import os
import shutil
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench import parse_size  # noqa: E402 - tools/bench.py, beside this script

from vkhatch import Camera, Light, Renderer, load_mesh  # noqa: E402
from vkhatch.app.animation import orbit, run_turntable  # noqa: E402
from vkhatch.app.batch import BatchSettings, collect_jobs, run_batch  # noqa: E402
from vkhatch.model.presets import PRESETS  # noqa: E402

FIELD = "hatch (uv = field)"
# The presets, and the default one drawn along the teapot's direction field (vkhatch/geometry/).
STYLES = {**PRESETS, FIELD: dataclasses.replace(PRESETS["hatch"], uv="field")}
from vkhatch.reference.lighting import view_position  # noqa: E402
from vkhatch.reference.surface import lit_surface  # noqa: E402

BOX = 8
CONTROL = "control: stripes fixed to the surface"


def plain_shading(renderer: Renderer) -> np.ndarray:
    """tools/gallery.py's plain shading of the renderer's G-buffer, as grey levels (H, W)."""
    surface = lit_surface(renderer.gbuffer_arrays(), renderer.style, renderer.lighting)
    shade = np.ones((renderer.height, renderer.width))
    shade[surface.covered] = np.clip(surface.intensity + surface.highlight, 0.0, 1.0)
    return np.round(shade * 255.0)


def stripes_period(renderer: Renderer, pixels: float = 6.0) -> float:
    """Stripes across u that are `pixels` wide (median over the mesh) in this frame, as
    cycles per unit of u."""
    gbuffer = renderer.gbuffer_arrays()
    covered = gbuffer["normal"][..., 3] > 0.5
    deriv = gbuffer["uv_deriv"][covered].astype(np.float64)
    return 1.0 / (pixels * float(np.median(np.hypot(deriv[:, 0], deriv[:, 2]))))


def attached_stripes(renderer: Renderer, cycles: float) -> np.ndarray:
    """The control: black and white stripes fixed to the surface (a function of the mesh's u),
    point-sampled at each pixel as the strokes are; paper off the mesh."""
    gbuffer = renderer.gbuffer_arrays()
    covered = gbuffer["normal"][..., 3] > 0.5
    u = gbuffer["uv"][..., 0].astype(np.float64)
    picture = np.full(covered.shape, 255.0)
    picture[covered] = np.where(np.sin(2 * np.pi * cycles * u[covered]) > 0, 255.0, 0.0)
    return picture


def grey(picture: np.ndarray) -> np.ndarray:
    return picture.astype(np.float64).mean(axis=2)


def box_filter(image: np.ndarray, box: int = BOX) -> np.ndarray:
    height, width = (s - s % box for s in image.shape)
    return image[:height, :width].reshape(height // box, box, width // box, box).mean(axis=(1, 3))


@dataclass
class View:
    """What the motion-compensated comparison needs of a frame: its camera and depths."""

    view: np.ndarray  # world -> view
    tan: tuple[float, float]
    depth: np.ndarray  # (H, W) linear view depth, 0 off the mesh


def view_of(renderer: Renderer) -> View:
    camera = renderer.camera
    tan_y = math.tan(math.radians(camera.fov_y_deg) / 2)
    depth = renderer.gbuffer_arrays()["depth"][..., 0].astype(np.float64)
    return View(camera.view_matrix(), (tan_y * renderer.width / renderer.height, tan_y), depth)


def warp_previous(previous: np.ndarray, before: View, after: View) -> tuple[np.ndarray, np.ndarray]:
    """The previous frame's values at the surface points the next frame's pixels show
    (bilinear), and where that point was visible in the previous frame (same depth within
    1 %, all four neighbours on the mesh): the picture a surface-attached drawing would
    show if nothing but the camera moved."""
    height, width = after.depth.shape
    rows, cols = np.nonzero(after.depth > 0)
    points = view_position(
        np.stack([cols, rows], axis=1).astype(np.float64), (width, height), after.depth[rows, cols], after.tan
    )
    world = np.linalg.inv(after.view) @ np.c_[points, np.ones(len(points))].T
    q = (before.view @ world)[:3].T
    z = -q[:, 2]
    x = ((q[:, 0] / (before.tan[0] * z)) + 1.0) * 0.5 * width - 0.5
    y = ((-q[:, 1] / (before.tan[1] * z)) + 1.0) * 0.5 * height - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    inside = (x0 >= 0) & (y0 >= 0) & (x0 + 1 < width) & (y0 + 1 < height)
    x0, y0, fx, fy = np.clip(x0, 0, width - 2), np.clip(y0, 0, height - 2), x - np.floor(x), y - np.floor(y)
    corners = [before.depth[y0 + dy, x0 + dx] for dy in (0, 1) for dx in (0, 1)]
    visible = inside & np.all([np.abs(c - z) < 0.01 * z for c in corners], axis=0)
    p = previous
    value = (
        p[y0, x0] * (1 - fx) * (1 - fy)
        + p[y0, x0 + 1] * fx * (1 - fy)
        + p[y0 + 1, x0] * (1 - fx) * fy
        + p[y0 + 1, x0 + 1] * fx * fy
    )
    warped = np.zeros_like(previous)
    valid = np.zeros(previous.shape, dtype=bool)
    warped[rows[visible], cols[visible]] = value[visible]
    valid[rows[visible], cols[visible]] = True
    return warped, valid


def differences(frames: list[np.ndarray], views: list[View]) -> dict[str, list[float]]:
    """Per consecutive pair: mean |difference| of the pixels and of the 8x8 box-filtered tone,
    as they are and tracked (the previous frame warped onto the next through the G-buffer's
    depths, over the surface visible in both)."""
    out: dict[str, list[float]] = {"pixels": [], "tone": [], "tracked pixels": [], "tracked tone": []}
    for (a, va), (b, vb) in zip(zip(frames, views, strict=True), zip(frames[1:], views[1:], strict=True), strict=False):
        out["pixels"].append(float(np.abs(b - a).mean()))
        out["tone"].append(float(np.abs(box_filter(b) - box_filter(a)).mean()))
        warped, valid = warp_previous(a, va, vb)
        out["tracked pixels"].append(float(np.abs(b - warped)[valid].mean()))
        whole = box_filter(valid.astype(np.float64)) == 1.0  # boxes visible in both frames throughout
        out["tracked tone"].append(float(np.abs(box_filter(b) - box_filter(warped))[whole].mean()))
    return out


def motions(mesh, size: tuple[int, int], frames: int) -> dict[str, list[tuple[Camera | None, tuple[Light, ...]]]]:
    camera_orbit = orbit(mesh, size, frames, "camera", degrees=0.5 * (frames - 1))
    light_orbit = orbit(mesh, size, frames, "light", degrees=1.0 * (frames - 1))
    start = camera_orbit[0].camera
    target, eye = np.asarray(start.target), np.asarray(start.eye)
    dolly = []
    for k in np.linspace(1.0, 2.5, frames):
        camera = Camera(eye=tuple(target + k * (eye - target)), target=start.target, near=start.near, far=start.far * 3)
        dolly.append((camera, (Light(),)))
    return {
        "camera orbit, 0.5 deg/frame": [(f.camera, f.lights) for f in camera_orbit],
        "light orbit, 1 deg/frame": [(start, f.lights) for f in light_orbit],
        "dolly to 2.5x distance": dolly,
    }


def flicker(size: tuple[int, int], frames: int, names: list[str], seeds: int = 1) -> tuple[str, list[str]]:
    """The flicker table's rows. With `seeds` > 1 each style is drawn with the texture seeds
    0 .. seeds - 1 and each cell is the mean over the seeds of the median over the frame
    pairs (one seed's strokes fall where they fall: the medians of two seeds differ by a
    few per cent), followed by a row of the seeds' standard deviations."""
    mesh = load_mesh(None)
    rows = []
    with Renderer(size) as renderer:
        device = renderer.ctx.device_info.line()
        renderer.set_mesh(mesh)
        for motion, sequence in motions(mesh, size, frames).items():
            drawn = [(name, seed) for name in names for seed in range(seeds)]
            styles: dict = {key: [] for key in drawn}
            styles[CONTROL, 0] = []
            shading: list[np.ndarray] = []
            views: list[View] = []
            cycles = None
            for camera, lights in sequence:
                renderer.set_camera(camera)
                renderer.set_lights(lights)
                for name, seed in drawn:
                    style = STYLES[name] if seed == 0 else dataclasses.replace(STYLES[name], seed=seed)
                    styles[name, seed].append(grey(renderer.render(style=style)))
                shading.append(plain_shading(renderer))  # the G-buffer and lights of this frame
                views.append(view_of(renderer))
                cycles = cycles or stripes_period(renderer)
                styles[CONTROL, 0].append(attached_stripes(renderer, cycles))
            shade = {key: statistics.median(d) for key, d in differences(shading, views).items()}
            rows.append(
                f"| {motion} | plain shading | " + " | ".join(f"{v:.2f} | 1.00x" for v in shade.values()) + " |"
            )
            for name in [*names, CONTROL]:
                runs = [
                    {key: statistics.median(d) for key, d in differences(pictures, views).items()}
                    for (style, _), pictures in styles.items()
                    if style == name
                ]
                measured = {key: statistics.mean(run[key] for run in runs) for key in shade}
                cells = [f"{measured[key]:.2f} | {measured[key] / shade[key]:.2f}x" for key in shade]
                rows.append(f"| {motion} | {name} | " + " | ".join(cells) + " |")
                if len(runs) > 1:
                    spread = [f"{statistics.stdev(run[key] for run in runs):.2f} | " for key in shade]
                    rows.append(f"| {motion} | {name}: sd over {len(runs)} seeds | " + " | ".join(spread) + " |")
    return device, rows


def speeds(size: tuple[int, int], frames: int, names: list[str], steps=(0.125, 0.5, 2.0)) -> list[str]:
    """Tracked tone change per frame pair at several orbit speeds: a change that does not
    shrink with the step is per-frame resampling of the strokes, not motion."""
    mesh = load_mesh(None)
    table: dict[str, list[str]] = {"plain shading": [], **{name: [] for name in names}, CONTROL: []}
    with Renderer(size) as renderer:
        renderer.set_mesh(mesh)
        for step in steps:
            styles: dict[str, list[np.ndarray]] = {name: [] for name in [*names, CONTROL]}
            shading, views = [], []
            cycles = None
            for frame in orbit(mesh, size, frames, "camera", degrees=step * (frames - 1)):
                renderer.set_camera(frame.camera)
                renderer.set_lights(frame.lights)
                for name in names:
                    styles[name].append(grey(renderer.render(style=STYLES[name])))
                shading.append(plain_shading(renderer))
                views.append(view_of(renderer))
                cycles = cycles or stripes_period(renderer)
                styles[CONTROL].append(attached_stripes(renderer, cycles))
            shade = statistics.median(differences(shading, views)["tracked tone"])
            table["plain shading"].append(f"{shade:.2f}")
            for name, pictures in styles.items():
                tone = statistics.median(differences(pictures, views)["tracked tone"])
                table[name].append(f"{tone:.2f} ({tone / shade:.1f}x)")
    return [f"| {name} | " + " | ".join(cells) + " |" for name, cells in table.items()]


def overlap(size: tuple[int, int], frames: int, repeats: int = 3) -> list[str]:
    """A turntable rendered with its frames kept (no encoding), to MP4 through the writer
    thread, and rendered first and encoded after (the encoder's whole time, ffmpeg's finish
    included, added to the render's). Medians over `repeats` rounds, the variants in turn."""
    from vkhatch.app.animation import Mp4Writer

    mesh = load_mesh(None)
    plan = orbit(mesh, size, frames, "camera")
    out = Path(tempfile.mkdtemp(prefix="vkhatch-bench-"))
    times: dict[str, list[float]] = {"render": [], "overlapped": [], "writer busy": [], "sequential": [], "encode": []}
    try:
        with Renderer(size) as renderer:
            renderer.set_mesh(mesh)
            run_turntable(renderer, plan[:5], None)  # warm-up
            for round_ in range(repeats):
                only = run_turntable(renderer, plan, None)
                times["render"].append(only.wall_s)
                overlapped = run_turntable(renderer, plan, out / f"a{round_}.mp4")
                times["overlapped"].append(overlapped.wall_s)
                times["writer busy"].append(overlapped.encode_s)
                start = time.perf_counter()
                pictures = run_turntable(renderer, plan, None).pictures
                encode_start = time.perf_counter()
                writer = Mp4Writer(out / f"b{round_}.mp4", 30.0)
                for picture in pictures:
                    writer.write(picture)
                writer.commit()
                times["encode"].append(time.perf_counter() - encode_start)
                times["sequential"].append(time.perf_counter() - start)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    m = {key: statistics.median(v) for key, v in times.items()}
    return [
        f"| render only, frames kept | {m['render']:.2f} | 1.00x |",
        f"| MP4, encoded on the writer thread while rendering | {m['overlapped']:.2f} | {m['overlapped'] / m['render']:.2f}x |",
        f"| MP4, all frames rendered, then encoded | {m['sequential']:.2f} | {m['sequential'] / m['render']:.2f}x |",
        f"| (the encoding alone, ffmpeg's finish included) | {m['encode']:.2f} | {m['encode'] / m['render']:.2f}x |",
    ]


def make_meshes(folder: Path, count: int) -> None:
    """`count` small meshes (about 100 to 2,000 triangles) of six kinds, turned and stretched
    at random, in PLY, OBJ and STL."""
    rng = np.random.default_rng(7)
    makers = [
        lambda: trimesh.creation.icosphere(subdivisions=int(rng.integers(1, 4))),
        lambda: trimesh.creation.box(extents=rng.uniform(0.5, 2.0, 3)),
        lambda: trimesh.creation.torus(1.0, float(rng.uniform(0.2, 0.5))),
        lambda: trimesh.creation.cylinder(float(rng.uniform(0.3, 1.0)), float(rng.uniform(0.5, 2.0)), sections=48),
        lambda: trimesh.creation.capsule(float(rng.uniform(0.5, 1.5)), float(rng.uniform(0.2, 0.6))),
        lambda: trimesh.creation.cone(float(rng.uniform(0.4, 1.0)), float(rng.uniform(0.5, 2.0)), sections=48),
    ]
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(count):
        mesh = makers[i % len(makers)]()
        mesh.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        mesh.apply_scale(rng.uniform(0.5, 2.0, 3))
        mesh.export(folder / f"mesh{i:03d}.{('ply', 'obj', 'stl')[i % 3]}")


def throughput(count: int, size: tuple[int, int], workers: int, skip_ray: bool) -> list[str]:
    root = Path(tempfile.mkdtemp(prefix="vkhatch-batch-"))
    rows = []
    try:
        make_meshes(root / "meshes", count)
        settings = BatchSettings(size=size)
        variants = [("one process", {"workers": 1}), (f"local pool, {workers} workers", {"workers": workers})]
        if not skip_ray:
            variants.append((f"Ray, {workers} workers (local runtime)", {"workers": workers, "ray": True}))
        reference = None
        for label, options in variants:
            outdir = root / label.split(",")[0].replace(" ", "_")
            jobs = collect_jobs([root / "meshes"], outdir)
            arrivals: list[float] = []
            start = time.perf_counter()
            summary = run_batch(
                jobs, settings, on_record=lambda r, a=arrivals: a.append(time.perf_counter()), **options
            )
            wall = time.perf_counter() - start
            assert summary.rendered == count, summary.records
            steady = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0])
            pictures = {p.name: p.read_bytes() for p in outdir.glob("*.png")}
            same = "reference" if reference is None else ("yes" if pictures == reference else "NO")
            reference = reference or pictures
            rows.append(
                f"| {label} | {wall:.2f} | {count / wall:.1f} | {arrivals[0] - start:.2f} | {steady:.1f} | {same} |"
            )
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(480, 320))
    parser.add_argument("--frames", type=int, default=25)
    parser.add_argument("--speed-frames", type=int, default=9)
    parser.add_argument("--overlap-size", type=parse_size, default=(640, 360))
    parser.add_argument("--overlap-frames", type=int, default=120)
    parser.add_argument("--meshes", type=int, default=50)
    parser.add_argument("--batch-size", type=parse_size, default=(512, 512))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=1, help="flicker: texture seeds per style (mean, sd)")
    parser.add_argument("--skip-flicker", action="store_true")
    parser.add_argument("--skip-speeds", action="store_true")
    parser.add_argument("--skip-overlap", action="store_true")
    parser.add_argument("--skip-batch", action="store_true")
    parser.add_argument("--skip-ray", action="store_true")
    parser.add_argument(
        "--styles", default=",".join(STYLES), help=f"flicker of these (comma-separated): {list(STYLES)}"
    )
    args = parser.parse_args()
    names = [name.strip() for name in args.styles.split(",")]
    unknown = set(names) - STYLES.keys()
    if unknown:
        parser.error(f"unknown styles {sorted(unknown)}: known are {list(STYLES)}")
    with Renderer((16, 16)) as probe:
        device = probe.ctx.device_info.line()
    when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"**vkhatch animation and batch benchmark on {device}, {os.cpu_count()} CPUs, {when}**\n")
    if not args.skip_flicker:
        w, h = args.size
        print(
            f"Flicker: the teapot at {w}x{h}, {args.frames} frames per motion; mean |frame-to-frame difference| "
            f"in grey levels (0-255) over every pixel, median over the {args.frames - 1} pairs; "
            f"tone: after a {BOX}x{BOX} box filter"
            + (f"; mean over texture seeds 0-{args.seeds - 1} of those medians" if args.seeds > 1 else "")
            + ".\n"
        )
        print(
            "| motion | style | pixels | / shading | tone | / shading | tracked pixels | / shading "
            "| tracked tone | / shading |"
        )
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
        for row in flicker(args.size, args.frames, names, args.seeds)[1]:
            print(row)
        print()
    if not args.skip_flicker and not args.skip_speeds:
        print(
            f"Tracked tone change per frame pair (grey levels; x: / shading) of a camera orbit at three speeds, "
            f"{args.speed_frames} frames each:\n"
        )
        print("| style | 0.125 deg/frame | 0.5 deg/frame | 2 deg/frame |")
        print("|---|---:|---:|---:|")
        for row in speeds(args.size, args.speed_frames, names):
            print(row)
        print()
    if not args.skip_overlap:
        w, h = args.overlap_size
        print(
            f"Turntable of the teapot, {args.overlap_frames} frames at {w}x{h} (camera orbit), wall clock, "
            "medians of 3 rounds:\n"
        )
        print("| run | s | / render only |")
        print("|---|---:|---:|")
        for row in overlap(args.overlap_size, args.overlap_frames):
            print(row)
        print()
    if not args.skip_batch:
        w, h = args.batch_size
        print(
            f"Batch: {args.meshes} small meshes (100-2,000 triangles, PLY/OBJ/STL) at {w}x{h}, hatch style; "
            "wall clock from the call to the last picture, worker start-up included; steady: pictures per "
            "second from the first picture to the last.\n"
        )
        print("| run | s | pictures/s | first picture after s | steady pictures/s | same pictures |")
        print("|---|---:|---:|---:|---:|---|")
        for row in throughput(args.meshes, args.batch_size, args.workers, args.skip_ray):
            print(row)
    return 0


if __name__ == "__main__":
    multiprocessing.freeze_support()
    sys.exit(main())
