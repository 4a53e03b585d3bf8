"""Bad input through the Python API: one-line InputErrors naming the argument, before any
device work; what users will pass (preset names, style-file paths, tuples) is accepted."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

import vkhatch
from vkhatch import PRESETS, Application, Camera, HatchingStyle, InputError, Light, Material
from vkhatch.io.mesh_file import load_mesh, mesh_formats, prepare_mesh
from vkhatch.io.style_file import as_style, load_style_file
from vkhatch.model.camera import empty_picture_reason, fit_camera
from vkhatch.model.light import as_material
from vkhatch.plan.frame import explain, plan_frame
from vkhatch.textures import stroke_texture

NAN = float("nan")


def one_line(exc_info) -> str:
    message = str(exc_info.value)
    assert "\n" not in message, message
    return message


# -- dataclasses --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(fov_y_deg=0), "fov_y_deg"),  # was a ZeroDivisionError
        (dict(fov_y_deg=180), "fov_y_deg"),  # was accepted: a blank picture
        (dict(fov_y_deg=-10), "fov_y_deg"),
        (dict(fov_y_deg=NAN), "fov_y_deg"),
        (dict(fov_y_deg="35"), "fov_y_deg"),
        (dict(eye=(0, 5)), "camera eye"),  # was a numpy broadcast error
        (dict(eye=(0, NAN, 5)), "camera eye"),
        (dict(target="origin"), "camera target"),
        (dict(up=(0, 0, 0)), "camera up"),
        (dict(up=(0, 0, 1)), "parallel"),
        (dict(eye=(0, 0, 0)), "different points"),
        (dict(near=-1), "camera near"),  # was accepted: a black picture
        (dict(near=0), "camera near"),
        (dict(far=0.05), "camera far"),  # far < near: was accepted
        (dict(far=math.inf), "camera far"),
    ],
)
def test_bad_camera_fields_are_refused_naming_the_field(kwargs, field):
    args = dict(eye=(0, 0, 5), target=(0, 0, 0), near=0.1, far=100) | kwargs
    with pytest.raises(InputError) as info:
        Camera(**args)
    assert field in one_line(info)


def test_a_camera_normalizes_what_it_accepts():
    camera = Camera(eye=np.array([0, 0, 5]), target=[0, 0, 0], fov_y_deg=np.float32(40))
    assert camera.eye == (0.0, 0.0, 5.0) and camera.target == (0.0, 0.0, 0.0)
    assert type(camera.fov_y_deg) is float
    hash(camera)  # lists became tuples


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(direction=(NAN, 1, 0)), "light direction"),
        (dict(direction=(0, 0, 0)), "zero vector"),
        (dict(direction="abc"), "light direction"),
        (dict(direction=(1, 2)), "light direction"),
        (dict(intensity=-1), "intensity"),
        (dict(intensity=math.inf), "intensity"),
        (dict(intensity="1"), "intensity"),
        (dict(position=(0, 1)), "light position"),
        (dict(position=(0, 0, 0), range=-2), "range"),
        (dict(position=(0, 0, 0), range="far"), "range"),
    ],
)
def test_bad_light_fields_are_refused_naming_the_field(kwargs, field):
    with pytest.raises(InputError) as info:
        Light(**kwargs)
    assert field in one_line(info)


def test_a_huge_light_direction_is_normalized_without_overflow():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow warning would be a line on the CLI's stderr
        light = Light(direction=(1e308, 1e308, 1e308))
    assert np.allclose(light.direction, [3**-0.5] * 3)


@pytest.mark.parametrize(
    "args, kwargs, field",
    [
        (("red",), {}, "material colour"),  # was a TypeError from math.isfinite
        ((), dict(color=(1, 1)), "material colour"),
        ((), dict(color=(1, 1, 2)), "material colour"),
        ((), dict(specular="1"), "specular"),
        ((), dict(specular=-1), "specular"),
        ((), dict(shininess=NAN), "shininess"),
    ],
)
def test_bad_material_fields_are_refused_naming_the_field(args, kwargs, field):
    with pytest.raises(InputError) as info:
        Material(*args, **kwargs)
    assert field in one_line(info)


def test_as_material_refuses_what_is_not_a_material():
    assert as_material(None) == Material() and as_material(Material(specular=1)).specular == 1.0
    with pytest.raises(InputError, match="material must be a vkhatch.Material, got str 'shiny'"):
        as_material("shiny")


def test_applications_given_as_tuples_or_dicts_are_converted():
    style = HatchingStyle(applications=[(0, 1)])  # was refused deep inside: 'tuple' has no attribute 'start'
    assert style.applications == (Application(0.0, 1.0),)
    style = HatchingStyle(applications=[(0.5, 1.0, True, [0.1, 0.2]), {"start": 0, "end": 0.5}])
    assert style.applications == (Application(0.5, 1.0, True, (0.1, 0.2)), Application(0.0, 0.5))
    hash(style)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(applications=[(1, 0)]), "start < end"),
        (dict(applications=[(0,)]), "applications[0]"),
        (dict(applications=[{"start": 0}]), "applications[0]"),
        (dict(applications=[Application(0, 1), "dark"]), "applications[1]"),
        (dict(applications=[]), "1 to 16 applications"),
        (dict(applications=[(0, 1)] * 17), "1 to 16 applications"),
        (dict(applications=3), "applications must be"),
        (dict(applications=[(0, 1, "yes")]), "application swap"),
        (dict(applications=[(0, 1, False, (0, NAN))]), "application offset"),
        (dict(texture_size=65536), "texture_size must be a power of two from 16 to 2048"),  # numpy tried 4 GiB
        (dict(texture_size=4096), "texture_size must be a power of two from 16 to 2048"),
        (dict(texture_size=500), "texture_size"),
        (dict(texture_size=512.0), "texture_size must be a whole number"),
        (dict(texture_levels=10**30), "texture_levels must be 1 to 6 for texture_size 512"),
        (dict(texture_levels=0), "texture_levels"),
        (dict(ink="black"), "ink colour"),
        (dict(paper=(1, 1, 1, 1)), "paper colour"),
        (dict(ambient="0.1"), "ambient"),
        (dict(ambient=NAN), "ambient"),
        (dict(seed=1.5), "seed"),
        (dict(seed=True), "seed"),
        (dict(stroke_width="2"), "stroke_width"),
        (dict(light_strokes="no"), "light_strokes must be True or False"),
        (dict(scheme=["lookup"]), "scheme"),
        (dict(strokes=[]), "single strokes"),
        (dict(strokes=[3]), "single strokes"),
    ],
)
def test_bad_style_fields_are_refused_naming_the_field(kwargs, field):
    with pytest.raises(InputError) as info:
        HatchingStyle(**kwargs)
    assert field in one_line(info)


def test_a_style_normalizes_lists_and_single_names():
    style = HatchingStyle(scheme="lookup", strokes="dotted", ink=[0, 0, 0.5], **dict(stroke_width=3, texture_levels=5))
    assert style.strokes == ("dotted",) and style.ink == (0.0, 0.0, 0.5)
    assert hash(style) == hash(HatchingStyle(scheme="lookup", strokes=("dotted",), ink=(0, 0, 0.5), stroke_width=3.0,
                                             texture_levels=5))  # fmt: skip


# -- as_style -----------------------------------------------------------------------------------------------------


def test_as_style_accepts_presets_style_files_and_styles(tmp_path):
    path = tmp_path / "blue.toml"
    path.write_text('base = "ink"\nink = [0.0, 0.0, 0.6]\n')
    assert as_style("pencil") is PRESETS["pencil"]
    assert as_style(None) is PRESETS["hatch"]  # the default: hatching with outlines
    assert as_style(str(path)) == as_style(path) == load_style_file(path)
    assert as_style(path).ink == (0.0, 0.0, 0.6)
    style = HatchingStyle(seed=3)
    assert as_style(style) is style


@pytest.mark.parametrize(
    "value, message",
    [
        ("nope", "style: unknown style 'nope'"),
        ("missing.toml", "style: style file 'missing.toml' does not exist"),
        (
            3,
            "style must be a HatchingStyle, a preset name (hatch, pencil, ink, charcoal, brush, dots, pointillism, mosaic, oil)",
        ),
        (["ink"], "got list ['ink']"),
        ({"base": "ink"}, "got dict"),
        ("a\0.toml", "cannot read style file 'a\\x00.toml': embedded null byte"),
    ],
)
def test_as_style_refuses_anything_else_naming_the_argument(value, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError) as info:
        as_style(value)
    assert message in one_line(info)
    with pytest.raises(InputError, match="^light_style"):
        as_style(value, argument="light_style")


# -- style files --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        ('base = ["ink"]\n', "unknown base preset ['ink']"),  # was TypeError: unhashable type: 'list'
        ("base = 3\n", "unknown base preset 3"),
        ("texture_size = 65536\n", "texture_size must be a power of two from 16 to 2048, got 65536"),
        ("texture_levels = 40\n", "texture_levels must be 1 to 6"),
        ("ink = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),  # was a RecursionError
    ],
)
def test_style_file_values_are_refused_in_one_line(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    made = stroke_texture._make_cached.cache_info().misses
    with pytest.raises(InputError) as info:
        load_style_file(path)
    assert message in one_line(info) and str(path) in str(info.value)
    assert stroke_texture._make_cached.cache_info().misses == made  # refused, not generated


# -- meshes -------------------------------------------------------------------------------------------------------


def _box_file(folder: Path, ext: str) -> Path:
    path = folder / f"box.{ext}"
    trimesh.creation.box().export(path)
    return path


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "off", "glb", "3mf"])
def test_the_usual_formats_load(tmp_path, ext):
    assert load_mesh(_box_file(tmp_path, ext)).face_count == 12


@pytest.mark.parametrize(
    "name, data, message",
    [
        ("empty.glb", b"", "the file is empty"),  # was "index 0 is out of bounds"
        ("empty.gltf", b"", "the file is empty"),  # was "model.gltf"
        ("random.gltf", bytes(range(256)) * 4, "not a valid GLTF file"),
        ("random.glb", bytes(range(256)) * 4, "not a valid GLB file"),
        ("random.3mf", bytes(range(256)) * 4, "not a valid 3MF file"),  # was "No module named 'networkx'"
        ("random.off", bytes(range(256)) * 4, "not a valid OFF file"),  # was "No module named 'charset_normalizer'"
        ("random.obj", bytes(range(256)) * 4, "has no triangles"),  # was "No module named 'charset_normalizer'"
        ("random.stl", bytes(range(256)) * 4, "has no triangles"),
        ("model.qqq", b"v 0 0 0\n", "unknown format .qqq (`vkhatch formats` lists those it reads)"),
        ("model", b"v 0 0 0\n", "no file extension"),
        ("points.xyz", b"0 0 0\n1 0 0\n", "format XYZ holds points, not triangles"),
        ("wrong.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "not a valid OBJ file (IndexError: index 8"),
    ],
)
def test_unreadable_meshes_are_one_line_naming_the_file(tmp_path, name, data, message):
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(InputError) as info:
        load_mesh(path)
    text = one_line(info)
    assert name in text and message in text, text


def test_a_format_whose_package_is_missing_is_refused_up_front(tmp_path, monkeypatch):
    from trimesh.exceptions import ExceptionWrapper
    from trimesh.exchange import load as loaders

    path = _box_file(tmp_path, "3mf")
    monkeypatch.setitem(loaders.mesh_loaders, "3mf", ExceptionWrapper(ModuleNotFoundError("No module named 'lxml'")))
    assert mesh_formats()["3mf"] == "lxml"
    with pytest.raises(InputError, match=r"^cannot read mesh '.*box.3mf': format 3MF needs package lxml$"):
        load_mesh(path)


def test_a_package_missing_while_parsing_is_named(tmp_path, monkeypatch):
    path = tmp_path / "latin1.obj"
    path.write_bytes("# caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".encode("latin-1"))
    assert load_mesh(path).face_count == 1  # non-UTF-8 text is decoded (charset-normalizer)

    def fails(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'charset_normalizer'", name="charset_normalizer")

    monkeypatch.setattr(trimesh, "load", fails)
    with pytest.raises(InputError, match="format OBJ needs package charset-normalizer$"):
        load_mesh(path)


def test_optional_format_packages_are_installed():
    """The project's dependencies: scipy (vertex normals of big meshes), charset-normalizer
    (non-UTF-8 text meshes), networkx and lxml (3MF)."""
    import charset_normalizer  # noqa: F401
    import lxml  # noqa: F401
    import networkx  # noqa: F401
    import scipy.sparse  # noqa: F401

    assert {mesh_formats()[name] for name in ("obj", "ply", "stl", "off", "glb", "gltf", "3mf")} == {None}


def _grid_mesh(side: int) -> trimesh.Trimesh:
    """A smooth open surface of 2 (side - 1)^2 triangles sharing vertices."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, side), np.linspace(0.05, np.pi - 0.05, side))
    vertices = np.stack([np.cos(u) * np.sin(v), np.cos(v), np.sin(u) * np.sin(v)], -1).reshape(-1, 3)
    index = np.arange(side * side).reshape(side, side)
    a, b, c, d = index[:-1, :-1].ravel(), index[:-1, 1:].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)])
    return trimesh.Trimesh(vertices, faces, process=False)


def test_a_large_mesh_loads(tmp_path):
    """250k triangles without normals in the file: trimesh computes vertex normals, which
    without scipy is a per-vertex Python loop (100k triangles took about 40 s; 1M did not
    finish in 120 s). With scipy 1M triangles load in about 3-4 s on a 2-core machine."""
    path = tmp_path / "grid.ply"
    _grid_mesh(355).export(path)
    mesh = load_mesh(path)  # the suite's time limit is what would catch the per-vertex loop
    assert mesh.face_count == 2 * 354**2 and np.isfinite(mesh.vertices).all()


# -- empty pictures -----------------------------------------------------------------------------------------------


def _soup(triangles) -> trimesh.Trimesh:
    corners = np.asarray(triangles, dtype=np.float64).reshape(-1, 3)
    return trimesh.Trimesh(corners, np.arange(len(corners)).reshape(-1, 3), process=False)


def test_empty_picture_reasons():
    size = (64, 48)
    teapot = load_mesh(None)
    assert empty_picture_reason(teapot, fit_camera(teapot, 64 / 48), size) is None

    flat = prepare_mesh(_soup([[[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 0, 0], [0, 1, 0], [0, 1, 0]]]), "flat")
    assert empty_picture_reason(flat, fit_camera(flat, 64 / 48), size) == (
        "all 2 faces of mesh 'flat' are degenerate (zero area)"
    )
    away = Camera(eye=tuple(teapot.center + [0, 0, 10]), target=tuple(teapot.center + [0, 0, 20]))
    assert empty_picture_reason(teapot, away, size) == "mesh 'teapot' is entirely outside the camera's view"
    far = Camera(eye=tuple(teapot.center + [0, 0, 1e5]), target=tuple(teapot.center), far=2e5)
    assert "too small to cover a pixel" in empty_picture_reason(teapot, far, size)
    behind = Camera(eye=tuple(teapot.center), target=tuple(teapot.center + [0, 0, 1]))  # inside the mesh
    assert empty_picture_reason(teapot, behind, size) is None


@pytest.mark.parametrize(
    "light, message",
    [
        ([None], "light[0]: a light is (x, y, z) or (x, y, z, intensity), or a vkhatch.Light, got None"),
        ([Light(), 5], "light[1]: a light is (x, y, z) or (x, y, z, intensity), or a vkhatch.Light, got 5"),
        ([(1, 2)], "light[0]: a light is (x, y, z) or (x, y, z, intensity), or a vkhatch.Light, got (1, 2)"),
        ([(1, "a", 2)], "light[0] direction must be a number, got 'a'"),
        ([(1, 1, 1, None)], "light[0] intensity must be a number, got None"),
    ],
)
def test_render_refuses_a_bad_light_in_a_list_naming_it(light, message):
    with pytest.raises(InputError) as excinfo:
        vkhatch.render(light=light, size=(32, 24))  # refused before any device work
    assert one_line(excinfo) == message


@pytest.mark.parametrize(
    "args, message",
    [
        ((None,), "plan must be a vkhatch.ScenePlan (from plan_scene), got NoneType None"),
        (("scene.toml",), "plan must be a vkhatch.ScenePlan (from plan_scene), got str 'scene.toml'"),
    ],
)
def test_explain_scene_refuses_what_is_not_a_plan_naming_the_argument(args, message):
    with pytest.raises(InputError) as excinfo:
        vkhatch.explain_scene(*args)
    assert one_line(excinfo) == message


@pytest.mark.parametrize(
    "args, message",
    [
        (
            (None, HatchingStyle(), (64, 48)),
            "plan must be a vkhatch.plan.frame.Plan (from plan_frame), got NoneType None",
        ),
        ((plan_frame(HatchingStyle()), "hatch", (64, 48)), "style must be a vkhatch.HatchingStyle, got str 'hatch'"),
        ((plan_frame(HatchingStyle()), HatchingStyle(), (0, 48)), "image size must be positive, got 0x48"),
    ],
)
def test_explain_refuses_bad_arguments_naming_them(args, message):
    with pytest.raises(InputError) as excinfo:
        explain(*args)
    assert one_line(excinfo).startswith(message)


# -- names the system refuses -------------------------------------------------------------------------------------

LONG = "a" * 300  # longer than a file name may be (ENAMETOOLONG)


@pytest.mark.parametrize(
    "load",
    [
        lambda folder: load_mesh(folder / f"{LONG}.obj"),
        lambda folder: vkhatch.Billboard(image=folder / f"{LONG}.png"),
        lambda folder: vkhatch.as_style(str(folder / f"{LONG}.png")),
        lambda folder: scene(folder, f'[[object]]\nmesh = "{LONG}.obj"\n'),
        lambda folder: scene(folder, '[[object]]\nmesh = "bad\\u0000name.obj"\n'),
        lambda folder: scene(folder, f'[[object]]\nmesh = "teapot"\nstyle = "{LONG}"\n'),
        lambda folder: scene(folder, f'[[billboard]]\nimage = "{LONG}.png"\n'),
        lambda folder: scene(
            folder, '[[object]]\nmesh = "teapot"\nstyle = { preset = "ink", strokes = ["a\\u0000.png"] }\n'
        ),
    ],
    ids=["mesh", "billboard", "style", "scene-mesh", "scene-mesh-nul", "scene-style", "scene-drawing", "scene-stroke"],
)
def test_a_name_the_system_refuses_is_one_line(tmp_path, load):
    """A file name too long for the system, or holding a NUL character, was an OSError or
    ValueError (a traceback from the command line); it is an InputError naming the path."""
    with pytest.raises(InputError) as excinfo:
        load(tmp_path)
    message = one_line(excinfo)
    assert "aaaaaaaa" in message or "\\x00" in message, message


def scene(folder: Path, text: str):
    (folder / "scene.toml").write_text(text)
    return vkhatch.load_scene(folder / "scene.toml")
