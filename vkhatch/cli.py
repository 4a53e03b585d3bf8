"""`vkhatch render [MESH] -o out.png --size 1920x1080 --light x,y,z`

Bad input ends with one line on stderr naming the problem, exit status 2, and no
output file (pictures are written to a temporary file and renamed into place).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import vulkan as vk

from vkhatch.errors import DeviceError, InputError, VkhatchError
from vkhatch.scene import Light, Material

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"}
EXIT_INPUT, EXIT_DEVICE = 2, 3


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


def write_image_atomically(path: Path, image: np.ndarray) -> None:
    """Write through a temporary file in the same folder, so a failure leaves no partial file.
    A failure names `path`, not the temporary file."""
    import imageio.v3 as iio

    if path.is_dir():
        raise InputError(f"output {str(path)!r} is a folder")
    tmp: str | None = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".vkhatch-", suffix=path.suffix, dir=path.parent)  # short: any name fits
        os.close(fd)
        iio.imwrite(tmp, image, extension=path.suffix.lower())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a picture gets the usual mode
        os.replace(tmp, path)
    except OSError as exc:
        raise InputError(f"cannot write output {str(path)!r}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            Path(tmp).unlink()


class OneLineParser(argparse.ArgumentParser):
    """Usage mistakes are bad input too: one line naming the problem, exit status 2."""

    def error(self, message: str):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def join_negative_values(argv: list[str]) -> list[str]:
    """`--light -1,0,1` would read as an option to argparse: pass it as `--light=-1,0,1`."""
    out: list[str] = []
    for arg in argv:
        if out and out[-1] == "--light" and arg.startswith("-") and (arg[1:2].isdigit() or arg[1:2] == "."):
            out[-1] = f"--light={arg}"
        else:
            out.append(arg)
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="vkhatch", description="Pen-and-ink hatching of 3D meshes on Vulkan.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    render = commands.add_parser("render", help="render a mesh to a picture")
    render.add_argument("mesh", nargs="?", help="any mesh file trimesh reads (default: the Utah teapot)")
    render.add_argument("-o", "--output", default="teapot.png", help="picture to write (default: teapot.png)")
    render.add_argument("--size", default="1920x1080", help="WIDTHxHEIGHT in pixels (default: 1920x1080)")
    render.add_argument(
        "--light",
        action="append",
        help="a light: x,y,z[,intensity] toward a directional light, or point:x,y,z[,intensity[,range]] "
        "(world space, +y up); repeat for more",
    )
    render.add_argument(
        "--style",
        default="hatch",
        help="a preset (hatch, pencil, ink, charcoal, brush, dots, pointillism, mosaic, oil) or a .toml style file "
        "(default: hatch)",
    )
    render.add_argument(
        "--stroke",
        action="append",
        help="a single-stroke image (PNG) or built-in stroke name to draw with; repeat to mix (lookup styles)",
    )
    render.add_argument(
        "--background", help="paper colour r,g,b (or one grey) in [0, 1]: the page and, unless --color, the surface"
    )
    render.add_argument(
        "--specular",
        help="specular strength[,shininess] (Blinn-Phong); highlights are drawn as light strokes",
    )
    render.add_argument("--color", help="the mesh's base colour r,g,b in [0, 1]; the surface takes it")
    render.add_argument(
        "--shades", action="store_true", help="stroke colours as darker / lighter shades of the base colour"
    )
    render.add_argument("--ambient", type=float, default=None, help="ambient intensity in [0, 1] (default 0.1)")
    render.add_argument("--scale", type=float, default=None, help="stroke-texture repeats per mesh UV unit (default 1)")
    render.add_argument("--seed", type=int, default=None, help="stroke texture seed (default 0)")
    render.add_argument("--filter", choices=("exact", "hardware"), default=None, help="stroke texture filtering")
    render.add_argument(
        "--outline",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="draw silhouette and crease lines (default: as the style says; hatch and ink do)",
    )
    render.add_argument("--outline-width", type=float, default=None, help="line width in pixels at 1080p (default 3)")
    render.add_argument(
        "--brush-text", default=None, help="paint with a word brush: uni-coloured strokes in the form of TEXT"
    )
    render.add_argument(
        "--brush-scale", type=float, default=None, help="brush-texture repeats per mesh UV unit (brush styles)"
    )
    render.add_argument("--device", default=None, help="Vulkan device index or part of its name (default: lavapipe)")
    commands.add_parser("devices", help="list Vulkan devices with their drivers; the default is marked")
    commands.add_parser("formats", help="list the mesh formats this installation reads")
    return parser


def print_formats() -> None:
    """Each mesh format trimesh has a loader for: readable here, or the package it needs."""
    from vkhatch.scene import mesh_formats

    for name, package in mesh_formats().items():
        print(f"{name:8} {'reads' if package is None else f'needs package {package} (not installed)'}")


def check_strokes(style) -> None:
    """A lookup style's stroke images are read now, so a bad one fails before any device work."""
    from vkhatch.textures import SINGLE_STROKE_KINDS, load_stroke_image

    if style.scheme != "lookup":
        return
    for entry in style.strokes:
        if entry in SINGLE_STROKE_KINDS:
            continue
        if not Path(entry).exists():
            raise InputError(
                f"unknown stroke {entry!r}: built-in strokes are {', '.join(SINGLE_STROKE_KINDS)}, or give a PNG file"
            )
        load_stroke_image(entry)


def empty_picture_warning(image: np.ndarray, style, mesh, size: tuple[int, int]) -> str | None:
    """One line saying why, when the picture is the bare page and the mesh explains it
    (degenerate faces, nothing in view, too small); None otherwise."""
    from vkhatch.scene import empty_picture_reason, fit_camera

    paper = np.round(np.asarray(style.paper) * 255.0)
    if np.abs(image.astype(np.float64) - paper).max() > 1.0:
        return None  # something was drawn
    reason = empty_picture_reason(mesh, fit_camera(mesh, size[0] / size[1]), size)  # the framing render() uses
    return None if reason is None else f"the picture is empty: {reason}"


def run_render(args: argparse.Namespace) -> None:
    import dataclasses

    from vkhatch.passes.brush import brush_texture_for
    from vkhatch.presets import PRESETS, style_named, with_brush_text
    from vkhatch.renderer import render
    from vkhatch.scene import load_mesh

    output = Path(args.output)
    if output.suffix.lower() not in IMAGE_SUFFIXES:
        raise InputError(f"output {str(output)!r} must end in one of {', '.join(sorted(IMAGE_SUFFIXES))}")
    if not output.parent.is_dir():
        raise InputError(f"output folder {str(output.parent)!r} does not exist")
    size = parse_size_arg(args.size)
    lights = [parse_light_arg(text) for text in args.light] if args.light else None
    options = (
        ("ambient", args.ambient), ("uv_scale", args.scale), ("seed", args.seed), ("filter", args.filter),
        ("outline", args.outline), ("outline_width", args.outline_width),
    )  # fmt: skip
    changes = {key: value for key, value in options if value is not None}
    style = style_named(args.style)
    if args.stroke:
        changes["strokes"] = tuple(args.stroke)
        if style.scheme != "lookup":  # strokes are drawn by the lookup scheme: switch only its settings
            ink = PRESETS["ink"]
            scheme_fields = ("scheme", "stroke_width", "texture_levels", "coverage")
            style = dataclasses.replace(style, **{name: getattr(ink, name) for name in scheme_fields})
    material = Material()
    if args.background is not None:
        changes["paper"] = parse_color_arg("--background", args.background)
    if args.specular is not None:
        strength, shininess = parse_specular_arg(args.specular)
        material = dataclasses.replace(material, specular=strength, shininess=shininess)
        changes["light_strokes"] = strength > 0
    if args.color is not None:
        material = dataclasses.replace(material, color=parse_color_arg("--color", args.color))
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
    mesh = load_mesh(args.mesh)
    image = render(mesh, size=size, light=lights, style=style, device=args.device, material=material)
    warning = empty_picture_warning(image, style, mesh, size)
    write_image_atomically(output, image)
    if warning:
        print(f"vkhatch: warning: {warning}", file=sys.stderr)
    print(f"wrote {output} ({size[0]}x{size[1]})")


def report_validation_messages() -> None:
    """With VKHATCH_VALIDATION=1, show what the validation layer reported."""
    from vkhatch.gpu import validation

    for message in validation.take_all():
        print(f"vkhatch: validation: {message}", file=sys.stderr)


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Python warnings (numpy's, the stroke generator's) as one line each, not two with source."""
    print(f"vkhatch: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
    with warnings.catch_warnings():
        warnings.showwarning = _one_line_warning
        try:
            return run_command(args)
        finally:
            report_validation_messages()  # after a failure too: what the layer saw may explain it


def run_command(args: argparse.Namespace) -> int:
    """Run one subcommand; bad input and device failures become one line and an exit status."""
    try:
        if args.command == "devices":
            from vkhatch.gpu.context import list_devices
            from vkhatch.gpu.drivers import default_device

            devices = list_devices()
            default = default_device(devices) if devices else None
            for device in devices:
                print(device.line() + ("  <- default" if device.index == default else ""))
        elif args.command == "formats":
            print_formats()
        else:
            run_render(args)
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
