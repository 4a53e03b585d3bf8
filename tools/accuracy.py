#!/usr/bin/env python3
"""What accuracy costs in time: every configuration of the quality knobs, rendered on fixed
scenes, against a float64 ground truth, with the GPU time of its frame.

    .venv/bin/python tools/accuracy.py [--size 160x120] [--quick] [--frames 5] [--repeats 8]
                                       [--out docs] [--device NAME]
    .venv/bin/python tools/accuracy.py --shadows [--size 320x240] [--repeats 3]   # cast shadows only

`--shadows` prints the table of docs/accuracy.md's "Cast shadows in the presets" (each
preset's shadow-map size and PCF kernel against the ray-cast twin, vkhatch/reference/shadows.py)
and writes nothing.

Knobs (every combination): supersampling 1, 2x2, 4x4 (the resolve pass box-filters it down);
the stroke filter (nearest, bilinear, exact, hardware, aniso); threshold antialiasing (none,
smooth).

Scenes: the teapot; the torus knot (UVs stretched about 20:1); the teapot with highlights
(specular material, light strokes on toned paper).

Ground truth: the G-buffer rasterized at 8x the size per side, read back,
run through the float64 twin (vkhatch/reference/hatching.py: exact filter, hard step, the
level of detail of the output pixel) and box-filtered 8x8 down.

Errors, on luminance (Rec. 709 weights) in [0, 1], averaged over the scenes: MAE; tone, the
MAE after a Gaussian blur of sigma 1.5 pixels (scipy.ndimage.gaussian_filter) of both; flicker,
over a slow camera orbit (0.5 degrees per frame), the mean absolute frame-to-frame difference
of the result minus that of the ground truth. Times: GPU timestamps of the frame's passes
(raster, classify, compute passes, resolve, readback; renderer.timings_ms), medians over
every frame rendered, and ratios against the pass-through floor (tools/bench.py FloorBench)
at the output size, measured in the same run.

Writes OUT/accuracy.md (the tables) and OUT/accuracy.png (the Pareto plot: needs matplotlib,
`pip install 'vkhatch[tools]'`; tools/setup.sh installs it).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter

sys.path.insert(0, str(Path(__file__).resolve().parent))  # tools/bench.py's floor
from bench import FloorBench, parse_size  # noqa: E402

from vkhatch import Camera, HatchingStyle, Light, Material, Renderer  # noqa: E402
from vkhatch.data.knot import torus_knot  # noqa: E402
from vkhatch.gpu.context import GpuContext  # noqa: E402
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.camera import fit_camera
from vkhatch.model.quality import QUALITIES
from vkhatch.model.style import ANTIALIAS, FILTERS
from vkhatch.model.tone import LUMINANCE
from vkhatch.reference.hatching import hatch  # noqa: E402
from vkhatch.reference.resolve import box_resolve  # noqa: E402

GENERATED_MARKER = "<!-- Below: the output of tools/accuracy.py (docs/accuracy.md), unchanged. -->"
GROUND_TRUTH_FACTOR = 8
SUPERSAMPLING = (1, 2, 4)
BLUR_SIGMA = 1.5  # pixels: the tone error, what the eye sees from a distance
ORBIT_STEP_DEG = 0.5  # per frame: a slow camera move


@dataclass(frozen=True)
class Config:
    supersample: int
    filter: str
    antialias: str

    @property
    def label(self) -> str:
        aa = ", smooth" if self.antialias == "smooth" else ""
        return f"{self.supersample}x{self.supersample} {self.filter}{aa}"


@dataclass(frozen=True)
class StudyScene:
    name: str
    mesh: object  # a mesh source (None: the teapot)
    style: HatchingStyle
    material: Material = Material()
    azimuth_deg: float = 30.0
    elevation_deg: float = 20.0


def scenes() -> list[StudyScene]:
    return [
        StudyScene("teapot", None, HatchingStyle()),
        StudyScene("knot", torus_knot(), HatchingStyle(), azimuth_deg=20.0, elevation_deg=35.0),
        StudyScene(
            "highlights", None, HatchingStyle(paper=(0.8, 0.78, 0.74), light_strokes=True),
            Material(specular=0.8, shininess=24.0), azimuth_deg=-30.0,
        ),
    ]  # fmt: skip


def all_configs(quick: bool = False) -> list[Config]:
    if quick:
        return [Config(k, f, a) for k, f, a in itertools.product((1, 2), ("nearest", "exact", "aniso"), ANTIALIAS)]
    return [Config(*c) for c in itertools.product(SUPERSAMPLING, FILTERS, ANTIALIAS)]


def cameras(scene: StudyScene, size: tuple[int, int], frames: int) -> list[Camera]:
    mesh = load_mesh(scene.mesh)
    aspect = size[0] / size[1]
    return [
        fit_camera(mesh, aspect, scene.azimuth_deg + i * ORBIT_STEP_DEG, scene.elevation_deg) for i in range(frames)
    ]


def luminance(picture: np.ndarray) -> np.ndarray:
    """(H, W) luminance in [0, 1] of a uint8 picture or a float one in [0, 1]."""
    values = picture.astype(np.float64)
    if picture.dtype == np.uint8:
        values /= 255.0
    return values[..., :3] @ LUMINANCE


def ground_truth(ctx: GpuContext, scene: StudyScene, size: tuple[int, int], views: Sequence[Camera]) -> list:
    """The float64 twin at GROUND_TRUTH_FACTOR x GROUND_TRUTH_FACTOR supersampling, per view:
    (H, W) luminance."""
    factor = GROUND_TRUTH_FACTOR
    big = (size[0] * factor, size[1] * factor)
    truths = []
    # The twin reads the G-buffer; the renderer runs the exact filter (its own picture is unused).
    with Renderer(big, context=ctx, style=scene.style) as renderer:
        renderer.set_material(scene.material)
        renderer.set_mesh(scene.mesh)
        for view in views:
            renderer.set_camera(view)
            renderer.render(light=Light())
            gbuffer = renderer.gbuffer_arrays()
            picture = hatch(
                gbuffer, renderer.stroke_pass.texture, scene.style, renderer.lighting, footprint_scale=float(factor)
            )
            truths.append(luminance(box_resolve(picture, factor)))
    return truths


def frame_ms(timings: dict[str, float]) -> float:
    return float(sum(timings.values()))


def errors(pictures: Sequence[np.ndarray], truths: Sequence[np.ndarray]) -> dict[str, float]:
    """MAE, tone (blurred) MAE of the first view, and the flicker over the views."""
    result, truth = luminance(pictures[0]), truths[0]
    mae = float(np.mean(np.abs(result - truth)))
    tone = float(np.mean(np.abs(gaussian_filter(result, BLUR_SIGMA) - gaussian_filter(truth, BLUR_SIGMA))))
    lum = [luminance(p) for p in pictures]
    if len(lum) > 1:
        change = np.mean([np.mean(np.abs(b - a)) for a, b in itertools.pairwise(lum)])
        truth_change = np.mean([np.mean(np.abs(b - a)) for a, b in itertools.pairwise(truths)])
        flicker = float(change - truth_change)
    else:
        flicker = 0.0
    return {"mae": mae, "tone": tone, "flicker": flicker}


def measure_scene(ctx, scene: StudyScene, size, configs: Sequence[Config], views, truths, repeats: int) -> dict:
    """Per configuration: errors, the fraction of pixels more than one 8-bit level off its own
    twin on the same G-buffer (first view), and the frame times (ms) of every frame rendered.
    One renderer per supersampling, all open together; every round renders each
    configuration once, so the machine's noise spreads over all of them alike."""
    out: dict[Config, dict] = {c: {"pictures": [], "times": []} for c in configs}
    renderers: dict[int, Renderer] = {}
    try:
        for config in configs:
            key = config.supersample
            if key not in renderers:
                renderer = Renderer(size, context=ctx, style=scene.style, supersample=key)
                renderers[key] = renderer
                renderer.set_material(scene.material)
                renderer.set_mesh(scene.mesh)
                renderer.set_lights(Light())

        def frame(config: Config, view: Camera) -> tuple[Renderer, np.ndarray]:
            renderer = renderers[config.supersample]
            renderer.set_style(dataclasses.replace(scene.style, filter=config.filter, antialias=config.antialias))
            renderer.set_camera(view)  # each frame rasterizes: whole frames are timed
            picture = renderer.render()
            out[config]["times"].append(frame_ms(renderer.timings_ms))
            return renderer, picture

        for config in configs:  # warm-up: every variant's first frame
            frame(config, views[0])
            out[config]["times"].clear()
        for index, view in enumerate(views):
            for config in configs:
                renderer, picture = frame(config, view)
                out[config]["pictures"].append(picture)
                if index == 0:
                    out[config]["twin_off"] = twin_off(renderer, config)
        for _ in range(repeats):
            for config in configs:
                frame(config, views[0])
    finally:
        for renderer in renderers.values():
            renderer.close()
    return {c: {**errors(m.pop("pictures"), truths), **m} for c, m in out.items()}


def twin_off(renderer: Renderer, config: Config) -> float:
    """The fraction of render pixels more than one level from the twin of the configuration
    (filter, antialiasing, supersampling's level of detail) on the frame's own G-buffer: what
    the GPU adds to the method's own error ("hardware" is held to the exact filter's twin)."""
    picture = renderer.image_arrays("color")[..., :3]
    reference = hatch(renderer.gbuffer_arrays(), renderer.stroke_pass.texture, renderer.style, renderer.lighting,
                      footprint_scale=float(config.supersample))  # fmt: skip
    return float(np.mean(np.abs(picture.astype(np.int16) - np.round(reference * 255)).max(axis=2) > 1))


def floor_ms(ctx, size, repeats: int) -> list[float]:
    """The pass-through floor over the whole output-size screen, on the teapot's G-buffer."""
    with Renderer(size, context=ctx, style=HatchingStyle()) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        bench = FloorBench(renderer, "all")
        try:
            return [bench.run_ms() for _ in range(max(repeats, 5))]
        finally:
            bench.close()


@dataclass
class Row:
    config: Config
    ms: float
    ratio: float
    mae: float
    tone: float
    flicker: float
    per_scene: dict[str, float]
    twin_off: float = 0.0
    front: bool = False


def summarize(results: dict[str, dict], floor: Sequence[float]) -> list[Row]:
    floor_median = statistics.median(floor)
    configs = next(iter(results.values())).keys()
    rows = []
    for config in configs:
        per = [results[s][config] for s in results]
        ms = statistics.median([t for p in per for t in p["times"]])
        rows.append(Row(
            config=config, ms=ms, ratio=ms / floor_median,
            mae=float(np.mean([p["mae"] for p in per])), tone=float(np.mean([p["tone"] for p in per])),
            flicker=float(np.mean([p["flicker"] for p in per])),
            per_scene={s: results[s][config]["mae"] for s in results},
            twin_off=float(np.mean([p["twin_off"] for p in per])),
        ))  # fmt: skip
    for row in rows:
        row.front = on_front(row, rows, "mae")
    return sorted(rows, key=lambda r: r.ms)


def on_front(row: Row, rows: Sequence[Row], metric: str) -> bool:
    """No other configuration is at least as fast and as accurate, and better in one."""
    mine = (row.ms, getattr(row, metric))
    return not any(
        o.ms <= mine[0] and getattr(o, metric) <= mine[1] and (o.ms, getattr(o, metric)) != mine for o in rows
    )


def preset_rows(rows: Sequence[Row]) -> list[tuple[str, Row | None]]:
    by_config = {(r.config.supersample, r.config.filter, r.config.antialias): r for r in rows}
    out = []
    for name, q in QUALITIES.items():
        out.append((name, by_config.get((q.supersample, q.filter, q.antialias))))
    return out


def markdown(rows: Sequence[Row], floor: Sequence[float], header: str, scene_names: Sequence[str]) -> str:
    lines = [header, ""]
    lines += [
        f"Floor (pass-through shader over the whole output-size screen): {statistics.median(floor):.2f} ms "
        f"median of {len(floor)}. Errors in luminance units (0-1), means over the scenes; "
        "flicker: frame-to-frame change minus the ground truth's; off twin: render pixels more than one 8-bit "
        "level from the configuration's own float64 twin on the same G-buffer. * = on the Pareto front "
        "(time, MAE).",
        "",
        "| configuration | frame ms | / floor | MAE | tone MAE | flicker | off twin | "
        + " | ".join(f"MAE {s}" for s in scene_names)
        + " | front |",
        "|---|---:|---:|---:|---:|---:|---:|" + "---:|" * len(scene_names) + "---|",
    ]
    for r in rows:
        scenes_cols = " | ".join(f"{r.per_scene[s]:.4f}" for s in scene_names)
        lines.append(
            f"| {r.config.label} | {r.ms:.2f} | {r.ratio:.2f}x | {r.mae:.4f} | {r.tone:.4f} | {r.flicker:+.4f} | "
            f"{r.twin_off:.3%} | {scenes_cols} | {'*' if r.front else ''} |"
        )
    lines += ["", "Quality presets (vkhatch/model/quality.py):", "",
              "| preset | configuration | frame ms | / floor | MAE | tone MAE | flicker |",
              "|---|---|---:|---:|---:|---:|---:|"]  # fmt: skip
    for name, r in preset_rows(rows):
        if r is None:
            lines.append(f"| {name} | not measured in this run | | | | | |")
        else:
            lines.append(
                f"| {name} | {r.config.label} | {r.ms:.2f} | {r.ratio:.2f}x | {r.mae:.4f} | {r.tone:.4f} | "
                f"{r.flicker:+.4f} |"
            )
    return "\n".join(lines) + "\n"


def plot(rows: Sequence[Row], path: Path, title: str) -> None:
    """Error against time, every configuration a point, the front highlighted."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 6.0), constrained_layout=True)
    markers = {"nearest": "v", "bilinear": "s", "exact": "o", "hardware": "D", "aniso": "^"}
    colours = {1: "tab:blue", 2: "tab:orange", 4: "tab:green"}
    for ax, metric, name in ((axes[0], "mae", "luminance MAE"), (axes[1], "tone", "tone MAE (blur sigma 1.5 px)")):
        for r in rows:
            filled = r.config.antialias == "smooth"
            ax.scatter(r.ms, getattr(r, metric), marker=markers[r.config.filter], s=46, facecolors=colours[r.config.supersample] if filled else "none",
                       edgecolors=colours[r.config.supersample], linewidths=1.2, zorder=3)  # fmt: skip
        front = sorted((r for r in rows if on_front(r, rows, metric)), key=lambda r: r.ms)
        ax.plot([r.ms for r in front], [getattr(r, metric) for r in front], "k-", lw=1, zorder=2)
        ax.scatter([r.ms for r in front], [getattr(r, metric) for r in front], s=120, facecolors="none",
                   edgecolors="k", linewidths=0.8, zorder=4)  # fmt: skip
        for i, (preset, r) in enumerate(preset_rows(rows)):
            if r is not None:
                ax.annotate(f"{preset}: {r.config.label}", (r.ms, getattr(r, metric)), fontsize=7,
                            xytext=(8, 10 if i % 2 == 0 else -14), textcoords="offset points", zorder=5,
                            arrowprops={"arrowstyle": "-", "lw": 0.5})  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("frame GPU time, ms (median; log scale)")
        ax.set_ylabel(f"{name} (log scale)")
        ax.grid(True, which="both", alpha=0.3)
    handles = [plt.Line2D([], [], ls="", marker=m, color="grey", label=f) for f, m in markers.items()]
    handles += [plt.Line2D([], [], ls="", marker="o", color=c, label=f"{k}x{k} supersampling")
                for k, c in colours.items()]  # fmt: skip
    handles += [plt.Line2D([], [], ls="", marker="o", mfc="none", color="k", label="hard step (hollow)"),
                plt.Line2D([], [], ls="", marker="o", color="k", label="smooth (filled)"),
                plt.Line2D([], [], color="k", marker="o", mfc="none", ms=10,
                           label="Pareto front of each panel (ringed)")]  # fmt: skip
    fig.legend(handles=handles, fontsize=7, loc="outside lower center", ncol=6)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def study(ctx, size, configs, frames: int, repeats: int, scene_list=None, log=print) -> tuple[list[Row], list, list]:
    scene_list = scenes() if scene_list is None else scene_list
    results = {}
    for scene in scene_list:
        views = cameras(scene, size, frames)
        start = time.perf_counter()
        truths = ground_truth(ctx, scene, size, views)
        log(f"{scene.name}: ground truth in {time.perf_counter() - start:.1f} s")
        start = time.perf_counter()
        results[scene.name] = measure_scene(ctx, scene, size, configs, views, truths, repeats)
        log(f"{scene.name}: {len(configs)} configurations in {time.perf_counter() - start:.1f} s")
    floor = floor_ms(ctx, size, repeats)
    return summarize(results, floor), floor, [s.name for s in scene_list]


def shadow_study(ctx, size: tuple[int, int], repeats: int) -> str:
    """Cast shadows per quality preset (map size, PCF kernel): a ground, a cube and a ball under
    one shadowed directional light, the lighting pass's intensity against the lighting twin
    with ray-cast visibility (vkhatch/reference/shadows.py), and what the map and the lighting
    cost (GPU medians; the light alternates between two directions, so every frame renders
    the map)."""
    import trimesh

    from vkhatch import Camera, Light, Scene, SceneObject, load_mesh
    from vkhatch.model.quality import QUALITIES as PRESETS
    from vkhatch.reference.shadows import shadowed_light

    def flat_box(extents):
        box = trimesh.creation.box(extents=extents)
        box.unmerge_vertices()
        return load_mesh(box)

    def at(y=0.0, x=0.0, z=0.0):
        m = np.eye(4)
        m[:3, 3] = (x, y, z)
        return m

    objects = (SceneObject(flat_box((6.0, 0.2, 6.0)), at(-0.1), "hatch", name="ground"),
               SceneObject(flat_box((1.0, 1.0, 1.0)), at(0.5), "hatch", name="cube"),
               SceneObject(load_mesh(trimesh.creation.icosphere(3, 0.5)), at(1.4, 1.2, 1.0), "hatch", name="ball"))  # fmt: skip
    camera = Camera(eye=(4.0, 5.0, 6.5), target=(0.0, 0.3, 0.0), fov_y_deg=40.0, near=0.5, far=30.0)
    lights = (Light((-0.6, 1.0, 0.35), shadows=True), Light((-0.5, 1.0, 0.45), shadows=True))
    rows = ["| preset | map | PCF | differing pixels | mean abs error | shadow map ms | lighting pass ms |",
            "|---|---:|---|---:|---:|---:|---:|"]  # fmt: skip
    for name, preset in PRESETS.items():
        with Renderer(size, context=ctx, fuse_lighting=False, quality=name) as renderer:
            renderer.set_scene(Scene(objects, lights=lights[:1], camera=camera))
            maps, lit = [], []
            for i in range(repeats + 1):
                renderer.set_lights((lights[i % 2],))
                renderer.render()
                maps.append(renderer.timings_ms["shadow_maps"])
                lit.append(sum(ms for key, ms in renderer.timings_ms.items() if key.startswith("lighting")))
            renderer.set_lights(lights[:1])
            renderer.render()
            gpu = renderer.image_arrays("light")[..., 0].astype(np.float64)
            gbuffer, lighting = renderer.gbuffer_arrays(), renderer.lighting
            twin, _, covered, *_ = shadowed_light(renderer.scene, gbuffer, lighting, camera.view_matrix(),
                                                 objects[0].style.ambient)  # fmt: skip
        error = np.abs(gpu - twin)[covered]
        kernel = 2 * preset.shadow_kernel + 1
        rows.append(f"| `{name}` | {preset.shadow_map}² | {kernel}x{kernel} | {np.mean(error > 0.01):.2%} | "
                    f"{error.mean():.4f} | {np.median(maps[1:]):.1f} | {np.median(lit[1:]):.1f} |")  # fmt: skip
    return "\n".join(rows)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", type=parse_size, default=None, help="output size (default 160x120; quick 80x60)")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 12 configurations, fewer frames")
    parser.add_argument("--frames", type=int, default=None, help="views of the camera orbit (default 5; quick 3)")
    parser.add_argument("--repeats", type=int, default=None, help="extra timed frames (default 8; quick 1)")
    parser.add_argument("--out", type=Path, default=Path("docs"), help="folder for accuracy.md and accuracy.png")
    parser.add_argument("--no-plot", action="store_true", help="write the tables only")
    parser.add_argument("--device", default=None)
    parser.add_argument("--shadows", action="store_true", help="only the cast-shadow section: print its table")
    parser.add_argument("--configs", default=None,
                        help="semicolon-separated configuration labels to run (e.g. '1x1 exact; 2x2 hardware, smooth'; default all)")  # fmt: skip
    args = parser.parse_args(argv)
    size = args.size or ((80, 60) if args.quick else (160, 120))
    frames = args.frames or (3 if args.quick else 5)
    repeats = args.repeats if args.repeats is not None else (1 if args.quick else 8)
    if args.shadows:
        with GpuContext(device=args.device) as ctx:
            print(shadow_study(ctx, args.size or (320, 240), repeats))
        return 0
    configs = all_configs(args.quick)
    if args.configs is not None:
        wanted = [label.strip() for label in args.configs.split(";")]
        unknown = sorted(set(wanted) - {c.label for c in configs})
        if unknown:
            parser.error(
                f"unknown configuration(s) {', '.join(map(repr, unknown))}; labels look like '2x2 exact, smooth'"
            )
        configs = [c for c in configs if c.label in wanted]
    start = time.perf_counter()
    with GpuContext(device=args.device) as ctx:
        rows, floor, names = study(ctx, size, configs, frames, repeats)
        device = f"{ctx.device_info.name}, driver {ctx.device_info.driver_info}"
    stamp = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    header = (
        f"**Accuracy vs time, {size[0]}x{size[1]}, on {device}, {stamp}** ({len(configs)} configurations x "
        f"{len(names)} scenes, {frames} views + {repeats} repeats each; ground truth: the float64 twin at "
        f"{GROUND_TRUTH_FACTOR}x{GROUND_TRUTH_FACTOR}; {time.perf_counter() - start:.0f} s)"
    )
    args.out.mkdir(parents=True, exist_ok=True)
    text = markdown(rows, floor, header, names)
    page = args.out / "accuracy.md"
    kept = page.read_text().split(GENERATED_MARKER)[0] if page.exists() and GENERATED_MARKER in page.read_text() else ""
    page.write_text(
        kept + (GENERATED_MARKER + "\n\n" if kept else "") + text
    )  # the page's prose above the marker stays
    print(text)
    if not args.no_plot:
        plot(rows, args.out / "accuracy.png", f"vkhatch accuracy vs time, {size[0]}x{size[1]}, {stamp}")
        print(f"wrote {args.out / 'accuracy.md'} and {args.out / 'accuracy.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
