"""`vkhatch render [MESH] -o out.png --size 1920x1080 --light x,y,z`
`vkhatch turntable [MESH] -o spin.mp4 --frames 120 --fps 30 --orbit camera|light`
`vkhatch batch INPUT... -o OUTDIR [--workers N] [--ray [ADDRESS]] [--force]`

Bad input ends with one line on stderr naming the problem, exit status 2, and no
output file (pictures and videos are written to a temporary file and renamed into place);
3 for a device failure; 130 when interrupted (Ctrl-C or SIGTERM; no output is left).
`batch` exits 1 when some files failed (each reported, the others rendered).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import re
import sys
import threading
import tomllib
import typing
import warnings
from pathlib import Path

import numpy as np
import vulkan as vk

from vkhatch.app.animation import MAX_FPS, MIN_FPS, ORBITS, check_output, orbit, progress_bar
from vkhatch.app.animation import run_turntable as encode_turntable
from vkhatch.app.batch import MANIFEST, BatchSettings, collect_jobs, is_scene_job, validation_lines, write_manifest
from vkhatch.app.batch import run_batch as run_jobs
from vkhatch.app.viewer.server import MAX_PAGES, Viewer, serve
from vkhatch.app.viewer.state import MAX_SIDE, MIN_SIDE, ViewSource
from vkhatch.checks import path_exists
from vkhatch.errors import DeviceError, InputError, VkhatchError
from vkhatch.gpu import validation
from vkhatch.gpu.context import list_devices
from vkhatch.gpu.drivers import default_device
from vkhatch.io.mesh_file import load_mesh, mesh_formats
from vkhatch.io.output import write_image_atomically
from vkhatch.io.scene_file import is_scene_file, load_scene
from vkhatch.io.style_file import style_named
from vkhatch.model.camera import Camera, camera_toward, empty_picture_reason, fit_camera
from vkhatch.model.light import Light, Material
from vkhatch.model.presets import PRESETS, with_brush_text
from vkhatch.model.quality import QUALITIES, apply_quality
from vkhatch.model.scene import Scene
from vkhatch.model.style import STYLE_FIELDS
from vkhatch.passes.brush import brush_texture_for
from vkhatch.plan.frame import explain, plan_frame
from vkhatch.plan.scene import explain_scene, plan_scene, scene_framing, scene_quality
from vkhatch.plan.settings import frame_settings, quality_supersample
from vkhatch.plan.shadows import shadow_rows
from vkhatch.rendering.renderer import Renderer, render
from vkhatch.textures import SINGLE_STROKE_KINDS, load_stroke_image

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"}
EXIT_SOME_FAILED, EXIT_INPUT, EXIT_DEVICE, EXIT_INTERRUPTED = 1, 2, 3, 130


SIZE_PATTERN = re.compile(r"\s*(-?[0-9]+)\s*x\s*(-?[0-9]+)\s*", re.ASCII)


def parse_size_arg(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT in ASCII digits ('²' and other Unicode digits are refused, not crashed on)."""
    found = SIZE_PATTERN.fullmatch(text.lower().replace("×", "x"))
    if not found:
        raise InputError(f"--size must look like 1920x1080, got {text!r}")
    width, height = int(found.group(1)), int(found.group(2))
    if width <= 0 or height <= 0:  # the device limit is checked when the renderer has a device
        raise InputError(f"image size must be positive, got {width}x{height}")
    return width, height


def parse_light_arg(text: str) -> Light:
    """x,y,z[,intensity]: a directional light toward x,y,z (world space);
    point:x,y,z[,intensity[,range]]: a point light at x,y,z."""
    point = text.startswith("point:")
    body = text[len("point:") :] if point else text
    usage = "--light must be x,y,z[,intensity] or point:x,y,z[,intensity[,range]]"
    try:
        values = [float(v) for v in body.split(",")]
    except ValueError:
        raise InputError(f"{usage}, got {text!r}") from None
    if len(values) < 3 or len(values) > (5 if point else 4):
        raise InputError(f"{usage}, got {text!r}")
    intensity = values[3] if len(values) > 3 else Light.intensity
    if point:
        return Light(position=tuple(values[:3]), intensity=intensity, range=values[4] if len(values) > 4 else None)
    return Light(direction=tuple(values[:3]), intensity=intensity)


def casting(lights) -> tuple[Light, ...]:
    """The lights, every one casting shadows (--shadows)."""
    import dataclasses

    return tuple(dataclasses.replace(light, shadows=True) for light in lights)


def parse_color_arg(option: str, text: str) -> tuple[float, float, float]:
    """r,g,b in [0, 1], or a grey level g."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{option} must be r,g,b (or one grey value) in [0, 1], got {text!r}") from None
    if len(values) == 1:
        values *= 3
    if len(values) != 3 or not all(0.0 <= v <= 1.0 for v in values):
        raise InputError(f"{option} must be r,g,b (or one grey value) in [0, 1], got {text!r}")
    return tuple(values)


def parse_specular_arg(text: str) -> tuple[float, float]:
    """strength[,shininess]"""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"--specular must be strength[,shininess], got {text!r}") from None
    if len(values) not in (1, 2):
        raise InputError(f"--specular must be strength[,shininess], got {text!r}")
    return values[0], values[1] if len(values) == 2 else Material.shininess


class OneLineParser(argparse.ArgumentParser):
    """Usage mistakes are bad input too: one line naming the problem, exit status 2."""

    def error(self, message: str):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# A value that argparse would read as an option: a minus, then a digit, a point or inf / nan
# (`-3,2,5`, `-.5`, `-1e300`, `-inf`). argparse takes only plain numbers such as -3 as values.
NEGATIVE_VALUE = re.compile(r"-(\.?[0-9]|inf|nan)", re.IGNORECASE)


def value_options(parser: argparse.ArgumentParser) -> dict[str | None, dict[str, bool]]:
    """For the top-level parser (None) and each subcommand: its option strings -> whether the
    option takes one value."""

    def of(p: argparse.ArgumentParser) -> dict[str, bool]:
        return {o: a.nargs is None for a in p._actions for o in a.option_strings}

    table: dict[str | None, dict[str, bool]] = {None: of(parser)}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            table.update({name: of(sub) for name, sub in action.choices.items()})
    return table


def takes_value(option: str, options: dict[str, bool]) -> bool:
    """Whether `option` as typed names an option taking one value: exactly, or as the unique
    prefix argparse accepts for it (`--cam` for `--camera`)."""
    if option in options:
        return options[option]
    if not option.startswith("--") or "=" in option:
        return False
    matches = [o for o in options if o.startswith(option)]
    return len(matches) == 1 and options[matches[0]]


def join_negative_values(argv: list[str], parser: argparse.ArgumentParser | None = None) -> list[str]:
    """`--camera -3,2,5` would read as an option to argparse (it takes only plain numbers like -3
    as values): pass a value that starts with a minus as `--camera=-3,2,5`, for every option
    that takes a value, spelled out or abbreviated (`--cam -3,2,5`)."""
    table = value_options(parser or build_parser())
    options = table[None]
    out: list[str] = []
    for i, arg in enumerate(argv):
        if arg == "--":  # after `--` everything is positional
            return out + argv[i:]
        if options is table[None] and arg in table and not arg.startswith("-"):
            options = table[arg]  # the subcommand's options from here on
        if out and NEGATIVE_VALUE.match(arg) and takes_value(out[-1], options) and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={arg}" if out[-1].startswith("--") else f"{out[-1]}{arg}"  # -o-1.png
        else:
            out.append(arg)
    return out


def package_version() -> str:
    """The installed package's version, or the checkout's pyproject.toml where it is not installed."""
    try:
        return importlib.metadata.version("vkhatch")
    except importlib.metadata.PackageNotFoundError:
        pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
        return tomllib.loads(pyproject.read_text())["project"]["version"]


def style_options() -> list[tuple[str, str, dict]]:
    """(HatchingStyle flat field, option, add_argument keywords) of every style setting the
    schema gives a command-line option: its type, its choices (a Literal's values) and its help."""
    types = {"number": float, "integer": int}
    options = []
    for entry in STYLE_FIELDS:
        meta = entry.meta
        if meta.get("cli") is None:
            continue
        kwargs: dict = {"help": meta["help"]}
        if meta["kind"] == "boolean":
            kwargs["action"] = argparse.BooleanOptionalAction
        elif typing.get_origin(entry.hint) is typing.Literal:
            kwargs["choices"] = typing.get_args(entry.hint)
        elif meta["kind"] in types:
            kwargs["type"] = types[meta["kind"]]
        options.append((entry.name, f"--{meta['cli']}", kwargs))
    return options


STYLE_OPTIONS = style_options()
STYLE_DESTS = tuple((name, option[2:].replace("-", "_")) for name, option, _ in STYLE_OPTIONS)


def add_look_options(parser: argparse.ArgumentParser) -> None:
    """The options that choose how a picture looks (render, turntable and batch share them)."""
    parser.add_argument(
        "--light",
        action="append",
        help="a light: x,y,z[,intensity] toward a directional light, or point:x,y,z[,intensity[,range]] "
        "(world space, +y up); repeat for more",
    )
    parser.add_argument(
        "--shadows",
        action="store_true",
        help="every light casts shadows (hatched like any other tone); a scene file's lights too",
    )
    parser.add_argument(
        "--style",
        default=None,
        help="a preset (hatch, pencil, ink, charcoal, brush, dots, pointillism, mosaic, oil) or a .toml style file "
        "(default: hatch; for a scene file: each object's own)",
    )
    parser.add_argument(
        "--stroke",
        action="append",
        help="a single-stroke image (PNG) or built-in stroke name to draw with; repeat to mix (lookup styles)",
    )
    parser.add_argument(
        "--background", help="paper colour r,g,b (or one grey) in [0, 1]: the page and, unless --color, the surface"
    )
    parser.add_argument(
        "--specular",
        help="specular strength[,shininess] (Blinn-Phong); highlights are drawn as light strokes",
    )
    parser.add_argument("--color", help="the mesh's base colour r,g,b in [0, 1]; the surface takes it")
    parser.add_argument(
        "--shades", action="store_true", help="stroke colours as darker / lighter shades of the base colour"
    )
    for _, option, kwargs in STYLE_OPTIONS:  # from the style's schema (vkhatch.model.style.setting)
        parser.add_argument(option, default=None, **kwargs)
    parser.add_argument(
        "--quality",
        choices=tuple(QUALITIES),
        default=None,
        help="quality preset: supersampling, filter, antialiasing (docs/accuracy.md)",
    )
    parser.add_argument(
        "--brush-text", default=None, help="paint with a word brush: uni-coloured strokes in the form of TEXT"
    )
    parser.add_argument(
        "--brush-scale", type=float, default=None, help="brush-texture repeats per mesh UV unit (brush styles)"
    )
    parser.add_argument(
        "--device", default=None, help="Vulkan device index or part of its name or driver (default: newest lavapipe)"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="vkhatch", description="Pen-and-ink hatching of 3D meshes on Vulkan.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    render = commands.add_parser("render", help="render a mesh to a picture")
    render.add_argument(
        "mesh",
        nargs="?",
        help="any mesh file trimesh reads, or a scene file .toml/.glb/.gltf (default: the Utah teapot)",
    )
    render.add_argument("-o", "--output", default="teapot.png", help="picture to write (default: teapot.png)")
    render.add_argument("--size", default="1920x1080", help="WIDTHxHEIGHT in pixels (default: 1920x1080)")
    render.add_argument(
        "--camera",
        help="eye_x,eye_y,eye_z[,target_x,target_y,target_z[,fov]]: a fixed camera (world space, +y up; "
        "the target defaults to the mesh's centre, the vertical field of view to 35 degrees); "
        "default: frame the whole mesh",
    )
    add_look_options(render)
    turntable = commands.add_parser("turntable", help="render a camera or light orbit to MP4, GIF or PNG frames")
    turntable.add_argument(
        "mesh",
        nargs="?",
        help="any mesh file trimesh reads, or a scene file .toml/.glb/.gltf (default: the Utah teapot)",
    )
    turntable.add_argument(
        "-o", "--output", default="turntable.mp4", help="spin.mp4, spin.gif, or a folder for numbered PNG frames"
    )
    turntable.add_argument("--size", default="960x540", help="WIDTHxHEIGHT in pixels (default: 960x540)")
    turntable.add_argument("--frames", type=int, default=120, help="number of frames (default: 120)")
    turntable.add_argument("--fps", type=float, default=30.0, help="frames per second (default: 30)")
    turntable.add_argument(
        "--orbit",
        choices=ORBITS,
        default="camera",
        help="camera: the camera circles the mesh, the lights go with it (a turntable); "
        "light: the lights circle the mesh, only the compute passes re-run (default: camera)",
    )
    turntable.add_argument("--degrees", type=float, default=360.0, help="how far the orbit turns (default: 360)")
    turntable.add_argument("--elevation", type=float, default=22.0, help="camera elevation in degrees (default: 22)")
    turntable.add_argument("--quiet", action="store_true", help="no progress bar and no summary line")
    add_look_options(turntable)
    batch = commands.add_parser("batch", help="render every mesh file of files, folders and globs to OUTDIR")
    batch.add_argument(
        "inputs",
        nargs="+",
        metavar="INPUT",
        help="mesh files, .toml scene files, folders (searched recursively), globs",
    )
    batch.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="folder for the pictures and manifest")
    batch.add_argument("--size", default="1920x1080", help="WIDTHxHEIGHT in pixels (default: 1920x1080)")
    batch.add_argument("--workers", type=int, default=None, help="worker processes (default: 1; with --ray: the CPUs)")
    batch.add_argument(
        "--ray",
        nargs="?",
        const="",
        default=None,
        metavar="ADDRESS",
        help="run as Ray tasks: on a local Ray runtime, or the cluster at ADDRESS (needs vkhatch[ray])",
    )
    batch.add_argument("--force", action="store_true", help="render again even where a complete picture exists")
    batch.add_argument("--quiet", action="store_true", help="no progress bar and no summary line")
    add_look_options(batch)
    plan = commands.add_parser("plan", help="print what a frame would run and allocate, without rendering")
    plan.add_argument("scene", nargs="?", help="a scene file (.toml, .glb, .gltf) or a mesh: plan that scene")
    plan.add_argument(
        "--style", default=None, help="a preset or a .toml style file (default: hatch; for a scene: each object's own)"
    )
    plan.add_argument("--size", default="1920x1080", help="WIDTHxHEIGHT in pixels (default: 1920x1080)")
    plan.add_argument("--json", action="store_true", help="JSON lines instead of a table")
    plan.add_argument("--quality", choices=tuple(QUALITIES), default=None, help="a quality preset")
    plan.add_argument("--shadows", action="store_true", help="every light casts shadows (the maps are planned)")
    for _, option, kwargs in STYLE_OPTIONS:  # as render's: --uv, --outline, --filter, ... (a scene: every object's)
        plan.add_argument(option, default=None, **kwargs)
    view = commands.add_parser("view", help="an interactive viewer in the browser (docs/viewer.md)")
    view.add_argument("scene", nargs="?", help="a mesh file or a .toml scene file (default: the Utah teapot)")
    view.add_argument(
        "--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1, this machine only)"
    )
    view.add_argument("--port", type=int, default=8765, help="port to listen on (default: 8765; 0: any free port)")
    view.add_argument("--size", default="640x360", help="the picture's first size, WIDTHxHEIGHT (default: 640x360)")
    view.add_argument(
        "--style",
        action="append",
        help="a preset or a .toml style file the page may pick (repeatable; the first is shown first); "
        "the page reads no other file",
    )
    view.add_argument("--max-pages", type=int, default=MAX_PAGES, help=f"pages open at once (default: {MAX_PAGES})")
    view.add_argument("--no-browser", action="store_true", help="print the address only; open no browser")
    view.add_argument(
        "--device", default=None, help="Vulkan device index or part of its name or driver (default: newest lavapipe)"
    )
    commands.add_parser("devices", help="list Vulkan devices with their drivers; the default is marked")
    commands.add_parser("formats", help="list the mesh formats this installation reads")
    return parser


def print_plan(args: argparse.Namespace) -> None:
    """The frame plan for a style (or a scene file) at a size: passes, allocations with
    their bytes, what is left out and why. Makes no Vulkan object."""
    size = parse_size_arg(args.size)
    if args.scene is not None:
        if not is_scene_file(Path(args.scene)):  # a mesh: the one-object scene
            scene = Scene.single(load_mesh(args.scene), style_named(args.style or "hatch"))
        else:
            scene = load_scene(args.scene)
            if args.style is not None:  # --style replaces every object's
                scene = scene.with_every_object(style=style_named(args.style))
        if args.quality is not None or planned_style_changes(args):  # as `vkhatch render SCENE`: every object's
            import dataclasses

            scene = dataclasses.replace(
                scene, objects=tuple(dataclasses.replace(o, style=planned_style(args, o.style))
                                     for o in scene.objects),
            )  # fmt: skip
        if args.shadows:
            import dataclasses

            scene = dataclasses.replace(scene, lights=casting(scene.lights))
        factor = quality_supersample(scene_quality(scene))
        rows = explain_scene(plan_scene(scene, size, supersample=factor))
        count = len(scene.objects)
        title = f"plan: scene {args.scene!r} ({count} object{'s' if count != 1 else ''}) at {size[0]}x{size[1]}"
        title += supersampled_at(size, factor)
    else:
        style = planned_style(args, style_named(args.style or "hatch"))
        supersample = quality_supersample(args.quality) if args.quality is not None else None
        settings = frame_settings(style, None, supersample)
        style, factor = settings.style, settings.supersample
        # Supersampled: every image at the render size, factor x the picture's per side.
        rows = explain(plan_frame(style, supersample=factor), style, (size[0] * factor, size[1] * factor))
        if args.shadows:  # the default light casts: its map instead of the "left out" row
            rows = [row for row in rows if row.name != "shadow maps"] + shadow_rows(casting((Light(),)), args.quality)
        title = f"plan: style {args.style or 'hatch'!r} at {size[0]}x{size[1]}{supersampled_at(size, factor)}"
    print_plan_rows(rows, title, args.json)


def planned_style_changes(args: argparse.Namespace) -> dict:
    """The style options given to `vkhatch plan` (--uv, --outline, ...), by style field."""
    return {name: getattr(args, dest) for name, dest in STYLE_DESTS if getattr(args, dest) is not None}


def planned_style(args: argparse.Namespace, style):
    """`style` as `vkhatch render` would draw it with plan's --quality and style options: the
    quality preset first, the options given over it (--filter overrides the preset's)."""
    import dataclasses

    return dataclasses.replace(apply_quality(style, args.quality), **planned_style_changes(args))


def supersampled_at(size: tuple[int, int], factor: int) -> str:
    """The plan title's note on supersampling (nothing without it)."""
    if factor == 1:
        return ""
    return f" (rendered at {size[0] * factor}x{size[1] * factor}, {factor}x{factor} supersampling)"


def print_plan_rows(rows, title: str, as_json: bool) -> None:
    """Plan rows as a table with a byte total, or as JSON lines."""
    import json

    if as_json:
        for row in rows:
            print(json.dumps({"kind": row.kind, "name": row.name, "detail": row.detail, "bytes": row.bytes}))
        return
    print(title)
    print(f"{'kind':9} {'name':18} {'bytes':>12}  detail")
    for row in rows:
        size_text = f"{row.bytes:,}" if row.bytes else ""
        print(f"{row.kind:9} {row.name:18} {size_text:>12}  {row.detail}")
    total = sum(row.bytes for row in rows)
    print(f"{'total':9} {'':18} {total:>12,}  bytes allocated at this size (stroke textures not counted)")


def print_formats() -> None:
    """Each mesh format trimesh has a loader for: readable here, or the package it needs."""
    for name, package in mesh_formats().items():
        print(f"{name:8} {'reads' if package is None else f'needs package {package} (not installed)'}")


def check_strokes(style) -> None:
    """A lookup style's stroke images are read now, so a bad one fails before any device work."""
    if style.hatching.scheme != "lookup":
        return
    for entry in style.hatching.strokes:
        if entry in SINGLE_STROKE_KINDS:
            continue
        if not path_exists(entry, "stroke image"):
            raise InputError(
                f"unknown stroke {entry!r}: built-in strokes are {', '.join(SINGLE_STROKE_KINDS)}, or give a PNG file"
            )
        load_stroke_image(entry)


def empty_picture_warning(image: np.ndarray, style, mesh, size: tuple[int, int], camera=None) -> str | None:
    """One line saying why, when the picture is the bare page and the mesh explains it
    (degenerate faces, nothing in view, too small); None otherwise."""
    paper = np.round(np.asarray(style.colours.paper) * 255.0)
    if np.abs(image.astype(np.float64) - paper).max() > 1.0:
        return None  # something was drawn
    camera = camera or fit_camera(mesh, size[0] / size[1])  # the framing render() uses without --camera
    reason = empty_picture_reason(mesh, camera, size)
    return None if reason is None else f"the picture is empty: {reason}"


def look_options_given(args: argparse.Namespace) -> bool:
    """Whether any look option (add_look_options, but --device) was given."""
    names = ("light", "shadows", "style", "stroke", "background", "specular", "color", "shades", "quality", "brush_text",
             "brush_scale", *(dest for _, dest in STYLE_DESTS))  # fmt: skip
    return any(getattr(args, name, None) not in (None, False, []) for name in names)


def look_from_args(args: argparse.Namespace):
    """The style, material and lights the look options ask for (checked, before any device work)."""
    lights = [parse_light_arg(text) for text in args.light] if args.light else None
    if getattr(args, "shadows", False):
        lights = list(casting(lights or [Light()]))
    style = restyle_from_args(args, style_named(args.style or "hatch"))
    return style, material_from_args(args, Material()), lights


def restyle_from_args(args: argparse.Namespace, style):
    """`style` changed by the look options given (all but --style, --light and --device),
    its strokes and brush images read now so that a bad one fails before any device work."""
    import dataclasses

    changes = {name: getattr(args, dest) for name, dest in STYLE_DESTS if getattr(args, dest) is not None}
    style = apply_quality(style, args.quality)  # --filter / --antialias override it
    if args.stroke:
        changes["strokes"] = tuple(args.stroke)
        if style.hatching.scheme != "lookup":  # strokes are drawn by the lookup scheme: switch only its settings
            ink = PRESETS["ink"]
            scheme_fields = ("scheme", "stroke_width", "texture_levels", "coverage")
            style = dataclasses.replace(style, **{name: getattr(ink, name) for name in scheme_fields})
    if args.background is not None:
        changes["paper"] = parse_color_arg("--background", args.background)
    if args.specular is not None:
        changes["light_strokes"] = parse_specular_arg(args.specular)[0] > 0
    if args.color is not None:
        changes["surface"] = "base"
    if args.shades:
        changes.update(surface="base", stroke_colors="shades")
    style = dataclasses.replace(style, **changes)
    if args.brush_text is not None:
        style = with_brush_text(style, args.brush_text)
    if args.brush_scale is not None:
        if style.brush is None:
            raise InputError("--brush-scale needs a brush style (pointillism, mosaic, oil, or --brush-text)")
        style = dataclasses.replace(style, brush=dataclasses.replace(style.brush, scale=args.brush_scale))
    check_strokes(style)
    if style.brush is not None:
        brush_texture_for(style)  # a bad brush image fails before any device work
    return style


def material_from_args(args: argparse.Namespace, material: Material) -> Material:
    """`material` changed by --specular and --color, where given."""
    import dataclasses

    if args.specular is not None:
        strength, shininess = parse_specular_arg(args.specular)
        material = dataclasses.replace(material, specular=strength, shininess=shininess)
    if args.color is not None:
        material = dataclasses.replace(material, color=parse_color_arg("--color", args.color))
    return material


def scene_from_args(args: argparse.Namespace, path: Path):
    """A scene file with the command line's options over it: --style replaces every object's
    style, the other look options change each object's style and material, --light replaces
    the file's lights, --camera its camera, --background its paper."""
    import dataclasses

    scene = load_scene(path)
    given = style_named(args.style) if args.style is not None else None
    styles: dict = {}  # each distinct style is changed (and its images read) once
    objects = []
    for obj in scene.objects:
        base = given if given is not None else obj.style
        if base not in styles:
            styles[base] = restyle_from_args(args, base)
        objects.append(dataclasses.replace(obj, style=styles[base], material=material_from_args(args, obj.material)))
    lights = tuple(parse_light_arg(text) for text in args.light) if args.light else scene.lights
    if getattr(args, "shadows", False):
        lights = casting(lights)
    bounds = scene.bounds
    center, radius = bounds.mean(axis=0), float(np.linalg.norm(bounds[1] - bounds[0]) / 2)
    given_camera = getattr(args, "camera", None)  # `render` has --camera, `turntable` orbits its own
    camera = parse_camera_arg(given_camera, center, radius) if given_camera else scene.camera
    paper = parse_color_arg("--background", args.background) if args.background is not None else scene.paper
    return Scene(objects=tuple(objects), lights=lights, camera=camera, paper=paper)


def parse_camera_arg(text: str, center: np.ndarray, radius: float) -> Camera:
    """eye[,target[,fov]] as 3, 6 or 7 numbers; the target defaults to `center`; near and far
    are fitted around the sphere of `radius` about `center` (what is drawn)."""
    usage = "--camera must be eye_x,eye_y,eye_z[,target_x,target_y,target_z[,fov]]"
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{usage}, got {text!r}") from None
    if len(values) not in (3, 6, 7):
        raise InputError(f"{usage}, got {text!r}")
    target = tuple(values[3:6]) if len(values) >= 6 else tuple(float(v) for v in center)
    fov = values[6] if len(values) == 7 else Camera.fov_y_deg
    return camera_toward(tuple(values[:3]), target, center, radius, fov=fov)


def run_render(args: argparse.Namespace) -> None:
    output = Path(args.output)
    if output.suffix.lower() not in IMAGE_SUFFIXES:
        raise InputError(f"output {str(output)!r} must end in one of {', '.join(sorted(IMAGE_SUFFIXES))}")
    if not output.parent.is_dir():
        raise InputError(f"output folder {str(output.parent)!r} does not exist")
    size = parse_size_arg(args.size)

    if args.mesh is not None and is_scene_file(Path(args.mesh)):
        render_scene_file(args, output, size)
        return
    style, material, lights = look_from_args(args)
    mesh = load_mesh(args.mesh)
    camera = parse_camera_arg(args.camera, mesh.center, mesh.radius) if args.camera else None
    image = render(mesh, size=size, light=lights, style=style, camera=camera, device=args.device, material=material)
    warning = empty_picture_warning(image, style, mesh, size, camera)
    write_image_atomically(output, image)
    if warning:
        print(f"vkhatch: warning: {warning}", file=sys.stderr)
    print(f"wrote {output} ({size[0]}x{size[1]})")


def render_scene_file(args: argparse.Namespace, output: Path, size: tuple[int, int]) -> None:
    """`vkhatch render scene.toml`: every object in its own style, in one frame."""
    scene = scene_from_args(args, Path(args.mesh))
    with Renderer(size, device=args.device, quality=scene_quality(scene)) as renderer:
        renderer.set_scene(scene)
        image = renderer.render()
        drawn = renderer.scene_plan.drawn
    write_image_atomically(output, image)
    if not drawn:
        print("vkhatch: warning: the picture is empty: every object is outside the camera's view", file=sys.stderr)
    print(f"wrote {output} ({size[0]}x{size[1]}, {len(scene.objects)} objects)")


def run_turntable(args: argparse.Namespace) -> None:
    import math

    output, kind = check_output(args.output)
    size = parse_size_arg(args.size)
    if args.frames < 1 or args.frames > 100_000:
        raise InputError(f"--frames must be from 1 to 100000, got {args.frames}")
    if not (math.isfinite(args.fps) and MIN_FPS <= args.fps <= MAX_FPS):
        raise InputError(f"--fps must be a number in [{MIN_FPS:g}, {MAX_FPS:g}], got {args.fps:g}")
    for option, value in (("--degrees", args.degrees), ("--elevation", args.elevation)):
        if not math.isfinite(value):
            raise InputError(f"{option} must be a finite number, got {value:g}")
    if not -89.0 <= args.elevation <= 89.0:
        raise InputError(f"--elevation must be in [-89, 89] degrees, got {args.elevation:g}")

    if args.mesh is not None and is_scene_file(Path(args.mesh)):  # every object in its own style
        scene = scene_from_args(args, Path(args.mesh))
        frames = orbit(scene_framing(scene), size, args.frames, args.orbit, scene.lights, args.degrees, args.elevation)
        with Renderer(size, device=args.device, quality=scene_quality(scene)) as renderer:
            renderer.set_scene(scene)
            result = encode_turntable(renderer, frames, output, args.fps, progress=False if args.quiet else None)
    else:
        style, material, lights = look_from_args(args)
        mesh = load_mesh(args.mesh)
        frames = orbit(mesh, size, args.frames, args.orbit, lights, args.degrees, args.elevation)
        with Renderer(size, style=style, device=args.device) as renderer:
            renderer.set_material(material)
            renderer.set_mesh(mesh)
            result = encode_turntable(renderer, frames, output, args.fps, progress=False if args.quiet else None)
    if not args.quiet:
        what = "PNG frames" if kind == "folder" else kind.upper()
        print(
            f"wrote {output} ({what}, {result.frames} frames, {size[0]}x{size[1]}, {args.fps:g} fps) in "
            f"{result.wall_s:.1f} s: rendering {result.render_s:.1f} s, encoding {result.encode_s:.1f} s alongside"
        )


def looks_like_path(text: str) -> bool:
    return bool(text) and (Path(text).exists() or any(c in text for c in "*?["))


def run_batch(args: argparse.Namespace) -> int:
    inputs = list(args.inputs)
    address = args.ray
    if address is not None and looks_like_path(address):  # `--ray meshes/ -o out`: a path, not an address
        inputs.insert(0, address)
        address = ""
    size = parse_size_arg(args.size)
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError(f"--workers must be from 1 to 256, got {args.workers}")
    style, material, lights = look_from_args(args)
    jobs = collect_jobs(inputs, args.output)

    if any(map(is_scene_job, jobs)) and look_options_given(args):
        print("vkhatch: note: scene files keep their objects' own styles, materials and lights; "
              "the look options apply to the mesh files", file=sys.stderr)  # fmt: skip
    outdir = Path(args.output)
    made = not outdir.exists()
    try:
        outdir.mkdir(exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot make output folder {str(outdir)!r}: {exc.strerror or exc}") from None
    settings = BatchSettings(
        size=size, style=style, material=material, lights=tuple(lights) if lights else None, device=args.device
    )

    bar = progress_bar(len(jobs), "batch", enabled=False if args.quiet else None, unit="file")

    def report(record: dict) -> None:
        bar.update(1)
        if record.get("fatal"):
            return  # no renderer could be made: the batch stops, reported once below
        if record["status"] == "failed":
            error = record["error"]
            named = error if record["input"] in error else f"{record['input']}: {error}"
            bar.write(f"vkhatch: error: {named} (skipped)", file=sys.stderr)
        for line in validation_lines(record):
            bar.write(f"vkhatch: validation: {line}", file=sys.stderr)

    summary = None
    try:
        summary = run_jobs(
            jobs,
            settings,
            workers=args.workers or 1,
            force=args.force,
            ray=address is not None,
            ray_address=address or None,
            on_record=report,
        )
    finally:
        bar.close()
    if summary.stopped_by == "input":  # settings no renderer takes (a size beyond the device's): refused whole
        if summary.rendered == 0 and made:
            with contextlib.suppress(OSError):
                outdir.rmdir()  # nothing was rendered into it
        else:
            write_manifest(outdir / MANIFEST, summary.records)
        raise InputError(summary.stopped)
    write_manifest(outdir / MANIFEST, summary.records)
    if summary.stopped:
        print(f"vkhatch: device error: {summary.stopped.removeprefix('device error: ')}", file=sys.stderr)
    if not args.quiet:
        rate = summary.rendered / summary.wall_s if summary.wall_s > 0 else 0.0
        print(
            f"{summary.rendered} rendered, {summary.skipped} skipped (complete), {summary.failed} failed of "
            f"{len(jobs)} files in {summary.wall_s:.1f} s ({rate:.1f} pictures/s); manifest {outdir / MANIFEST}"
        )
    if summary.stopped:
        return EXIT_DEVICE
    return EXIT_SOME_FAILED if summary.failed else 0


def run_view(args: argparse.Namespace) -> None:
    """`vkhatch view`: serve the viewer until interrupted (vkhatch/app/viewer)."""
    size = parse_size_arg(args.size)
    if not all(MIN_SIDE <= side <= MAX_SIDE for side in size):
        raise InputError(f"--size must be from {MIN_SIDE} to {MAX_SIDE} pixels per side, got {size[0]}x{size[1]}")
    if not 0 <= args.port <= 65535:
        raise InputError(f"--port must be from 0 to 65535, got {args.port}")
    if not 1 <= args.max_pages <= 64:
        raise InputError(f"--max-pages must be from 1 to 64, got {args.max_pages}")
    source = ViewSource(args.scene, args.style or [])
    viewer = Viewer(source, size=size, max_pages=args.max_pages, device=args.device)
    try:
        serve(viewer, args.host, args.port, open_browser=not args.no_browser)
    except OSError as exc:  # the port is taken, the host is not this machine's
        raise InputError(f"cannot listen on {args.host}:{args.port}: {exc.strerror or exc}") from None


def report_validation_messages() -> None:
    """With VKHATCH_VALIDATION=1, show what the validation layer reported."""
    for message in validation.take_all():
        print(f"vkhatch: validation: {message}", file=sys.stderr)


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Python warnings (numpy's, the stroke generator's) as one line each, not two with source."""
    print(f"vkhatch: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv, parser))
    with warnings.catch_warnings():
        warnings.showwarning = _one_line_warning
        try:
            return run_command(args)
        finally:
            report_validation_messages()  # after a failure too: what the layer saw may explain it


@contextlib.contextmanager
def interrupt_on_sigterm():
    """SIGTERM interrupts like Ctrl-C, so temporary outputs are removed either way."""
    import signal

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_command(args: argparse.Namespace) -> int:
    """Run one subcommand; bad input and device failures become one line and an exit status."""
    try:
        if args.command == "plan":
            print_plan(args)
        elif args.command == "devices":
            devices = list_devices()
            default = default_device(devices) if devices else None
            for device in devices:
                print(device.line() + ("  <- default" if device.index == default else ""))
        elif args.command == "formats":
            print_formats()
        elif args.command == "view":
            with interrupt_on_sigterm():
                run_view(args)
        elif args.command == "turntable":
            with interrupt_on_sigterm():
                run_turntable(args)
        elif args.command == "batch":
            with interrupt_on_sigterm():
                return run_batch(args)
        else:
            run_render(args)
    except KeyboardInterrupt:
        print("vkhatch: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except InputError as exc:
        print(f"vkhatch: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (DeviceError, VkhatchError) as exc:
        print(f"vkhatch: device error: {exc}", file=sys.stderr)
        return EXIT_DEVICE
    except vk.VkError as exc:
        print(f"vkhatch: device error: Vulkan call failed with {type(exc).__name__}", file=sys.stderr)
        return EXIT_DEVICE
    except OSError as exc:
        print(f"vkhatch: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return EXIT_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main())
