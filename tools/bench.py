#!/usr/bin/env python3
"""Benchmark the teapot through the frame graph, in one process: raster, classification,
lighting (fused into the hatching pass, and as a pass of its own), hatching with both
filters, stroke lookup, the pass-through floor over the whole screen and over the covered
tiles, readback, whole and compute-only frames, an empty view, the NumPy reference, and a
three-object scene in three styles against each object alone, and the scene planner.

    .venv/bin/python tools/bench.py [--size 1920x1080] [--frames 15] [--device NAME] [--reference-runs 3]
                                    [--parts lookup,uv]  (only those rows besides the base ones)
    .venv/bin/python tools/bench.py --shadows-only   # only the cast-shadow rows (docs/benchmarks.md)

The machine this runs on is shared and noisy, so every row is a median over repeated
runs (with its spread), and every ratio compares numbers measured in this same run,
paired per iteration (each iteration measures every variant back to back).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from datetime import UTC, datetime

import numpy as np
import trimesh
from floor_pass import FloorPass  # noqa: E402 - tools/floor_pass.py, beside this script
from raster_floor import use_raster_floor  # noqa: E402 - tools/raster_floor.py, beside this script

from vkhatch import Camera, HatchingStyle, Light, Renderer, Scene, SceneObject, load_mesh, plan_scene
from vkhatch.app.cli import parse_size_arg
from vkhatch.errors import InputError
from vkhatch.gpu.commands import Fence, submit_and_wait
from vkhatch.graph.frame_graph import FrameGraph
from vkhatch.graph.pass_interface import FrameInputs
from vkhatch.model.presets import PRESETS
from vkhatch.plan.frame import gbuffer_pixel_bytes, plan_frame
from vkhatch.reference.hatching import hatch

WARMUP_ITERATIONS = 2
# Compute-only frames alternate between two lights, so every one of them really relights.
LIGHTS = (Light(), Light(direction=(0.55, 0.7, 0.45)))
GOALS = {  # measurement / its floor, at most
    "hatching pass (exact) / full-screen floor": 1.0,
    "light change / full-screen floor": 1.5,
    "whole frame / full-screen floor": 3.0,
    "hatching pass per covered tile / floor over the same tiles": 2.0,
    "outline pass / hatching pass (exact)": 0.35,
    "light change, hatch preset with outlines / light change": 1.4,
    "raster pass / raster floor": 1.2,
    "stroke-lookup pass (ink) / hatching pass (exact)": 1.3,
    "stroke-lookup pass (pencil) / hatching pass (exact)": 2.0,
    "hatching(uv = triplanar) / hatching(mesh UVs)": 1.3,
}
# What --parts can pick (default: all); the base rows (whole frame, light change, hatching
# pass (exact), the two floors) are always measured.
PARTS = ("raster", "filters", "uv", "lighting", "outline", "empty", "lookup", "reference", "scene", "shadows")
GBUFFER_GOAL = 24  # bytes per pixel of the default style's G-buffer, the raster's depth buffer included
SHADOW_GOAL = 1.3  # the three-object scene's whole frame with a shadowed light / without, at most
REFERENCE_GOAL = 20.0  # whole frame at least this many times faster than the NumPy reference


def parse_size(text: str) -> tuple[int, int]:
    """--size for the tools: the CLI's WIDTHxHEIGHT, its refusal as argparse's one-line error."""
    try:
        return parse_size_arg(text)
    except InputError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def wall_ms(action: Callable[[], object]) -> float:
    start = time.perf_counter()
    action()
    return (time.perf_counter() - start) * 1e3


class FloorBench:
    """The pass-through floor in a graph of its own over the renderer's G-buffer and tile
    lists: over the whole screen, or over the covered tiles only."""

    def __init__(self, renderer: Renderer, tiles: str) -> None:
        self.ctx = renderer.ctx
        FloorPass.compile()
        self.graph = FrameGraph(renderer.ctx, renderer.gbuffer, renderer.tiles)
        self.floor = FloorPass(renderer.ctx, renderer.style, tiles=tiles)
        self.graph.build([self.floor])
        self.graph.write_params(FrameInputs(renderer.style, renderer.lighting, renderer.width, renderer.height))
        self.fence = Fence(renderer.ctx)

    def run_ms(self) -> float:
        submit_and_wait(self.ctx, [self.graph.command], self.fence)
        return self.graph.timings_ms()["floor"]

    def close(self) -> None:
        self.fence.close()
        self.graph.close()


def rasterize(r: Renderer) -> float:
    """A whole frame: the camera "changes", so the mesh is rasterized and classified again."""
    r.set_camera(r.camera)
    frame = wall_ms(r.render)
    if "raster" not in r.timings_ms:
        raise RuntimeError("a frame after set_camera() did not rasterize")
    return frame


def relight(r: Renderer, i: int) -> float:
    frame = wall_ms(lambda: r.render(light=LIGHTS[i % 2]))
    if "raster" in r.timings_ms or "classify" in r.timings_ms:
        raise RuntimeError("a light-only frame rasterized or classified again")
    return frame


def measure_iteration(
    r: Renderer,
    split: Renderer,
    empty: Renderer,
    lined: Renderer,
    planar: dict,
    floors: dict,
    raster_floor: Renderer,
    i: int,
    s,
    parts: frozenset[str] = frozenset(PARTS),
) -> None:
    """One of each measurement, appended to s (a defaultdict(list)). `planar`: renderers by
    parametrization ("box", "triplanar"), whose G-buffers carry the object channels.
    `parts`: which of PARTS to measure besides the base rows (whole frame, light change,
    hatching pass (exact), the two floors)."""
    exact = dataclasses.replace(r.style, filter="exact")
    hardware = dataclasses.replace(r.style, filter="hardware")

    s["whole frame"].append(rasterize(r))
    s["raster pass"].append(r.timings_ms["raster"])
    if "raster" in parts:
        rasterize(raster_floor)  # the same mesh and attachments, a fragment shader computing nothing
        s["raster floor"].append(raster_floor.timings_ms["raster"])
    s["classification pass"].append(r.timings_ms["classify"])
    s["light change"].append(relight(r, i))
    s["hatching pass (exact)"].append(r.timings_ms["hatching"])
    s["paper pass"].append(r.timings_ms["paper"])
    s["readback copy"].append(r.timings_ms["readback"])
    s["covered tiles"].append(r.dispatched["hatching"])
    s["full-screen floor"].append(floors["all"].run_ms())
    s["floor over the covered tiles"].append(floors["covered"].run_ms())

    if "filters" in parts:
        r.set_style(hardware)
        r.render(light=LIGHTS[i % 2])
        s["hatching pass (hardware)"].append(r.timings_ms["hatching"])
        r.set_style(exact)

    # The object-space parametrizations: one projection (box) or up to three (triplanar).
    if "uv" in parts:
        for mode, renderer in planar.items():
            relight(renderer, i)
            s[f"hatching pass (uv = {mode})"].append(renderer.timings_ms["hatching"])
            # Paired with the mesh UVs' pass of this iteration (the goal's ratio).
            s[f"hatching pass (exact), beside uv = {mode}"].append(s["hatching pass (exact)"][-1])

    # Lighting as a pass of its own, writing the "light" image the hatching pass reads.
    if "lighting" in parts:
        s["light change, lighting pass of its own"].append(relight(split, i))
        s["lighting pass"].append(split.timings_ms["lighting"])
        s["hatching pass reading the light image"].append(split.timings_ms["hatching"])

    # The default style: hatching with outlines (one more pass over the covered tiles).
    if "outline" in parts:
        s["light change, hatch preset with outlines"].append(relight(lined, i))
        s["outline pass"].append(lined.timings_ms["outline"])
        rasterize(lined)  # the classification finds the edge tiles the outline pass walks from
        s["classification with the edge tiles (outlines)"].append(lined.timings_ms["classify"])

    # A view with no mesh pixel: every tile gets the paper, nothing else runs.
    if "empty" in parts:
        s["empty view: whole frame"].append(rasterize(empty))
        s["empty view: light change"].append(relight(empty, i))

    if "lookup" not in parts:
        return

    # A style change between two stroke-lookup presets (new single strokes and lookup texture
    # uploaded into the existing images, then compute + readback); it must not rasterize.
    # Both without outlines: a change of stroke look only.
    # Alternately to ink and to pencil (8 and 12 applications): each style's rows get every other iteration.
    lookup = {name: dataclasses.replace(PRESETS[name], outline=False) for name in LOOKUP_STYLES}
    to, other = LOOKUP_STYLES if i % 2 else LOOKUP_STYLES[::-1]
    r.set_style(lookup[other])
    r.render()
    s[f"style change to {to}"].append(wall_ms(lambda: r.render(style=lookup[to])))
    if "raster" in r.timings_ms:
        raise RuntimeError("a style change rasterized the mesh again")
    s[f"stroke-lookup pass ({to})"].append(r.timings_ms["lookup_hatching"])
    # Paired with the threshold hatching pass of this iteration (the goal's ratio).
    s[f"hatching pass (exact), beside {to}"].append(s["hatching pass (exact)"][-1])
    s[f"whole frame in {to}"].append(rasterize(r))
    # The threshold scheme with the lookup style's tone (its 8 or 12 applications, texture
    # size and levels): how much of the goal's ratio is the number of applications, not lookup.
    r.set_style(threshold_with_tone(exact, lookup[to]))
    r.render()
    relight(r, i)
    s[f"hatching pass with {to}'s tone"].append(r.timings_ms["hatching"])
    r.set_style(exact)


def threshold_with_tone(threshold: HatchingStyle, lookup: HatchingStyle) -> HatchingStyle:
    """The threshold style drawing with a lookup style's tone and stroke texture (applications,
    tone floor, texture size, levels, stroke width, coverage): the same work but for the lookup."""
    return dataclasses.replace(
        threshold,
        applications=lookup.tone.applications,
        tone_floor=lookup.tone.floor,
        texture_size=lookup.texture.size,
        texture_levels=lookup.texture.levels,
        stroke_width=lookup.texture.stroke_width,
        coverage=lookup.texture.coverage,
    )


STROKE_PASSES = ("hatching", "lookup_hatching")
LOOKUP_STYLES = ("ink", "pencil")  # the style-change rows, alternating


def scene_objects() -> tuple[SceneObject, ...]:
    """Three objects in three styles (without outlines: the stroke passes are measured)."""
    teapot, ball = load_mesh(None), load_mesh(trimesh.creation.icosphere(4, 1.0))
    styles = [dataclasses.replace(PRESETS[name], outline=False) for name in ("hatch", "ink", "pencil")]
    places = [(-2.0, 0.0, 1.0), (0.9, 0.0, 1.3), (3.2, 0.0, 0.7)]
    objects = []
    for (x, y, scale), style, mesh, name in zip(
        places, styles, (teapot, ball, teapot), ("teapot", "ball", "small"), strict=True
    ):
        transform = np.diag([scale, scale, scale, 1.0])
        transform[:2, 3] = (x, y)
        objects.append(SceneObject(mesh, transform, style, name=name))
    return tuple(objects)


def stroke_ms(r: Renderer) -> float:
    return sum(ms for name, ms in r.timings_ms.items() if name.split(":")[0] in STROKE_PASSES)


def stroke_tiles(r: Renderer) -> int:
    return sum(n for name, n in r.dispatched.items() if name.split(":")[0] in STROKE_PASSES)


def scene_bench(r: Renderer, frames: int) -> dict[str, list[float]]:
    """The scene's stroke passes (one per group, each over its group's tiles) against each
    object rendered alone from the same camera, paired per iteration; and plan_scene."""
    size = (r.width, r.height)
    scene = Scene(scene_objects())
    camera = plan_scene(scene, size).camera
    s: dict[str, list[float]] = defaultdict(list)
    renderers = [Renderer(size, context=r.ctx) for _ in range(4)]
    try:
        renderers[0].set_scene(Scene(scene.objects, camera=camera))
        for alone, obj in zip(renderers[1:], scene.objects, strict=True):
            alone.set_scene(Scene((obj,), camera=camera))
        for renderer in renderers:
            renderer.render()  # rasterize and classify once
        for i in range(WARMUP_ITERATIONS + frames):
            keep = i >= WARMUP_ITERATIONS
            frame = relight(renderers[0], i)
            alone_ms = []
            for alone in renderers[1:]:
                relight(alone, i)
                alone_ms.append(stroke_ms(alone))
            s2 = s if keep else defaultdict(list)
            s2["scene: light change"].append(frame)
            s2["scene: stroke passes"].append(stroke_ms(renderers[0]))
            s2["scene: stroke tiles"].append(stroke_tiles(renderers[0]))
            s2["alone: stroke passes, summed"].append(sum(alone_ms))
            s2["alone: stroke tiles, summed"].append(sum(stroke_tiles(a) for a in renderers[1:]))
            s2["plan_scene"].append(wall_ms(lambda: plan_scene(scene, size)))
    finally:
        for renderer in renderers:
            renderer.close()
    return s


def shadow_bench(ctx, size: tuple[int, int], frames: int) -> dict[str, list[float]]:
    """The three-object scene with one shadowed directional light against the same scene
    without shadows: whole frames (rasterized, and relit between two lights, so the shadowed
    one renders its 2048x2048 map every frame), paired per iteration."""
    scene = Scene(scene_objects())
    camera = plan_scene(scene, size).camera
    s: dict[str, list[float]] = defaultdict(list)
    with Renderer(size, context=ctx) as plain, Renderer(size, context=ctx) as shadowed:
        for renderer in (plain, shadowed):
            renderer.set_scene(Scene(scene.objects, camera=camera))
        for i in range(WARMUP_ITERATIONS + frames):
            s2 = s if i >= WARMUP_ITERATIONS else defaultdict(list)
            for renderer, cast in ((plain, False), (shadowed, True)):
                light = dataclasses.replace(LIGHTS[i % 2], shadows=cast)

                def frame(renderer=renderer, light=light) -> None:
                    renderer.set_lights((light,))
                    renderer.set_camera(camera)
                    renderer.render()

                s2[f"scene whole frame, {'one shadowed light' if cast else 'no shadows'}"].append(wall_ms(frame))
            s2["shadow-map render (GPU)"].append(shadowed.timings_ms["shadow_maps"])
        if shadowed.shadow_size != 2048:
            raise RuntimeError(f"the shadow map is {shadowed.shadow_size} texels, not 2048")
    return s


def print_shadow_rows(s: dict[str, list[float]], size: tuple[int, int]) -> None:
    print("### Cast shadows: the three-object scene, one directional light, 2048x2048 map, PCF 3x3")
    print()
    print("| measurement | median ms | IQR ms | min–max ms | n |")
    print("|---|---:|---:|---:|---:|")
    for name in s:
        print(f"| {name} | {' | '.join(spread(s[name]))} | {len(s[name])} |")
    print()
    value = ratio(s, "scene whole frame, one shadowed light", "scene whole frame, no shadows")
    at = "" if tuple(size) == (1920, 1080) else f" (the goal is for 1920x1080; this ran at {size[0]}x{size[1]})"
    print(f"- whole frame with one shadowed light / without: {value:.2f}x — goal at most {SHADOW_GOAL:g}x: "
          f"{met(value <= SHADOW_GOAL)}{at}")  # fmt: skip
    print()


def print_scene_rows(s: dict[str, list[float]], tiles_total: int) -> None:
    print("### A three-object scene (hatch, ink, pencil; no outlines)")
    print()
    print("| measurement | median | IQR | min–max | n |")
    print("|---|---:|---:|---:|---:|")
    for name in s:
        print(f"| {name} | {' | '.join(spread(s[name]))} | {len(s[name])} |")
    print()
    print(f"- scene stroke passes / each object alone, summed: "
          f"{ratio(s, 'scene: stroke passes', 'alone: stroke passes, summed'):.2f}x over "
          f"{statistics.median(s['scene: stroke tiles']):.0f} tiles against "
          f"{statistics.median(s['alone: stroke tiles, summed']):.0f} (of {tiles_total} in the frame; "
          f"three full-screen passes would run {3 * tiles_total})")  # fmt: skip
    print()


def spread(values: Sequence[float]) -> tuple[str, str, str]:
    """Median, interquartile range and min–max."""
    q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive") if len(values) > 1 else (values[0],) * 3
    return f"{statistics.median(values):.2f}", f"{q1:.2f}–{q3:.2f}", f"{min(values):.2f}–{max(values):.2f}"


def ratio(s, top: str, bottom: str) -> float:
    """Median of the per-iteration ratios top / bottom (paired: measured back to back)."""
    return statistics.median(a / b for a, b in zip(s[top], s[bottom], strict=True))


def met(ok: bool) -> str:
    return "met" if ok else "NOT met"


ROWS = [  # (sample key, how it was timed)
    ("raster pass", "GPU"),
    ("raster floor", "GPU"),
    ("classification pass", "GPU"),
    ("hatching pass (exact)", "GPU"),
    ("hatching pass (hardware)", "GPU"),
    ("hatching pass (uv = box)", "GPU"),
    ("hatching pass (uv = triplanar)", "GPU"),
    ("paper pass", "GPU"),
    ("readback copy", "GPU"),
    ("full-screen floor", "GPU"),
    ("floor over the covered tiles", "GPU"),
    ("lighting pass", "GPU"),
    ("hatching pass reading the light image", "GPU"),
    ("stroke-lookup pass (ink)", "GPU"),
    ("stroke-lookup pass (pencil)", "GPU"),
    ("hatching pass with ink's tone", "GPU"),
    ("hatching pass with pencil's tone", "GPU"),
    ("outline pass", "GPU"),
    ("classification with the edge tiles (outlines)", "GPU"),
    ("whole frame", "host"),
    ("light change", "host"),
    ("light change, lighting pass of its own", "host"),
    ("light change, hatch preset with outlines", "host"),
    ("empty view: whole frame", "host"),
    ("empty view: light change", "host"),
    ("style change to ink", "host"),
    ("style change to pencil", "host"),
    ("whole frame in ink", "host"),
    ("whole frame in pencil", "host"),
    ("NumPy reference, same G-buffer", "host"),
]


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=parse_size, default=(1920, 1080), help="WIDTHxHEIGHT (default 1920x1080)")
    parser.add_argument("--frames", type=int, default=15, help="measured iterations (default 15)")
    parser.add_argument("--device", default=None, help="Vulkan device: index or part of its name or driver")
    parser.add_argument("--reference-runs", type=int, default=3, help="NumPy reference runs (default 3)")
    parser.add_argument(
        "--parts", default=",".join(PARTS),
        help=f"comma-separated parts to measure besides the base rows (default all: {','.join(PARTS)})",
    )  # fmt: skip
    parser.add_argument("--shadows-only", action="store_true", help="only the cast-shadow rows (the scene with "
                        "and without a shadowed light)")  # fmt: skip
    args = parser.parse_args(argv)
    if args.frames < 1 or args.reference_runs < 1:
        parser.error("--frames and --reference-runs must be at least 1")
    parts = frozenset(part for part in args.parts.split(",") if part)
    if parts - set(PARTS):
        parser.error(f"unknown --parts {', '.join(sorted(parts - set(PARTS)))}: choose from {', '.join(PARTS)}")
    size = args.size
    width, height = size
    if args.shadows_only:
        with Renderer(size, device=args.device, validation=False) as r:
            device = r.ctx.device_info
            rows = shadow_bench(r.ctx, size, args.frames)
        date = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        print(f"## vkhatch benchmark (cast shadows): {width}x{height} on {device.name}, driver "
              f"{device.driver_info}, {date}, {args.frames} iterations after {WARMUP_ITERATIONS} warm-up")  # fmt: skip
        print()
        print_shadow_rows(rows, size)
        return

    s: dict[str, list[float]] = defaultdict(list)
    scene_rows = shadow_rows = None
    with (
        # The bare thresholding scheme (no outlines): the goals are about the hatching pass.
        Renderer(size, style=HatchingStyle(), device=args.device, validation=False) as r,
        Renderer(size, style=HatchingStyle(), context=r.ctx, fuse_lighting=False) as split,
        Renderer(size, style=HatchingStyle(), context=r.ctx) as empty,
        Renderer(size, style=PRESETS["hatch"], context=r.ctx) as lined,  # the default: with outlines
        Renderer(size, style=HatchingStyle(uv="box"), context=r.ctx) as box,
        Renderer(size, style=HatchingStyle(uv="triplanar"), context=r.ctx) as triplanar,
        Renderer(size, style=HatchingStyle(), context=r.ctx) as raster_floor,
    ):
        planar = {"box": box, "triplanar": triplanar}
        use_raster_floor(raster_floor)
        for renderer in (r, split, empty, lined, box, triplanar, raster_floor):
            renderer.set_mesh(None)
        camera = r.camera
        empty.set_camera(Camera(eye=camera.eye, target=tuple(2 * np.asarray(camera.eye) - camera.target)))
        for renderer in (r, split, empty, lined, box, triplanar):
            renderer.render()
        floors = {kind: FloorBench(r, kind) for kind in ("all", "covered")}
        try:
            for i in range(WARMUP_ITERATIONS):
                measure_iteration(r, split, empty, lined, planar, floors, raster_floor, i, defaultdict(list), parts)
            for i in range(args.frames):
                measure_iteration(r, split, empty, lined, planar, floors, raster_floor, i, s, parts)

            gbuffer = r.gbuffer_arrays()
            texture, style, lighting = r.stroke_pass.texture, r.style, r.lighting
            # Each reference run is paired with a whole frame measured right before it.
            for _ in range(args.reference_runs if "reference" in parts else 0):
                s["reference frame"].append(rasterize(r))
                start = time.perf_counter()
                hatch(gbuffer, texture, style, lighting)
                s["NumPy reference, same G-buffer"].append((time.perf_counter() - start) * 1e3)
            device = r.ctx.device_info
            empty_tiles = empty.dispatched
            if "scene" in parts:
                scene_rows = scene_bench(r, args.frames)
            if "shadows" in parts:
                shadow_rows = shadow_bench(r.ctx, size, args.frames)
        finally:
            for floor in floors.values():
                floor.close()

    covered = gbuffer["normal"][..., 3] > 0.5
    tiles_total = r.tiles.total
    date = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"## vkhatch benchmark: teapot {width}x{height} on {device.name}, driver {device.driver_info}, {date}")
    print()
    print(f"{args.frames} measured iterations after {WARMUP_ITERATIONS} warm-up ones, NumPy reference "
          f"{args.reference_runs} runs; times in ms. GPU: timestamps around the pass; host: wall clock of "
          f"the whole call (submit, wait, readback to numpy). The teapot covers {covered.mean():.1%} of the "
          f"pixels and {statistics.median(s['covered tiles']):.0f} of {tiles_total} 8x8 tiles "
          f"({statistics.median(s['covered tiles']) / tiles_total:.1%}); the empty view dispatches "
          f"{empty_tiles.get('hatching', 0)} hatching and {empty_tiles.get('paper', 0)} paper workgroups.")  # fmt: skip
    if parts != set(PARTS):
        print(f"Parts measured: {', '.join(part for part in PARTS if part in parts) or 'none'} (and the base rows).")
    print()
    print("| measurement | timed by | median ms | IQR ms | min–max ms | n |")
    print("|---|---|---:|---:|---:|---:|")
    for name, how in ROWS:
        if s[name]:
            print(f"| {name} | {how} | {' | '.join(spread(s[name]))} | {len(s[name])} |")
    print()

    ratios = {
        "hatching pass (exact) / full-screen floor": ("hatching pass (exact)", "full-screen floor"),
        "light change / full-screen floor": ("light change", "full-screen floor"),
        "whole frame / full-screen floor": ("whole frame", "full-screen floor"),
        "hatching pass per covered tile / floor over the same tiles": (
            "hatching pass (exact)", "floor over the covered tiles"
        ),
        "outline pass / hatching pass (exact)": ("outline pass", "hatching pass (exact)"),
        "light change, hatch preset with outlines / light change": (
            "light change, hatch preset with outlines", "light change"
        ),
        "raster pass / raster floor": ("raster pass", "raster floor"),
        # The lookup styles alternate: each is paired with the hatching pass of its own iteration.
        **{f"stroke-lookup pass ({name}) / hatching pass (exact)": (
            f"stroke-lookup pass ({name})", f"hatching pass (exact), beside {name}"
        ) for name in LOOKUP_STYLES},
        "hatching(uv = triplanar) / hatching(mesh UVs)": (
            "hatching pass (uv = triplanar)", "hatching pass (exact), beside uv = triplanar"
        ),
    }  # fmt: skip
    print("### Goals (medians of per-iteration ratios, same run)")
    print()
    for name, (top, bottom) in ratios.items():
        if s[top] and s[bottom]:
            value, goal = ratio(s, top, bottom), GOALS[name]
            print(f"- {name}: {value:.2f}x — goal at most {goal:g}x: {met(value <= goal)}")
    per_pixel = gbuffer_pixel_bytes(plan_frame(PRESETS["hatch"]).channels)
    print(f"- G-buffer bytes per pixel (style hatch, the depth buffer included): {per_pixel} — goal at most "
          f"{GBUFFER_GOAL}: {met(per_pixel <= GBUFFER_GOAL)}")  # fmt: skip
    if s["NumPy reference, same G-buffer"]:
        reference_ratio = statistics.median(
            a / b for a, b in zip(s["NumPy reference, same G-buffer"], s["reference frame"], strict=True)
        )
        print(f"- NumPy reference / whole frame: {reference_ratio:.1f}x — goal at least {REFERENCE_GOAL:g}x: "
              f"{met(reference_ratio >= REFERENCE_GOAL)}")  # fmt: skip
    print()
    print("### Other ratios")
    print()
    if "filters" in parts:
        hardware = ratio(s, "hatching pass (hardware)", "hatching pass (exact)")
        print(f"- hatching(hardware) / hatching(exact): {hardware:.2f}x")
    if "uv" in parts:
        print(f"- hatching(uv = box) / hatching(mesh UVs): "
              f"{ratio(s, 'hatching pass (uv = box)', 'hatching pass (exact)'):.2f}x")  # fmt: skip
    if "lighting" in parts:
        fused = ratio(s, "light change", "light change, lighting pass of its own")
        print(f"- light change, lighting fused / lighting pass of its own: {fused:.2f}x "
              f"(lighting pass {statistics.median(s['lighting pass']):.2f} ms + hatching reading it "
              f"{statistics.median(s['hatching pass reading the light image']):.2f} ms, against the fused "
              f"hatching pass {statistics.median(s['hatching pass (exact)']):.2f} ms)")  # fmt: skip
    if "empty" in parts:
        empty_ratio = ratio(s, "empty view: light change", "light change")
        print(f"- empty view light change / teapot light change: {empty_ratio:.2f}x")
    if s["stroke-lookup pass (ink)"] and s["stroke-lookup pass (pencil)"]:
        for name in LOOKUP_STYLES:
            toned = f"hatching pass with {name}'s tone"
            print(f"- stroke-lookup pass ({name}) / {toned} (the same applications, thresholded): "
                  f"{ratio(s, f'stroke-lookup pass ({name})', toned):.2f}x; {toned} / hatching pass (exact): "
                  f"{ratio(s, toned, f'hatching pass (exact), beside {name}'):.2f}x")  # fmt: skip
        for name in LOOKUP_STYLES:
            print(f"- style change to {name} / whole frame in {name}: "
                  f"{ratio(s, f'style change to {name}', f'whole frame in {name}'):.2f}x")  # fmt: skip
        # Consecutive iterations (the two styles alternate): pencil's 12 applications against ink's 8.
        pairs = zip(s["stroke-lookup pass (pencil)"], s["stroke-lookup pass (ink)"], strict=False)
        print(f"- stroke-lookup pass pencil / ink (consecutive iterations): "
              f"{statistics.median(a / b for a, b in pairs):.2f}x")  # fmt: skip
    print()
    if scene_rows is not None:
        print_scene_rows(scene_rows, tiles_total)
    if shadow_rows is not None:
        print_shadow_rows(shadow_rows, size)
    print("(Accuracy against a float64 ground truth, every quality knob: tools/accuracy.py.)")


if __name__ == "__main__":
    main()
