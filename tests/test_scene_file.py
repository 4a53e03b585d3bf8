"""Scene files: TOML scenes (every key, instancing, relative paths, inline styles) and glTF
scenes (node transforms, the file's camera, material colours), and every bad input as one
line naming the file, the object and the key."""

from __future__ import annotations

import dataclasses
import re
import warnings
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.cli_harness import run_in_process
from vkhatch.errors import InputError
from vkhatch.io.scene_file import (
    BILLBOARD_KEYS,
    CAMERA_KEYS,
    LIGHT_KEYS,
    OBJECT_KEYS,
    PRIMITIVES,
    SCENE_KEYS,
    load_scene,
)
from vkhatch.io.style_file import load_style_file
from vkhatch.model.camera import Camera
from vkhatch.model.light import Light, Material
from vkhatch.model.presets import PRESETS
from vkhatch.model.scene import as_transform

EVERY_KEY = """
paper = [1.0, 0.98, 0.94]

[camera]
eye = [6.0, 4.0, 8.0]
target = [0.0, 0.5, 0.0]
fov = 40
up = [0.0, 1.0, 0.0]
near = 0.5
far = 40.0

[[light]]
direction = [0.0, 1.0, 0.0]
intensity = 0.7

[[light]]
position = [3.0, 3.0, 3.0]
intensity = 0.4
range = 10.0

[[object]]
name = "pot"
mesh = "teapot"
translate = [1.0, 2.0, 3.0]
rotate = [90.0, 90.0, 0.0]
scale = 2
style = "ink"
material = { color = [0.9, 0.8, 0.7], specular = 0.5, shininess = 40.0 }

[[object]]
name = "table"
mesh = { primitive = "box", extents = [4.0, 0.2, 3.0] }
scale = [1.0, 2.0, 3.0]
style = { preset = "pencil", ink = [0.3, 0.2, 0.1] }

[[object]]
mesh = "knot"
matrix = [[1, 0, 0, 5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_every_key(tmp_path):
    scene = load_scene(write(tmp_path, "scene.toml", EVERY_KEY))
    pot, table, knot = scene.objects
    assert scene.paper == (1.0, 0.98, 0.94)
    assert scene.camera == Camera(eye=(6, 4, 8), target=(0, 0.5, 0), fov_y_deg=40, near=0.5, far=40)
    assert scene.lights == (
        Light(direction=(0, 1, 0), intensity=0.7),
        Light(position=(3, 3, 3), intensity=0.4, range=10.0),
    )
    assert [o.name for o in scene.objects] == ["pot", "table", "knot 3"]
    assert (pot.mesh.name, table.mesh.name, knot.mesh.name) == ("teapot", "box", "knot")
    assert np.allclose(table.mesh.bounds, [[-2, -0.1, -1.5], [2, 0.1, 1.5]])
    # Scale 2, then 90 degrees about x (y -> z), then about y (z -> x), then the translation.
    assert np.allclose(pot.transform @ [0, 1, 0, 1], [1 + 2, 2, 3, 1])
    assert np.allclose(pot.transform @ [1, 0, 0, 0], [0, 0, -2, 0])
    assert np.allclose(table.transform, np.diag([1, 2, 3, 1]))
    assert np.allclose(knot.transform[:3, 3], [5, 0, 0])
    assert pot.style == PRESETS["ink"]
    assert table.style == dataclasses.replace(PRESETS["pencil"], ink=(0.3, 0.2, 0.1))
    assert knot.style == PRESETS["hatch"]  # the default style
    assert pot.material == Material(color=(0.9, 0.8, 0.7), specular=0.5, shininess=40.0)
    assert table.material == Material()


def test_defaults_and_fitted_camera(tmp_path):
    """No camera: frame everything (None); no lights: the default light; a camera with only
    an eye looks at the scene's centre with near and far around the scene."""
    bare = load_scene(write(tmp_path, "bare.toml", '[[object]]\nmesh = "teapot"\n'))
    assert bare.camera is None and bare.lights == (Light(),) and bare.paper is None
    eye_only = load_scene(write(tmp_path, "eye.toml", '[camera]\neye = [0, 2, 30]\n[[object]]\nmesh = "teapot"\n'))
    camera = eye_only.camera
    assert np.allclose(camera.target, eye_only.bounds.mean(axis=0))
    distances = np.linalg.norm(eye_only.objects[0].mesh.world_positions - camera.eye, axis=1)
    assert camera.near < distances.min() and camera.far > distances.max()


def test_primitives_and_their_keys(tmp_path):
    lines = [f'[[object]]\nmesh = {{ primitive = "{name}" }}\n' for name in PRIMITIVES]
    scene = load_scene(write(tmp_path, "all.toml", "".join(lines)))
    assert [o.mesh.name for o in scene.objects] == list(PRIMITIVES)
    sized = load_scene(
        write(
            tmp_path,
            "sized.toml",
            '[[object]]\nmesh = { primitive = "sphere", radius = 2.5, subdivisions = 2 }\n'
            '[[object]]\nmesh = { primitive = "cylinder", radius = 0.25, height = 3, sections = 12 }\n'
            '[[object]]\nmesh = { primitive = "torus", major_radius = 2, minor_radius = 0.5 }\n'
            '[[object]]\nmesh = { primitive = "plane", size = [6, 2] }\n',
        )
    )
    sphere, cylinder, torus, plane = (o.mesh for o in sized.objects)
    assert np.allclose(sphere.bounds, [[-2.5] * 3, [2.5] * 3], atol=1e-6) and sphere.face_count == 320
    assert np.allclose(cylinder.bounds, [[-0.25, -0.25, -1.5], [0.25, 0.25, 1.5]], atol=1e-2)
    assert np.allclose(torus.bounds[1], [2.5, 2.5, 0.5], atol=1e-2)
    assert np.allclose(plane.bounds, [[-3, 0, -1], [3, 0, 1]]) and plane.has_uv and plane.face_count == 2


def test_instancing_loads_each_mesh_once(tmp_path):
    (tmp_path / "meshes").mkdir()
    trimesh.creation.icosphere(subdivisions=1).export(tmp_path / "meshes" / "ball.obj")
    text = (
        '[[object]]\nmesh = "meshes/ball.obj"\n'
        '[[object]]\nmesh = "./meshes/../meshes/ball.obj"\ntranslate = [3, 0, 0]\n'
        '[[object]]\nmesh = "teapot"\n[[object]]\nmesh = "teapot"\n'
        '[[object]]\nmesh = { primitive = "box" }\n[[object]]\nmesh = { primitive = "box", extents = [1, 1, 1] }\n'
        '[[object]]\nmesh = { primitive = "box", extents = [2, 1, 1] }\n'
    )
    a, b, pot1, pot2, box1, box2, box3 = load_scene(write(tmp_path, "scene.toml", text)).objects
    assert a.mesh is b.mesh and pot1.mesh is pot2.mesh and box1.mesh is box2.mesh
    assert box3.mesh is not box1.mesh
    assert not np.array_equal(a.transform, b.transform)


def test_paths_are_relative_to_the_scene_file(tmp_path, monkeypatch):
    folder = tmp_path / "scenes"
    (folder / "parts").mkdir(parents=True)
    trimesh.creation.box().export(folder / "parts" / "cube.stl")
    write(folder, "styles/red.toml", 'base = "ink"\nink = [0.8, 0.1, 0.1]\n')
    write(folder, "scene.toml", '[[object]]\nmesh = "parts/cube.stl"\nstyle = "styles/red.toml"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    (cube,) = load_scene(Path("..") / "scenes" / "scene.toml").objects
    assert cube.mesh.face_count == 12
    assert cube.style == load_style_file(folder / "styles" / "red.toml")
    assert cube.style.ink == (0.8, 0.1, 0.1)


def test_inline_style_equals_the_same_style_file(tmp_path):
    keys = (
        'ink = [0.1, 0.2, 0.3]\nambient = 0.2\nscale = 1.5\nseed = 4\nstroke_width = 3\nstrokes = ["tapered_ink"]\n'
        "dark_strokes = true\noutline = false\n"
    )
    write(tmp_path, "mine.toml", 'base = "ink"\n' + keys)
    write(tmp_path, "paint.toml", 'base = "pointillism"\n[brush]\nsizes = [1.0, 0.5]\nangle = 10.0\n')
    inline = ", ".join(keys.strip().splitlines())
    text = (
        f'[[object]]\nmesh = "teapot"\nstyle = "mine.toml"\n'
        f'[[object]]\nmesh = "teapot"\nstyle = {{ preset = "ink", {inline} }}\n'
        f'[[object]]\nmesh = "teapot"\nstyle = {{ base = "ink", {inline} }}\n'
        f'[[object]]\nmesh = "teapot"\nstyle = "paint.toml"\n'
        f'[[object]]\nmesh = "teapot"\n[object.style]\npreset = "pointillism"\nbrush = {{ sizes = [1.0, 0.5], angle = 10.0 }}\n'
    )
    file_style, preset_keyed, base_keyed, file_paint, inline_paint = (
        o.style for o in load_scene(write(tmp_path, "scene.toml", text)).objects
    )
    assert file_style == preset_keyed == base_keyed == load_style_file(tmp_path / "mine.toml")
    assert file_style != PRESETS["ink"]
    assert file_paint == inline_paint and file_paint.brush.angle == 10.0


def test_style_file_passed_as_a_scene_is_named(tmp_path):
    path = write(tmp_path, "style.toml", 'base = "ink"\nink = [0.1, 0.1, 0.1]\n')
    with pytest.raises(
        InputError, match="has no \\[\\[object\\]\\] or \\[\\[billboard\\]\\] tables \\(it looks like a style file"
    ):
        load_scene(path)


BAD = [
    # (scene text, what the one line must name)
    ('[[object]]\nmesh = "teapot"\ncolour = 1\n', ["[[object]] 1", "unknown object keys: colour"]),
    (
        '[[object]]\nname = "a"\nmesh = "missing.obj"\n',
        ["[[object]] 1 ('a')", "mesh:", "missing.obj", "does not exist"],
    ),
    ("[[object]]\nname = 'a'\n", ["[[object]] 1 ('a')", "mesh is missing"]),
    ("[[object]]\nmesh = 3\n", ["[[object]] 1", "mesh must be"]),
    ('[[object]]\nmesh = "teapot"\n[[object]]\nmesh = { primitive = "cone" }\n', ["[[object]] 2", "primitive must be"]),
    ('[[object]]\nmesh = { primitive = "box", radius = 1 }\n', ["unknown mesh primitive box keys: radius"]),
    ('[[object]]\nmesh = { primitive = "box", extents = [1, 0, 1] }\n', ["mesh extents must be positive"]),
    ('[[object]]\nmesh = { primitive = "sphere", radius = "1" }\n', ["mesh radius must be a number"]),
    ('[[object]]\nmesh = { primitive = "sphere", subdivisions = 9 }\n', ["mesh subdivisions must be from 0 to 6"]),
    ('[[object]]\nmesh = { primitive = "plane", size = [1] }\n', ["mesh size must be two numbers"]),
    ('[[object]]\nmesh = "teapot"\ntranslate = [1, 2]\n', ["translate must be three numbers"]),
    ('[[object]]\nmesh = "teapot"\ntranslate = ["1", 2, 3]\n', ["translate must be three numbers"]),
    ('[[object]]\nmesh = "teapot"\nrotate = 45\n', ["rotate must be three numbers"]),
    ('[[object]]\nmesh = "teapot"\nscale = 0\n', ["scale must be positive"]),
    ('[[object]]\nmesh = "teapot"\nscale = [1, -1, 1]\n', ["scale must be positive"]),
    ('[[object]]\nmesh = "teapot"\nscale = true\n', ["scale must be a number"]),
    ('[[object]]\nmesh = "teapot"\nscale = inf\n', ["scale must be a finite number"]),
    ('[[object]]\nmesh = "teapot"\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n', ["matrix must be 4 rows of 4"]),
    (
        '[[object]]\nmesh = "teapot"\nmatrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[1,0,0,1]]\n',
        ["matrix must be affine"],
    ),
    ('[[object]]\nmesh = "teapot"\nmatrix = [[0,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n', ["matrix is singular"]),
    (
        '[[object]]\nmesh = "teapot"\nscale = 2\nmatrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n',
        ["matrix replaces translate, rotate and scale", "scale"],
    ),
    ('[[object]]\nmesh = "teapot"\nstyle = "inky"\n', ["[[object]] 1: unknown style 'inky'"]),
    ('[[object]]\nmesh = "teapot"\nstyle = "nope.toml"\n', ["style:", "nope.toml", "does not exist"]),
    ('[[object]]\nmesh = "teapot"\nstyle = 3\n', ["style must be a preset name"]),
    ('[[object]]\nmesh = "teapot"\nstyle = { ink = "red" }\n', ["style: ink must be three numbers"]),
    ('[[object]]\nmesh = "teapot"\nstyle = { inkk = [0, 0, 0] }\n', ["style: unknown keys: inkk"]),
    ('[[object]]\nmesh = "teapot"\nstyle = { preset = "inky" }\n', ["style: unknown preset preset 'inky'"]),
    ('[[object]]\nmesh = "teapot"\nstyle = { preset = "ink", base = "ink" }\n', ["give preset or base"]),
    ('[[object]]\nmesh = "teapot"\nmaterial = { color = [2, 0, 0] }\n', ["material colour must be three numbers in"]),
    ('[[object]]\nmesh = "teapot"\nmaterial = { specular = "high" }\n', ["material specular must be a number"]),
    ('[[object]]\nmesh = "teapot"\nmaterial = { shininess = 0.5 }\n', ["shininess must be in [1, 4096]"]),
    ('[[object]]\nmesh = "teapot"\nmaterial = { gloss = 1 }\n', ["unknown material keys: gloss"]),
    ('[[object]]\nmesh = "teapot"\nmaterial = "shiny"\n', ["material must be a table"]),
    ('[[object]]\nmesh = "teapot"\nname = ""\n', ["name must be a non-empty string"]),
    (
        '[[object]]\nmesh = "teapot"\nname = "a"\n[[object]]\nmesh = "knot"\nname = "a"\n',
        ["[[object]] 2: name 'a' is taken by [[object]] 1"],
    ),
    ('[[object]]\nmesh = "teapot"\n[[light]]\nintensity = 1\n', ["[[light]] 1", "give direction"]),
    ('[[object]]\nmesh = "teapot"\n[[light]]\ndirection = [0, 1, 0]\nrange = 3\n', ["[[light]] 1", "range needs"]),
    ('[[object]]\nmesh = "teapot"\n[[light]]\ndirection = [0, 0, 0]\n', ["light direction must not be the zero"]),
    ('[[object]]\nmesh = "teapot"\n[[light]]\nposition = [0, 1, 0]\nintensity = -1\n', ["light intensity must be"]),
    ('[[object]]\nmesh = "teapot"\n[[light]]\ndirection = [0, 1, 0]\ncolor = 1\n', ["unknown light keys: color"]),
    ('[[object]]\nmesh = "teapot"\nlight = 3\n', ["unknown object keys: light"]),
    ('light = 3\n[[object]]\nmesh = "teapot"\n', ["light must be [[light]] tables"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\ntarget = [0, 0, 0]\n', ["[camera]", "eye is missing"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\neye = [0, 0, 0]\ntarget = [0, 0, 0]\n', ["[camera]", "different"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\neye = [0, 0, 5]\nfov = 180\n', ["[camera]", "fov_y_deg must be"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\neye = [0, 0, 5]\nfov = "wide"\n', ["[camera]", "fov must be a number"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\neye = [0, 0, 5]\nnear = 2\nfar = 1\n', ["[camera]", "far must be"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\neye = [0, 5, 0]\ntarget = [0, 0, 0]\n', ["[camera]", "parallel"]),
    ('[[object]]\nmesh = "teapot"\n[camera]\neye = [0, 0, 5]\nzoom = 2\n', ["unknown camera keys: zoom"]),
    ('camera = [0, 0, 5]\n[[object]]\nmesh = "teapot"\n', ["camera must be a table"]),
    ('paper = "white"\n[[object]]\nmesh = "teapot"\n', ["paper must be three numbers"]),
    ('paper = [1, 1, 2]\n[[object]]\nmesh = "teapot"\n', ["paper must be three numbers in [0, 1]"]),
    ('lights = []\n[[object]]\nmesh = "teapot"\n', ["unknown scene keys: lights"]),
    ("object = []\n", ["object must be one or more [[object]] tables"]),
    ('object = "teapot"\n', ["object must be one or more [[object]] tables"]),
    ('[[object]\nmesh = "teapot"\n', ["is not valid TOML"]),
    ("[[object]]\nmesh = { primitive = [] }\n", ["mesh primitive must be one of"]),  # was a TypeError traceback
    ('[[object]]\nmesh = "teapot"\n' + "[[light]]\ndirection = [0, 1, 0]\n" * 9, ["at most 8 [[light]] tables"]),
    ('[[object]]\nmesh = { primitive = "box" }\n' * 4097, ["a scene holds at most 4096 objects"]),
]


@pytest.mark.parametrize(("text", "names"), BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_bad_input_is_one_line_naming_the_file_object_and_key(tmp_path, text, names):
    path = write(tmp_path, "bad.toml", text)
    with pytest.raises(InputError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.count("bad.toml") == 1, message
    for name in names:
        assert name in message, message


def test_missing_and_unreadable_scene_files(tmp_path):
    with pytest.raises(InputError, match="scene file .*nothing.toml' does not exist"):
        load_scene(tmp_path / "nothing.toml")
    with pytest.raises(InputError, match="mesh file .*nothing.glb' does not exist"):
        load_scene(tmp_path / "nothing.glb")
    (tmp_path / "junk.glb").write_bytes(b"not a gltf at all")
    with pytest.raises(InputError, match="cannot read glTF scene .*junk.glb': not a valid GLB file"):
        load_scene(tmp_path / "junk.glb")
    (tmp_path / "empty.gltf").write_bytes(b"")
    with pytest.raises(InputError, match="cannot read mesh .*empty.gltf': the file is empty"):
        load_scene(tmp_path / "empty.gltf")
    with pytest.raises(InputError, match="scene must be a file path"):
        load_scene(3)


# -- glTF ---------------------------------------------------------------------------------------------------------


def gltf_scene(camera: bool = True) -> trimesh.Scene:
    """Two nodes sharing a red box, a child sphere under one of them, and a camera."""
    scene = trimesh.Scene()
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(baseColorFactor=[200, 30, 30, 255])
    )
    move = trimesh.transformations.translation_matrix
    scene.add_geometry(box, node_name="left", geom_name="box", transform=move([-2, 0, 0]))
    turn = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0])
    scene.graph.update(frame_to="right", frame_from="world", matrix=move([2, 0, 0]) @ turn, geometry="box")
    ball = trimesh.creation.icosphere(subdivisions=1, radius=0.5)
    scene.add_geometry(ball, node_name="ball", geom_name="ball", parent_node_name="left", transform=move([0, 1.5, 0]))
    if camera:
        scene.camera_transform = move([0, 1, 9])
        scene.camera.fov = (50.0, 40.0)
    return scene


def test_gltf_nodes_transforms_camera_and_materials(tmp_path):
    path = tmp_path / "scene.glb"
    path.write_bytes(gltf_scene().export(file_type="glb"))
    scene = load_scene(path)
    by_name = {o.name: o for o in scene.objects}
    assert set(by_name) == {"left", "right", "ball"}
    left, right, ball = by_name["left"], by_name["right"], by_name["ball"]
    assert left.mesh is right.mesh  # one mesh, two nodes: one MeshData
    assert np.allclose(left.transform[:3, 3], [-2, 0, 0])
    assert np.allclose(right.transform @ [0.5, 0, 0, 1], [2, 0, -0.5, 1])  # turned 90 degrees about y
    assert np.allclose(ball.transform[:3, 3], [-2, 1.5, 0])  # the parent's transform, then its own
    assert left.style == PRESETS["hatch"] and left.material == Material()
    colours = left.mesh.vertices[:, 8:11]
    assert left.mesh.has_colors and np.allclose(colours, np.array([200, 30, 30]) / 255, atol=1e-2)
    camera = scene.camera
    assert np.allclose(camera.eye, [0, 1, 9]) and camera.fov_y_deg == pytest.approx(40.0)
    forward = np.subtract(camera.target, camera.eye)
    assert np.allclose(forward / np.linalg.norm(forward), [0, 0, -1])
    distances = np.linalg.norm(np.concatenate([o.mesh.world_positions for o in scene.objects]) - camera.eye, axis=1)
    assert camera.near < distances.min() / 2 and camera.far > distances.max()


def test_gltf_without_a_camera_frames_everything(tmp_path):
    path = tmp_path / "plain.gltf"
    gltf_scene(camera=False).export(path)
    scene = load_scene(path)
    assert scene.camera is None and len(scene.objects) == 3


# -- the command line ------------------------------------------------------------------------------------------------


CLI_BAD = [('base = "ink"\n', ["bad.toml", "looks like a style file"]), *BAD]


@pytest.mark.parametrize(("text", "names"), CLI_BAD, ids=[f"bad{i}" for i in range(len(CLI_BAD))])
@pytest.mark.parametrize("command", ["render", "plan"])
def test_cli_refuses_a_bad_scene_with_one_line_and_no_output(tmp_path, text, names, command):
    write(tmp_path, "bad.toml", text)
    extra = ["-o", "out.png"] if command == "render" else []
    result = run_in_process([command, "bad.toml", *extra, "--size", "32x24"], tmp_path)
    assert result.returncode == 2 and not result.crash
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vkhatch: error: "), result.stderr
    for name in names:
        assert name in lines[0]
    assert not (tmp_path / "out.png").exists()


def test_gltf_base_colour_texture(tmp_path):
    from PIL import Image

    box = trimesh.creation.box()
    uv = np.random.default_rng(0).random((len(box.vertices), 2))
    image = Image.fromarray(np.tile(np.array([[[20, 200, 40], [200, 20, 40]]], np.uint8), (8, 4, 1)))
    box.visual = trimesh.visual.TextureVisuals(uv=uv, image=image)
    scene = trimesh.Scene()
    scene.add_geometry(box, node_name="crate", geom_name="crate")
    path = tmp_path / "crate.glb"
    path.write_bytes(scene.export(file_type="glb"))
    (crate,) = load_scene(path).objects
    assert crate.mesh.has_uv and crate.mesh.texture is not None
    assert crate.mesh.texture.shape == (8, 8, 4)
    assert {tuple(p) for p in crate.mesh.texture[..., :3].reshape(-1, 3)} == {(20, 200, 40), (200, 20, 40)}


def scene_with_args(path: Path, *options: str):
    from vkhatch.app.cli import build_parser, join_negative_values, scene_from_args

    args = build_parser().parse_args(join_negative_values(["render", str(path), *options]))
    return scene_from_args(args, path)


def test_command_line_options_win_over_the_file(tmp_path):
    path = write(tmp_path, "scene.toml", EVERY_KEY)
    plain = load_scene(path)
    same = scene_with_args(path)
    assert [o.style for o in same.objects] == [o.style for o in plain.objects]
    assert same.camera == plain.camera and same.lights == plain.lights and same.paper == plain.paper

    restyled = scene_with_args(path, "--style", "charcoal")
    assert all(o.style == PRESETS["charcoal"] for o in restyled.objects)
    lighter = scene_with_args(path, "--ambient", "0.3", "--seed", "5")
    for before, after in zip(plain.objects, lighter.objects, strict=True):
        assert after.style == dataclasses.replace(before.style, ambient=0.3, seed=5)  # each object's own style
    options = ["--light", "-1,1,0", "--camera", "0,2,20", "--background", "0.5", "--color", "0.2,0.4,0.6"]
    changed = scene_with_args(path, *options)
    assert changed.lights == (Light(direction=(-1, 1, 0)),)
    assert changed.camera.eye == (0, 2, 20) and np.allclose(changed.camera.target, plain.bounds.mean(axis=0))
    assert changed.paper == (0.5, 0.5, 0.5)
    assert [o.material.color for o in changed.objects] == [(0.2, 0.4, 0.6)] * 3
    assert changed.objects[0].material.specular == plain.objects[0].material.specular  # what was not given stays
    assert all(o.style.surface == "base" and o.style.paper == (0.5, 0.5, 0.5) for o in changed.objects)


# -- end to end (the scene renderer) --------------------------------------------------------------------------------

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "example_scene.toml"


def test_render_the_example_scene_end_to_end(tmp_path):
    """Four objects in four styles in one frame: the ball's orange dots on the left, the
    teapot's ink in the middle; --style hatch draws them all alike (no orange)."""

    result = run_in_process(["render", str(EXAMPLE), "-o", "scene.png", "--size", "192x108"], tmp_path)
    assert result.returncode == 0 and not result.crash, result.stderr + result.crash
    assert result.stderr == "" and "4 objects" in result.stdout
    picture = iio.imread(tmp_path / "scene.png").astype(int)
    assert picture.shape == (108, 192, 3)
    orange = (picture[..., 0] - picture[..., 2]) > 80
    assert orange[:, :64].sum() > 100 and orange[:, 64:].sum() == 0  # pointillism paints only the ball
    ink = picture.sum(axis=2) < 200
    assert ink[:, 64:128].sum() > 100  # the teapot in ink
    paper = np.array([255, 250, 240])  # the scene's paper, where nothing is drawn
    assert (np.abs(picture[:4] - paper).max(axis=2) <= 1).all()
    same = run_in_process(
        ["render", str(EXAMPLE), "-o", "hatch.png", "--size", "192x108", "--style", "hatch"], tmp_path
    )
    assert same.returncode == 0, same.stderr
    hatched = iio.imread(tmp_path / "hatch.png").astype(int)
    assert not ((hatched[..., 0] - hatched[..., 2]) > 80).any()


def test_plan_the_example_scene(tmp_path):
    import json

    result = run_in_process(["plan", str(EXAMPLE), "--size", "192x108", "--json"], tmp_path)
    assert result.returncode == 0 and result.stderr == "", result.stderr + result.crash
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    passes = {row["name"] for row in rows if row["kind"] == "pass"}
    assert {"lookup_hatching:0", "outline:0", "lookup_hatching:1", "hatching:2", "brush:3"} <= passes
    channels = {row["name"] for row in rows if row["kind"] == "channel"}
    assert {"object_id", "base_color", "normal", "depth"} <= channels
    table = run_in_process(["plan", str(EXAMPLE), "--size", "192x108"], tmp_path)
    assert table.returncode == 0 and "(4 objects) at 192x108" in table.stdout.splitlines()[0]
    total = int(table.stdout.splitlines()[-1].split()[1].replace(",", ""))
    assert total == sum(row["bytes"] for row in rows)


def test_plan_a_mesh_is_the_one_object_scene(tmp_path):
    import json

    trimesh.creation.box().export(tmp_path / "box.obj")
    result = run_in_process(["plan", "box.obj", "--style", "ink", "--size", "64x48", "--json"], tmp_path)
    assert result.returncode == 0 and result.stderr == "", result.stderr + result.crash
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert {"paper", "lookup_hatching", "outline"} == {row["name"] for row in rows if row["kind"] == "pass"}
    assert "object_id" not in {row["name"] for row in rows if row["kind"] == "channel"}
    table = run_in_process(["plan", "box.obj", "--size", "64x48"], tmp_path)
    assert table.stdout.splitlines()[0] == "plan: scene 'box.obj' (1 object) at 64x48"


def test_render_a_gltf_scene_end_to_end(tmp_path):
    """The file's camera looks down -z at the two boxes; --style pointillism paints them in
    their material's red; --camera from above draws another picture."""

    (tmp_path / "scene.glb").write_bytes(gltf_scene().export(file_type="glb"))
    args = ["render", "scene.glb", "--style", "pointillism", "--size", "96x64"]
    result = run_in_process([*args, "-o", "file.png"], tmp_path)
    assert result.returncode == 0 and result.stderr == "", result.stderr + result.crash
    picture = iio.imread(tmp_path / "file.png").astype(int)
    red = (picture[..., 0] - picture[..., 1]) > 60
    assert red[:, :48].sum() > 20 and red[:, 48:].sum() > 20  # one box left, one right of the centre
    above = run_in_process([*args, "-o", "above.png", "--camera", "0,12,0.01"], tmp_path)
    assert above.returncode == 0, above.stderr
    assert not np.array_equal(iio.imread(tmp_path / "above.png"), iio.imread(tmp_path / "file.png"))


# -- any value where a key goes: a Scene or one line, never a crash ------------------------------------------------


# What tomllib can give: strings, integers, floats (NaN and infinities too), booleans, arrays,
# tables; and often a value of the right shape, so that later keys are reached too.
SCALARS = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(),
    st.booleans(),
    st.sampled_from(["", "teapot", "ink", "box", "x.toml"]),
)
ANY = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=12,
)
PLAUSIBLE = st.one_of(
    st.floats(-5, 5),
    st.integers(-3, 50),
    st.lists(st.floats(-5, 5), min_size=2, max_size=4),
    st.sampled_from(["ink", "pencil"]),
)
VALUES = st.one_of(PLAUSIBLE, PLAUSIBLE, ANY)
MESHES = st.one_of(
    st.just({"primitive": "box"}),
    st.just({"primitive": "sphere", "subdivisions": 1}),
    st.fixed_dictionaries(
        {"primitive": st.sampled_from([*PRIMITIVES, "cone"])},
        optional={"extents": VALUES, "radius": VALUES, "size": VALUES, "sections": VALUES},
    ),
    ANY,
)


def tables(keys: set[str]) -> st.SearchStrategy[dict]:
    known = st.sampled_from(sorted(keys))
    return st.dictionaries(st.one_of(*[known] * 12, st.just("unknown")), VALUES, max_size=4)


OBJECTS = st.builds(lambda mesh, rest: {**rest, "mesh": mesh}, MESHES, tables(OBJECT_KEYS - {"mesh", "name"}))
IMAGES = st.one_of(st.just("vase"), st.just("vase"), ANY)
BILLBOARDS = st.builds(lambda image, rest: {**rest, "image": image}, IMAGES, tables(BILLBOARD_KEYS - {"image", "name"}))
SCENES = st.fixed_dictionaries(
    {"object": st.lists(OBJECTS, min_size=1, max_size=3)},
    optional={
        "billboard": st.one_of(*[st.lists(BILLBOARDS, max_size=2)] * 4, ANY),
        "light": st.one_of(*[st.lists(tables(LIGHT_KEYS), max_size=2)] * 4, ANY),
        "camera": st.one_of(*[tables(CAMERA_KEYS)] * 4, ANY),
        "paper": st.lists(st.floats(0, 1), min_size=3, max_size=3) | ANY,
    },
)
assert SCENE_KEYS == {"object", "billboard", "light", "camera", "paper"}  # each one is generated above


@settings(
    max_examples=150, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(data=SCENES)
def test_any_values_give_a_scene_or_one_line(data):
    from vkhatch.io.scene_file import _SceneReader

    try:
        scene = _SceneReader(Path("/nowhere/any.toml"), "scene file 'any.toml'").scene(data)
    except InputError as exc:
        message = str(exc)
        assert "\n" not in message and message.startswith("scene file 'any.toml'"), message
    else:
        assert len(scene.objects) == len(data["object"]) + len(data.get("billboard", []))


@pytest.mark.parametrize("quality", ["default", "high"])
def test_a_scene_out_of_view_renders_the_page_with_a_warning(tmp_path, quality):
    text = '[camera]\neye = [0, 0, 10]\ntarget = [0, 0, 20]\n[[object]]\nmesh = { primitive = "box" }\n'
    write(tmp_path, "away.toml", text)
    result = run_in_process(
        ["render", "away.toml", "-o", "away.png", "--size", "32x24", "--quality", quality], tmp_path
    )
    assert result.returncode == 0, result.stderr + result.crash
    assert result.stderr == "vkhatch: warning: the picture is empty: every object is outside the camera's view\n"
    picture = iio.imread(tmp_path / "away.png")
    assert (picture == picture[0, 0]).all()


def test_a_supersampling_quality_on_a_scene_supersamples_it(tmp_path):
    """--quality high gives every object its filter and the frame its 2x2 supersampling (one
    resolve pass), which `vkhatch plan` shows; against draft (the same filter) only the
    supersampling differs."""
    pictures = {}
    for quality in ("draft", "high"):
        result = run_in_process(
            ["render", str(EXAMPLE), "-o", f"{quality}.png", "--size", "64x36", "--quality", quality], tmp_path
        )
        assert result.returncode == 0, result.stderr + result.crash
        pictures[quality] = iio.imread(tmp_path / f"{quality}.png")
    assert pictures["high"].shape == (36, 64, 3)
    assert np.abs(pictures["high"].astype(int) - pictures["draft"]).mean() > 2  # antialiased
    result = run_in_process(["plan", str(EXAMPLE), "--size", "64x36", "--quality", "high"], tmp_path)
    assert result.returncode == 0, result.stderr + result.crash
    assert "(rendered at 128x72, 2x2 supersampling)" in result.stdout
    assert sum(line.startswith("pass      resolve ") for line in result.stdout.splitlines()) == 1


def test_a_tiny_uniform_scale_renders_as_the_unit_scale(tmp_path):
    """Singular means flattened relative to the matrix's own scale: a micrometre scan scaled to metres
    (1e-5, 1e-8) is framed and drawn as at scale 1."""
    pictures = {}
    for scale in ("1", "1e-5", "1e-8"):
        (tmp_path / "s.toml").write_text(f'[[object]]\nmesh = "teapot"\nscale = {scale}\n')
        result = run_in_process(["render", "s.toml", "-o", f"{scale}.png", "--size", "48x32"], tmp_path)
        assert (result.returncode, result.stderr) == (0, ""), result.stderr
        pictures[scale] = iio.imread(tmp_path / f"{scale}.png").astype(int)
    for scale in ("1e-5", "1e-8"):
        assert np.abs(pictures[scale] - pictures["1"]).mean() < 1.0, scale


def scaled_scene(scale: str, style: str = "hatch", camera: bool = False) -> str:
    """The teapot at `scale` in `style`, under a shiny material and a point light that scale with
    it; with `camera`, an eye given in the file (its planes fitted around the scene)."""
    s = float(scale)
    text = f'[[object]]\nmesh = "teapot"\nscale = {scale}\nstyle = "{style}"\n'
    text += "material = { specular = 0.6, shininess = 20.0 }\n"
    text += f"[[light]]\nposition = [{3 * s!r}, {4 * s!r}, {5 * s!r}]\nrange = {10 * s!r}\n[[light]]\ndirection = [-1, 1, 1]\n"
    if camera:
        text += f"[camera]\neye = [{-3 * s!r}, {2 * s!r}, {5 * s!r}]\n"
    return text


@pytest.mark.parametrize("camera", [False, True], ids=["framed", "given-eye"])
@pytest.mark.parametrize("style", ["hatch", "ink"])
def test_tiny_and_huge_scenes_draw_as_at_scale_one(tmp_path, style, camera):
    """Everything scaled alike (the mesh, the light, the camera) draws the same picture, from
    1e-13 to 1e13: the raster pass's facing test takes only signs (its product of three view-space
    lengths overflowed float32 from about 1e13 and underflowed below 1e-13, turning normals away),
    and a camera's near and far planes are in proportion to the scene (the near plane was at
    least 1e-4, in front of everything a scene 1e-8 across holds)."""
    pictures = {}
    for scale in ("1", "1e-13", "1e-8", "1e8", "1e13"):
        (tmp_path / "s.toml").write_text(scaled_scene(scale, style, camera))
        result = run_in_process(["render", "s.toml", "-o", f"{scale}.png", "--size", "48x32"], tmp_path)
        assert (result.returncode, result.stderr) == (0, ""), (scale, result.stderr)
        pictures[scale] = iio.imread(tmp_path / f"{scale}.png").astype(int)
    assert (pictures["1"] < 128).mean() > 0.05  # the teapot is there
    for scale, picture in pictures.items():
        assert np.abs(picture - pictures["1"]).mean() < 0.5, scale


def test_a_given_camera_on_a_tiny_mesh_sees_it(tmp_path):
    """`--camera` on a mesh 1e-8 across: planes around the mesh, not a near plane at 1e-4."""
    from vkhatch.model.camera import camera_toward

    pictures = {}
    for scale in (1.0, 1e-8):
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=scale)
        mesh.export(tmp_path / "ball.ply")  # binary: an OBJ keeps too few digits of 1e-8
        camera = ",".join(repr(v * scale) for v in (-3.0, 2.0, 5.0))
        result = run_in_process(
            ["render", "ball.ply", "--camera", camera, "-o", "out.png", "--size", "32x24"], tmp_path
        )
        assert (result.returncode, result.stderr) == (0, ""), result.stderr
        pictures[scale] = iio.imread(tmp_path / "out.png").astype(int)
    assert (pictures[1.0] < 128).mean() > 0.02 and (pictures[1e-8] < 128).mean() > 0.02  # the ball, in both
    assert np.abs(pictures[1e-8] - pictures[1.0]).mean() < 3  # its float32 vertices round alike only to 1e-7
    for scale in (1e-12, 1.0, 1e12):  # the planes scale with the scene, whatever its size
        camera = camera_toward((3 * scale, 0.0, 0.0), (0.0, 0.0, 0.0), np.zeros(3), scale)
        assert camera.near == pytest.approx(5e-4 * scale) and camera.far == pytest.approx(5.05 * scale)


@pytest.mark.parametrize(
    "placement, named",
    [
        ("scale = 1e37", "object 'teapot 1' reaches 3.43404e+37"),
        ("scale = 1e38", "object 'teapot 1' reaches 3.43404e+38"),
        ("scale = 1e-40", "object 'teapot 1' is 6.4"),
        ("scale = 1e-16", "object 'teapot 1' is 6.4"),
        ("translate = [3e15, 0, 0]", "object 'teapot 1' reaches 3e+15"),
    ],
)
def test_an_object_beyond_what_float32_draws_is_one_line_naming_it(tmp_path, placement, named):
    """A mesh scaled by 1e37 rendered with numpy's cast warnings (1e38: 'overflow encountered in
    cast', exit 0); objects reaching beyond 1e15 world units, or less than 1e-15 across, are
    refused in one line naming the object and its size, before any device work."""
    (tmp_path / "s.toml").write_text(f'[[object]]\nmesh = "teapot"\n{placement}\n')
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = run_in_process(["render", "s.toml", "-o", "out.png", "--size", "32x24"], tmp_path)
    lines = result.stderr.splitlines()
    assert result.returncode == 2 and len(lines) == 1 and not result.crash, result.stderr + result.crash
    assert f"[[object]] 1: {named}" in lines[0] and "float32" in lines[0], lines[0]
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize(
    "matrix, expected",
    [
        (np.diag([1.0, 1e-10, 1.0, 1.0]), "is singular"),  # flat relative to its own scale
        (np.diag([1e-8, 1e-8, 1e-18, 1.0]), "is singular"),
        (np.diag([0.0, 0.0, 0.0, 1.0]), "is singular"),
        (np.diag([1e300, 1e300, 1e300, 1.0]), "has entries too large: 1e+300"),
        (np.diag([1e200, 1e200, 1e-200, 1.0]), "has entries too large: 1e+200"),
    ],
)
def test_a_flat_or_huge_transform_is_refused_in_one_line(matrix, expected):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy overflow warning on the way
        with pytest.raises(InputError, match=re.escape(expected)) as excinfo:
            as_transform(matrix)
    assert "\n" not in str(excinfo.value)
    for scale in (1e-5, 1e-8, 1e-30, 1e30):
        assert as_transform(np.diag([scale, scale, scale, 1.0]))[0, 0] == scale


@pytest.mark.parametrize(
    "placement, value",
    [
        ("scale = 1e300", "1e+300"),
        ("translate = [1e308, 0, 0]", "1e+308"),
        ("scale = [1e200, 1e200, 1e-200]", "1e+200"),
    ],
)
def test_a_transform_near_the_float64_limit_is_one_line_naming_it(tmp_path, placement, value):
    (tmp_path / "s.toml").write_text(f'[[object]]\nmesh = "teapot"\n{placement}\n')
    result = run_in_process(["render", "s.toml", "-o", "out.png", "--size", "32x24"], tmp_path)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr  # no numpy warning before it
    assert f"[[object]] 1: transform has entries too large: {value}" in lines[0], lines[0]
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize(
    "table, named",
    [
        ('[[object]]\nmesh = { primitive = "box", extents = [1e300, 1e300, 1e300] }\n', "mesh extents [1e+300"),
        ('[[billboard]]\nimage = "vase"\nheight = 1e300\n', "height 1e+300 is outside the 1e-15 to 1e+15 world units"),
    ],
    ids=["box-extents", "billboard-height"],
)
def test_sizes_near_the_float64_limit_are_one_line_naming_them(tmp_path, table, named):
    """Refused before trimesh or the quad's arithmetic overflows: no numpy warning first."""
    (tmp_path / "s.toml").write_text(table)
    result = run_in_process(["render", "s.toml", "-o", "out.png", "--size", "32x24"], tmp_path)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert named in lines[0] and "float32" in lines[0], lines[0]
    assert not (tmp_path / "out.png").exists()


def test_a_gltf_node_near_the_float64_limit_is_one_line_naming_it(tmp_path):
    scene = trimesh.Scene()
    far = np.eye(4)
    far[0, 3] = 1e300
    scene.add_geometry(trimesh.creation.box(), transform=far)
    scene.add_geometry(trimesh.creation.icosphere())
    scene.export(tmp_path / "far.glb")
    result = run_in_process(["render", "far.glb", "-o", "out.png", "--size", "32x24"], tmp_path)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert "entries too large: 1e+300" in lines[0], lines[0]
    assert not (tmp_path / "out.png").exists()
