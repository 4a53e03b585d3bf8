"""The command line: a picture on success; one line, non-zero exit, no file on bad input."""

from __future__ import annotations

import re
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
from cli_harness import run_in_process, run_subprocess

ROOT = Path(__file__).resolve().parents[1]


def vkhatch(*args: str, cwd, env: dict[str, str] | None = None):
    """The command as a real process, importing this checkout's vkhatch."""
    return run_subprocess(list(args), cwd, env=env)


def in_process(*args: str, cwd):
    """The command through vkhatch.app.cli.main in this process (tests/cli_harness.py), which
    reports what a real process does (tests/test_fuzz.py runs samples both ways) without
    starting one. The parametrized tests below run their first case as a real process too."""
    return run_in_process(list(args), cwd)


def test_render_default_teapot(tmp_path):
    result = vkhatch(
        "render", "-o", "out.png", "--size", "160x90", "--light", "1,1,1", "--light", "-1,0,1,0.3", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # the suite sets VKHATCH_VALIDATION=1: the CLI ran validated and clean
    picture = iio.imread(tmp_path / "out.png")
    assert picture.shape == (90, 160, 3)
    assert (picture < 128).mean() > 0.02  # strokes were drawn
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]  # no temporary files left


def _write(path, text):
    path.write_text(text)
    return str(path)


BAD_INPUT = [
    ("missing file", lambda d: ["render", str(d / "nope.obj")], "does not exist"),
    ("unreadable mesh", lambda d: ["render", _write(d / "bad.obj", "this is not a mesh\n")], "bad.obj"),
    ("not a mesh format", lambda d: ["render", _write(d / "x.qqq", "1 2 3")], "cannot read mesh"),
    ("NaN vertices", lambda d: ["render", _write(d / "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")], "NaN"),
    ("zero size", lambda d: ["render", "--size", "0x100"], "must be positive"),
    ("over the device limit", lambda d: ["render", "--size", "100000x10"], "exceeds the device limit"),
    ("malformed size", lambda d: ["render", "--size", "big"], "--size must look like"),
    ("malformed light", lambda d: ["render", "--light", "1,2"], "--light must be"),
    ("zero light", lambda d: ["render", "--light", "0,0,0"], "zero vector"),
    ("bad output type", lambda d: ["render", "-o", str(d / "out.xyz")], "must end in"),
    ("output is a folder", lambda d: ["render", "-o", str(d)], "must end in"),
    ("unknown style", lambda d: ["render", "--style", "nope"], "unknown style 'nope'"),
    ("unknown stroke", lambda d: ["render", "--stroke", "nope"], "unknown stroke 'nope'"),
    ("bad seed", lambda d: ["render", "--seed", "-1"], "seed must be a non-negative integer"),
    (
        "too large coordinates",
        lambda d: ["render", _write(d / "big.obj", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")],
        "float32",
    ),
]


@pytest.mark.parametrize("case, args, message", BAD_INPUT)
def test_bad_input_is_one_line_and_leaves_no_file(tmp_path, case, args, message):
    out = tmp_path / "out.png"
    argv = args(tmp_path)
    if "-o" not in argv:
        argv += ["-o", str(out)]
    run = vkhatch if case == BAD_INPUT[0][0] else in_process
    result = run(*argv, cwd=tmp_path)
    assert result.returncode == 2, case
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert not out.exists()
    assert not list(tmp_path.glob(".*.png*")) and not list(tmp_path.glob("*.xyz"))


def test_devices_lists_at_least_one(tmp_path):
    result = vkhatch("devices", cwd=tmp_path)
    assert result.returncode == 0 and result.stdout.startswith("0: ")


CLI_PRESETS = ["hatch", "pencil", "ink", "charcoal", "brush", "dots"]


@pytest.mark.parametrize("style", CLI_PRESETS)
def test_every_preset_renders(tmp_path, style):
    run = vkhatch if style == CLI_PRESETS[0] else in_process
    result = run("render", "--style", style, "-o", "out.png", "--size", "96x64", cwd=tmp_path)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert (iio.imread(tmp_path / "out.png") < 200).any()


def test_user_stroke_image_and_style_file(tmp_path):
    stroke = np.zeros((20, 80, 2), np.uint8)
    stroke[6:14, 4:76, 1] = 255  # grey+alpha: a black bar
    iio.imwrite(tmp_path / "bar.png", stroke)
    (tmp_path / "mine.toml").write_text('base = "ink"\nstrokes = ["bar.png"]\nink = [0.5, 0.0, 0.0]\n')
    for args in (["--stroke", "bar.png"], ["--style", "mine.toml"]):
        result = vkhatch("render", *args, "-o", "out.png", "--size", "96x64", cwd=tmp_path)
        assert result.returncode == 0, result.stderr
    picture = iio.imread(tmp_path / "out.png").astype(int)
    assert ((picture[..., 0] - picture[..., 2]) > 40).any()  # red ink from the style file


def test_lights_background_specular_and_colour_options(tmp_path):
    result = vkhatch(
        "render", "-o", "out.png", "--size", "96x64", "--background", "0.6", "--specular", "0.9,30",
        "--light", "-0.5,0.8,0.6", "--light", "point:3,4,5,0.5,20", "--color", "0.8,0.3,0.2", "--shades",
        cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0 and result.stderr == "", result.stderr
    picture = iio.imread(tmp_path / "out.png").astype(int)
    assert (picture[0, 0] == 153).all()  # the page is the --background grey
    assert ((picture[..., 0] - picture[..., 2]) > 40).mean() > 0.1  # the teapot takes the base colour


BAD_LIGHTING = [
    (["--light", "point:1,2"], "--light must be"),
    (["--light", "point:1,2,3,1,0"], "light range must be a positive number"),
    (["--background", "2"], "--background must be r,g,b"),
    (["--color", "red"], "--color must be r,g,b"),
    (["--specular", "1,2,3"], "--specular must be strength"),
    (["--specular", "1,0.5"], "shininess must be in"),
]


@pytest.mark.parametrize("args, message", BAD_LIGHTING)
def test_bad_lighting_options(tmp_path, args, message):
    run = vkhatch if args == BAD_LIGHTING[0][0] else in_process
    result = run("render", *args, "-o", "out.png", "--size", "32x32", cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert not (tmp_path / "out.png").exists()


def test_stroke_option_keeps_a_threshold_style_files_settings(tmp_path):
    (tmp_path / "red.toml").write_text("paper = [1.0, 0.0, 0.0]\n")
    result = vkhatch(
        "render", "--style", "red.toml", "--stroke", "dotted", "-o", "out.png", "--size", "48x32", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert tuple(iio.imread(tmp_path / "out.png")[0, 0]) == (255, 0, 0)


def test_light_with_a_leading_decimal_point(tmp_path):
    result = vkhatch("render", "--light", "-.5,1,1", "-o", "out.png", "--size", "32x32", cwd=tmp_path)
    assert result.returncode == 0, result.stderr


def test_no_vulkan_driver_is_a_one_line_device_error(tmp_path):
    """The loader finds no driver: exit 3, the hint, and the result code by its Vulkan name."""
    nowhere = str(tmp_path / "no_driver.json")
    result = vkhatch("devices", cwd=tmp_path, env={"VK_DRIVER_FILES": nowhere, "VK_ICD_FILENAMES": nowhere})
    assert result.returncode == 3
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and re.fullmatch(
        r"vkhatch: device error: cannot create a Vulkan instance \(VK_ERROR_[A-Z_]+\): is a Vulkan driver installed\?",
        lines[0],
    ), result.stderr


def test_formats_lists_what_reads_and_what_needs_a_package(tmp_path, monkeypatch):
    from trimesh.exceptions import ExceptionWrapper
    from trimesh.exchange import load as loaders

    result = run_in_process(["formats"], tmp_path)
    assert result.returncode == 0 and result.stderr == ""
    rows = dict(line.split(None, 1) for line in result.stdout.splitlines())
    for name in ("obj", "ply", "stl", "off", "glb", "gltf", "3mf"):
        assert rows[name] == "reads", rows
    assert "stl_ascii" not in rows and "xyz" not in rows  # an internal name; points only
    # A loader whose optional import failed is listed with the package it needs.
    monkeypatch.setitem(
        loaders.mesh_loaders, "3mf", ExceptionWrapper(ModuleNotFoundError("No module named 'networkx'"))
    )
    rows = dict(line.split(None, 1) for line in run_in_process(["formats"], tmp_path).stdout.splitlines())
    assert rows["3mf"] == "needs package networkx (not installed)"


def test_a_unicode_digit_in_the_size_is_one_line(tmp_path):
    result = run_in_process(["render", "--size", "²x2", "-o", str(tmp_path / "out.png")], tmp_path)
    assert (result.returncode, result.crash) == (2, "")
    assert result.stderr == "vkhatch: error: --size must look like 1920x1080, got '²x2'\n"
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_output_names_the_path_given(tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        candidates = [folder / "out.png", Path("/sys/vkhatch-test.png")]  # root writes anywhere but /sys
        out = next((p for p in candidates if p.parent.is_dir() and not _writable(p.parent)), None)
        if out is None:
            pytest.skip("no unwritable folder here")
        result = run_in_process(["render", "--size", "16x16", "-o", str(out)], tmp_path)
    finally:
        folder.chmod(0o700)
    assert (result.returncode, result.crash) == (2, "")
    assert result.stderr == f"vkhatch: error: cannot write output {str(out)!r}: Permission denied\n"


def _writable(folder) -> bool:
    import tempfile

    try:
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def test_validation_messages_are_reported_when_the_render_fails(tmp_path):
    from vkhatch.gpu import validation

    log_id, log = validation.register_log()  # stands in for a context whose layer reported something
    log.messages.append(validation.ValidationMessage("error", "VUID-test-0001", "injected by the test"))
    try:
        result = run_in_process(["render", str(tmp_path / "nope.obj"), "-o", str(tmp_path / "out.png")], tmp_path)
    finally:
        validation.unregister_log(log_id)
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert lines[0].startswith("vkhatch: error: mesh file") and "does not exist" in lines[0]
    assert lines[1:] == ["vkhatch: validation: [error] VUID-test-0001: injected by the test"]


def test_an_empty_picture_gets_one_warning_and_is_written(tmp_path):
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 2\n")
    result = vkhatch("render", "flat.obj", "-o", "out.png", "--size", "32x24", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == (
        "vkhatch: warning: the picture is empty: all 2 faces of mesh 'flat.obj' are degenerate (zero area)\n"
    )
    picture = iio.imread(tmp_path / "out.png")
    assert picture.shape == (24, 32, 3) and (picture == 255).all()


def test_a_mesh_smaller_than_a_pixel_gets_a_warning(tmp_path):
    # Two slivers far apart: framed together, each is far thinner than a pixel.
    (tmp_path / "slivers.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 0.000001 0\nv 1 1 1\nv 1.00001 1 1\nv 1 1.00001 1\nf 1 2 3\nf 4 5 6\n"
    )
    result = run_in_process(["render", "slivers.obj", "-o", "out.png", "--size", "64x48"], tmp_path)
    assert (result.returncode, result.crash) == (0, "")
    assert result.stderr.startswith("vkhatch: warning: the picture is empty: mesh 'slivers.obj' is too small")
    assert result.stderr.count("\n") == 1 and (tmp_path / "out.png").exists()


def test_a_normal_picture_gets_no_warning(tmp_path):
    result = run_in_process(["render", "-o", "out.png", "--size", "32x24"], tmp_path)
    assert (result.returncode, result.stderr) == (0, "")


def test_ink_draws_outlines_by_default_and_no_outline_removes_them(tmp_path):
    pictures = {}
    for flag in ("", "--no-outline", "--outline"):
        name = f"out{flag or '-default'}.png"
        result = run_in_process(
            ["render", "--style", "ink", *([flag] if flag else []), "-o", name, "--size", "96x64"], tmp_path
        )
        assert (result.returncode, result.stderr) == (0, ""), result.stderr
        pictures[flag] = iio.imread(tmp_path / name)
    assert np.array_equal(pictures[""], pictures["--outline"])
    darker = pictures[""].astype(int).sum(axis=-1) < pictures["--no-outline"].astype(int).sum(axis=-1) - 30
    assert darker.sum() > 50  # the lines
    assert not (pictures["--no-outline"].astype(int) < pictures[""].astype(int) - 2).any()  # lines only add ink


def test_camera_from_the_command_line(tmp_path):
    framed = run_in_process(["render", "-o", "framed.png", "--size", "64x48"], tmp_path)
    above = run_in_process(["render", "--camera", "0,30,0.01,0,0,0,20", "-o", "above.png", "--size", "64x48"], tmp_path)
    eye_only = run_in_process(["render", "--camera", "8,5,8", "-o", "eye.png", "--size", "64x48"], tmp_path)
    for result in (framed, above, eye_only):
        assert (result.returncode, result.stderr) == (0, ""), result.stderr
    pictures = [iio.imread(tmp_path / name) for name in ("framed.png", "above.png", "eye.png")]
    assert all((p < 128).any() for p in pictures)  # the teapot is in each
    assert not np.array_equal(pictures[0], pictures[1]) and not np.array_equal(pictures[0], pictures[2])
    for bad in ("1,2", "1,2,3,4", "a,b,c", "0,0,0,0,0,0"):  # the last: eye == target
        result = run_in_process(["render", "--camera", bad, "-o", "bad.png", "--size", "16x16"], tmp_path)
        assert result.returncode == 2 and result.stderr.count("\n") == 1 and not (tmp_path / "bad.png").exists()


def test_plan_prints_what_a_frame_runs_and_allocates_without_a_device(tmp_path):
    import json

    nowhere = str(tmp_path / "no_driver.json")  # no Vulkan driver at all: the plan needs none
    env = {"VK_DRIVER_FILES": nowhere, "VK_ICD_FILENAMES": nowhere}
    result = vkhatch("plan", "--style", "ink", "--size", "640x360", "--json", cwd=tmp_path, env=env)
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    passes = [r["name"] for r in rows if r["kind"] == "pass"]
    assert passes == ["paper", "lookup_hatching", "outline"]
    channels = {r["name"]: r["bytes"] for r in rows if r["kind"] == "channel"}
    assert channels == {"normal": 640 * 360 * 4, "uv": 640 * 360 * 8, "uv_deriv": 640 * 360 * 8, "depth": 640 * 360 * 4}
    depth_buffer = next(r for r in rows if r["name"] == "depth buffer")
    # The depth channel is the raster's depth buffer: counted once, in the channel's row.
    assert depth_buffer["bytes"] == 0 and "24 bytes per pixel" in depth_buffer["detail"]
    left_out = {r["name"] for r in rows if r["kind"] == "left out"}
    assert {"base_color", "lighting pass", "hatching"} <= left_out
    shades = run_in_process(["plan", "--style", "pencil", "--json"], tmp_path)
    rows = [json.loads(line) for line in shades.stdout.splitlines()]
    assert "outline" in {r["name"] for r in rows if r["kind"] == "left out"}
    table = run_in_process(["plan"], tmp_path)
    assert table.returncode == 0 and "outline" in table.stdout and "total" in table.stdout


def test_version_prints_the_package_version(tmp_path, monkeypatch):
    import importlib.metadata
    import tomllib

    expected = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    result = run_in_process(["--version"], tmp_path)
    assert (result.returncode, result.stdout, result.stderr) == (0, f"vkhatch {expected}\n", "")

    def not_installed(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", not_installed)  # a checkout run without installing it
    result = run_in_process(["--version"], tmp_path)
    assert (result.returncode, result.stdout) == (0, f"vkhatch {expected}\n")


@pytest.mark.parametrize("command", ["render", "turntable", "batch"])
def test_a_negative_vector_is_a_value_not_an_option(tmp_path, command):
    """`--camera -3,2,5` is the camera's value: it renders, or is checked as any value is."""
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    output = {"render": ["-o", "out.png"], "turntable": ["-o", "frames", "--frames", "1"], "batch": ["-o", "out"]}
    base = [command, str(mesh), *output[command]]
    rendered = run_in_process([*base, "--size", "32x24", "--light", "-1,0.5,1", "--color", "-0,0.5,0.5"], tmp_path)
    assert (rendered.returncode, rendered.crash) == (0, ""), rendered.stderr
    refused = [
        (["--light", "-1,2"], "--light must be"),
        (["--color", "-0.5,0,0"], "--color must be r,g,b (or one grey value) in [0, 1], got '-0.5,0,0'"),
        (["--background", "-1"], "--background must be r,g,b (or one grey value) in [0, 1], got '-1'"),
        (["--specular", "-.5,20"], "specular strength must be a finite number >= 0, got -0.5"),
        (["--size", "-32x24"], "image size must be positive, got -32x24"),
    ]
    for args, message in refused:
        result = run_in_process([*base, "--size", "32x24", *args], tmp_path)
        lines = result.stderr.strip().splitlines()
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (args, result.stderr)


def test_plan_takes_the_style_options_render_takes(tmp_path):
    """`vkhatch plan --uv box --no-outline` plans what `vkhatch render` with them would run."""
    import json

    def plan(*options: str) -> list[dict]:
        result = run_in_process(["plan", "--size", "64x64", "--json", *options], tmp_path)
        assert result.returncode == 0, result.stderr
        return [json.loads(line) for line in result.stdout.splitlines()]

    def named(rows: list[dict], kind: str) -> set[str]:
        return {r["name"] for r in rows if r["kind"] == kind}

    default, box = plan(), plan("--uv", "box", "--no-outline")
    assert "outline" in named(default, "pass") and "outline" not in named(box, "pass")
    assert {"object_position", "object_rate"} <= named(box, "channel")
    assert not {"object_position", "object_rate"} & named(default, "channel")
    scene = plan(str(Path(__file__).resolve().parents[1] / "docs" / "example_scene.toml"), "--uv", "box")
    assert {"object_position", "object_rate"} <= named(scene, "channel")
    refused = run_in_process(["plan", "--uv", "nope"], tmp_path)
    assert refused.returncode == 2 and "--uv" in refused.stderr and refused.stderr.count("\n") == 1


def test_a_negative_camera_and_plan_size(tmp_path):
    result = run_in_process(["render", "--camera", "-3,2,5", "-o", "out.png", "--size", "32x24"], tmp_path)
    assert (result.returncode, result.stderr) == (0, ""), result.stderr
    assert (iio.imread(tmp_path / "out.png") < 128).any()  # the teapot, seen from -x
    result = run_in_process(["render", "--camera", "-3,2,5,-.1,0,0,-20", "-o", "bad.png", "--size", "32x24"], tmp_path)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr  # fov -20: checked, not parsed
    assert "expected one argument" not in result.stderr and not (tmp_path / "bad.png").exists()
    result = run_in_process(["plan", "--size", "-32x24"], tmp_path)
    assert result.returncode == 2 and "image size must be positive, got -32x24" in result.stderr, result.stderr


def test_an_abbreviated_option_takes_a_negative_value_as_the_full_one(tmp_path):
    """argparse accepts a unique prefix of an option (`--cam` for `--camera`); a negative value
    after it read as an option ("expected one argument"). Any option that takes a value takes
    one starting with a minus, spelled out or abbreviated, with an exponent, inf or nan too."""
    pictures = {}
    for option in ("--camera", "--cam", "--came"):
        result = run_in_process(["render", option, "-3,2,5", "-o", f"{option[2:]}.png", "--size", "32x24"], tmp_path)
        assert (result.returncode, result.stderr) == (0, ""), (option, result.stderr)
        pictures[option] = iio.imread(tmp_path / f"{option[2:]}.png")
    assert np.array_equal(pictures["--cam"], pictures["--camera"]) and np.array_equal(
        pictures["--came"], pictures["--camera"]
    )
    refused = [
        (["render", "--cam", "-3,2"], "--camera must be"),  # the value reached the camera's own check
        (["render", "--backg", "-1"], "--background must be r,g,b"),
        (["render", "--seed", "-1e3"], "argument --seed: invalid int value: '-1e3'"),
        (["turntable", "--elev", "-1e300"], "--elevation must be in [-89, 89] degrees"),
        (["turntable", "--degrees", "-inf"], "--degrees must be a finite number"),
        (["turntable", "--fps", "-nan"], "--fps must be a number"),
        (["render", "--s", "-3,2,5"], "ambiguous option: --s"),  # --size, --style, --seed, ...: argparse's own error
    ]
    for args, message in refused:
        extra = ["-o", "out.gif", "--frames", "1"] if args[0] == "turntable" else ["-o", "out.png"]
        result = run_in_process([*args, *extra, "--size", "32x24"], tmp_path)
        lines = result.stderr.splitlines()
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (args, result.stderr)
        assert "expected one argument" not in lines[0]
    assert not (tmp_path / "out.png").exists() and not (tmp_path / "out.gif").exists()
    result = run_in_process(["render", "-o", "-1.png", "--size", "32x24"], tmp_path)  # a short option's value
    assert (result.returncode, result.stderr) == (0, "") and (tmp_path / "-1.png").exists(), result.stderr
