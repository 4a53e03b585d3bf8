"""A renderer that refused a change is left exactly as it was: any sequence of accepted changes
(styles, lights, cameras, materials, objects, meshes) and refused ones (each raising
vkhatch.InputError), and after every refused call the renderer's public state is the same
objects and values, and its next frame is byte-identical to the frame before the call."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vkhatch import Camera, HatchingStyle, InputError, Light, Material, Renderer, Scene, SceneObject
from vkhatch.io.mesh_file import load_mesh

SIZE = (24, 16)


@pytest.fixture(scope="module")
def meshes():
    return {"teapot": load_mesh(None), "box": load_mesh(trimesh.creation.box())}


def base_scene(meshes) -> Scene:
    right = np.eye(4)
    right[0, 3] = 3.0
    return Scene(
        (
            SceneObject(meshes["teapot"], np.eye(4), "hatch", name="teapot"),
            SceneObject(meshes["box"], right, "ink", Material(specular=0.4), name="box"),
        )
    )


@pytest.fixture(scope="module")
def renderer(gpu):
    with Renderer(SIZE, context=gpu) as renderer:
        yield renderer


def moved(x: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, 0.0, 0.5)
    return matrix


# Accepted changes: (label, call). Each must succeed from any state the others leave.
GOOD = [
    ("style ink", lambda r, m: r.set_style("ink")),
    ("style pencil", lambda r, m: r.set_style("pencil")),
    ("style hatch", lambda r, m: r.set_style(HatchingStyle())),
    ("one light", lambda r, m: r.set_lights([Light(direction=(1.0, 1.0, 1.0))])),
    ("two lights", lambda r, m: r.set_lights([(0.0, 1.0, 0.0, 0.5), Light(position=(2.0, 2.0, 2.0), range=5.0)])),
    ("camera", lambda r, m: r.set_camera(Camera(eye=(3.0, 2.0, 6.0), target=(0.5, 0.5, 0.0), far=40.0))),
    ("framed", lambda r, m: r.set_camera(None)),
    ("shiny", lambda r, m: r.set_material(Material(specular=0.5, shininess=20.0))),
    ("matte", lambda r, m: r.set_material(Material(color=(0.9, 0.8, 0.7)))),
    ("scene", lambda r, m: r.set_scene(base_scene(m))),
    ("teapot", lambda r, m: r.set_mesh(m["teapot"])),
    ("box", lambda r, m: r.set_mesh(m["box"])),
    ("render ink, lit", lambda r, m: r.render(style="ink", light=[(1.0, 0.5, 0.0)])),
]

HUGE = np.diag([1e37, 1e37, 1e37, 1.0])
NINE = [Light(direction=(0.0, 1.0, float(i))) for i in range(9)]
LOST_STROKE = HatchingStyle(scheme="lookup", strokes=("gone.png",), stroke_width=3, texture_levels=4, coverage=0.3)

# Refused calls: (label, call). Each must raise InputError, whatever the state.
BAD = [
    ("style unknown", lambda r, m: r.set_style("crayon")),
    ("style number", lambda r, m: r.set_style(3)),
    ("style lost stroke", lambda r, m: r.set_style(LOST_STROKE)),
    ("lights none", lambda r, m: r.set_lights([None])),
    ("lights nine", lambda r, m: r.set_lights(NINE)),
    ("lights text", lambda r, m: r.set_lights("sun")),
    ("camera text", lambda r, m: r.set_camera("front")),
    ("material text", lambda r, m: r.set_material("shiny")),
    ("render light none", lambda r, m: r.render(light=[None])),
    ("render style unknown", lambda r, m: r.render(style="crayon")),
    ("render good style, bad light", lambda r, m: r.render(style="pencil", light=[None])),
    ("render good style, nine lights", lambda r, m: r.render(style="ink", light=NINE)),
    ("render good light, bad style", lambda r, m: r.render(style="crayon", light=[(1.0, 0.0, 0.0)])),
    ("object style unknown object", lambda r, m: r.set_object_style("nope", "ink")),
    ("object style unknown style", lambda r, m: r.set_object_style(0, "crayon")),
    ("object style lost stroke", lambda r, m: r.set_object_style(-1, LOST_STROKE)),
    ("object flattened", lambda r, m: r.set_object_transform(0, np.diag([1.0, 0.0, 1.0, 1.0]))),
    ("object huge", lambda r, m: r.set_object_transform(0, HUGE)),
    ("object index", lambda r, m: r.set_object_transform(7, np.eye(4))),
    ("not a billboard", lambda r, m: r.move_billboard(0, (0.0, 0.0, 0.0))),
    ("add a number", lambda r, m: r.add_object(3)),
    ("scene text", lambda r, m: r.set_scene("scene.toml")),
    ("scene nine lights", lambda r, m: r.set_scene(Scene(base_scene(m).objects, lights=tuple(NINE)))),
    ("scene 33 styles", lambda r, m: r.set_scene(Scene(tuple(
        SceneObject(m["box"], moved(2.0 * i), HatchingStyle(seed=i), name=f"b{i}") for i in range(33))))),
    ("scene lost stroke", lambda r, m: r.set_scene(Scene((SceneObject(m["box"], style=LOST_STROKE),)))),
    ("mesh missing", lambda r, m: r.set_mesh("missing.obj")),
    ("mesh number", lambda r, m: r.set_mesh(3)),
    ("view lighting nan", lambda r, m: r.set_view_lighting(np.full((1, 8), np.nan))),
    ("gbuffer half good", lambda r, m: r.load_gbuffer({
        **{name: np.zeros((SIZE[1], SIZE[0], 4), np.float32) for name in r.gbuffer.channels[:1]},
        **{name: np.zeros((1, 1, 1), np.float32) for name in r.gbuffer.channels[1:]}})),
]  # fmt: skip


def public_state(renderer: Renderer) -> dict:
    """What a caller can see of a renderer: the style, camera, lights, material, scene and mesh
    (the same objects where they are objects), the lights as the passes get them, the passes."""
    return {
        "style": renderer.style,
        "camera": renderer.camera,
        "lights": renderer.lights,
        "material": renderer.material,
        "scene": id(renderer.scene),
        "mesh": id(renderer.mesh),
        "view lights": renderer.view_lights.tobytes(),
        "view tan": renderer.lighting.view_tan,
        "passes": tuple(id(p) for p in renderer.passes),
        "channels": tuple(renderer.gbuffer.channels),
    }


@settings(max_examples=30, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
@given(
    steps=st.lists(
        st.tuples(st.sampled_from(range(len(GOOD))), st.lists(st.sampled_from(range(len(BAD))), max_size=3)),
        min_size=1,
        max_size=4,
    )
)
def test_a_refused_change_leaves_the_renderer_as_it_was(renderer, meshes, steps):
    renderer.set_scene(base_scene(meshes))
    for good, bads in steps:
        GOOD[good][1](renderer, meshes)
        frame, state = renderer.render(), public_state(renderer)
        for bad in bads:
            label, call = BAD[bad]
            with pytest.raises(InputError):
                call(renderer, meshes)
            assert public_state(renderer) == state, f"{label!r} (after {GOOD[good][0]!r}) changed the renderer"
            assert renderer.render().tobytes() == frame.tobytes(), (
                f"{label!r} (after {GOOD[good][0]!r}) changed the frame"
            )


@pytest.mark.parametrize("label", [label for label, _ in BAD])
def test_every_refused_call_is_refused_from_a_scene_and_from_a_mesh(renderer, meshes, label):
    """Each refused call once from a scene and once from a single mesh (the property test
    above draws them at random)."""
    call = dict(BAD)[label]
    for start in (lambda: renderer.set_scene(base_scene(meshes)), lambda: renderer.set_mesh(meshes["teapot"])):
        start()
        frame, state = renderer.render(), public_state(renderer)
        with pytest.raises(InputError):
            call(renderer, meshes)
        assert public_state(renderer) == state, label
        assert renderer.render().tobytes() == frame.tobytes(), label
