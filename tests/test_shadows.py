"""Cast shadows (issue 25): inputs, the plan, what re-renders, the GPU's shadows held to a
float64 ray-casting twin (vkhatch/reference/shadows.py), the bias's bounds and the hard cases.

Twin comparison: the lighting pass's intensity (a light pass of its own: fuse_lighting=False)
against the lighting twin with the ray-cast visibility, to TOLERANCE on every covered pixel
except those within EDGE_BAND pixels of a shadow edge of the twin (the map's texels and the
3x3 filter soften and move the edge there); at most EXCUSED_SHARE of the covered pixels may
be excused that way.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from scipy import ndimage

from vkhatch import Camera, InputError, Light, Scene, SceneObject, explain_scene, load_mesh, plan_scene
from vkhatch.model.shadows import leak_bound_texels
from vkhatch.reference.shadows import shadowed_light
from vkhatch.rendering.renderer import Renderer

SIZE = (128, 96)
TOLERANCE = 2e-3  # float16 normals and float32 positions are shared; what is left is float32 lighting
EDGE_BAND = 1  # pixels around the twin's shadow edges
EXCUSED_SHARE = 0.1
LIGHT = Light(direction=(-0.6, 1.0, 0.35), intensity=0.9, shadows=True)
CAMERA = Camera(eye=(4.0, 5.0, 6.5), target=(0.0, 0.3, 0.0), fov_y_deg=40.0, near=0.5, far=30.0)


def moved(x: float = 0.0, y: float = 0.0, z: float = 0.0, scale: float = 1.0) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] *= scale
    matrix[:3, 3] = (x, y, z)
    return matrix


def flat_box(extents) -> object:
    """A box with a normal per face (trimesh's shares its corners, so their normals are averaged
    over three faces: shading normals tilted 55 degrees off the faces)."""
    box = trimesh.creation.box(extents=extents)
    box.unmerge_vertices()
    return load_mesh(box)


def box_meshes() -> tuple:
    """box_scene's ground, cube and ball."""
    return flat_box((6.0, 0.2, 6.0)), flat_box((1.0, 1.0, 1.0)), load_mesh(trimesh.creation.icosphere(2, 0.5))


@pytest.fixture(scope="module")
def meshes():
    return box_meshes()


def box_scene(meshes, lights=(LIGHT,), camera=CAMERA, extra=()) -> Scene:
    ground, cube, ball = meshes
    objects = (
        SceneObject(ground, moved(y=-0.1), "hatch", name="ground"),
        SceneObject(cube, moved(y=0.5), "hatch", name="cube"),
        SceneObject(ball, moved(x=1.2, y=1.4, z=1.0), "hatch", name="ball"),
        *extra,
    )
    return Scene(objects, lights=tuple(lights), camera=camera)


def gpu_light(gpu, scene: Scene, size=SIZE, quality=None):
    """(intensity (H, W), G-buffer, lighting, renderer stats) of a frame lit in its own pass."""
    with Renderer(size, context=gpu, fuse_lighting=False, quality=quality) as renderer:
        renderer.set_scene(scene)
        renderer.render()
        with np.errstate(invalid="ignore"):  # background tiles are never written: any bits, NaN too
            light = renderer.image_arrays("light")[..., 0].astype(np.float64)
        return light, renderer.gbuffer_arrays(), renderer.lighting, renderer.scene_plan.camera


def twin_light(scene: Scene, gbuffer, lighting, camera, ambient: float, lights=None):
    return shadowed_light(scene, gbuffer, lighting, camera.view_matrix(), ambient, lights)


def compare(gpu_intensity, twin_intensity, shadowed, covered) -> tuple[int, int]:
    """(pixels off by more than TOLERANCE away from the twin's shadow edges, pixels excused)."""
    edges = shadowed ^ ndimage.binary_erosion(shadowed) | (~shadowed & ndimage.binary_dilation(shadowed))
    band = ndimage.binary_dilation(edges, iterations=EDGE_BAND)
    far = covered & ~band
    wrong = far & (np.abs(gpu_intensity - twin_intensity) > TOLERANCE)
    return int(wrong.sum()), int((covered & band).sum())


def check_against_twin(gpu_intensity, twin_intensity, twin_visibility, covered, share=EXCUSED_SHARE) -> None:
    wrong, excused = compare(gpu_intensity, twin_intensity, twin_visibility, covered)
    assert excused <= share * covered.sum(), f"{excused} pixels excused near shadow edges"
    assert wrong == 0, f"{wrong} pixels differ from the ray-cast twin by more than {TOLERANCE} away from edges"


# -- inputs ----------------------------------------------------------------------------------


def test_light_shadows_must_be_true_or_false():
    assert Light(shadows=True).shadows and not Light().shadows
    with pytest.raises(InputError, match="light shadows must be True or False, got 'yes'"):
        Light(shadows="yes")


def test_a_scene_file_light_takes_shadows(tmp_path):
    from vkhatch import load_scene

    path = tmp_path / "s.toml"
    path.write_text('[[light]]\ndirection = [0, 1, 0]\nshadows = true\n[[object]]\nmesh = "teapot"\n')
    assert load_scene(path).lights[0].shadows
    path.write_text('[[light]]\ndirection = [0, 1, 0]\nshadows = 1\n[[object]]\nmesh = "teapot"\n')
    with pytest.raises(InputError, match=r"\[\[light\]\] 1: shadows must be True or False, got 1"):
        load_scene(path)


def test_too_many_shadow_layers_is_one_line(meshes):
    lights = [Light(position=(0, 3, float(i)), shadows=True) for i in range(2)]
    with pytest.raises(InputError, match="at most 8 shadow-map tiles"):
        plan_scene(box_scene(meshes, lights), SIZE)
        explain_scene(plan_scene(box_scene(meshes, lights), SIZE))


# -- the plan and what re-renders ---------------------------------------------------------------


def test_the_plan_lists_the_maps_or_says_none_is_cast(meshes):
    rows = explain_scene(plan_scene(box_scene(meshes, (Light(),)), SIZE))
    assert [r.detail for r in rows if r.name == "shadow maps"] == ["no light casts shadows (shadows = true, --shadows)"]
    rows = explain_scene(plan_scene(box_scene(meshes), SIZE))
    (row,) = [r for r in rows if r.name == "shadow maps"]
    assert row.kind == "image" and row.bytes == 2048 * 2048 * 4 and "1 layer of 2048x2048" in row.detail


def test_no_casting_light_makes_no_map_and_no_shadow_code(gpu, meshes):
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(box_scene(meshes, (Light(),)))
        renderer.render()
        assert renderer.shadow_maps is None and renderer.stats["shadow_maps"] == 0
        assert not any(p.shadows for p in renderer.passes)
        renderer.set_lights((LIGHT,))
        renderer.render()
        assert renderer.shadow_maps is not None and renderer.stats["shadow_maps"] == 1
        assert all(p.shadows for p in renderer.passes if hasattr(p, "shadows") and "SHADOWS" in
                   {c.name for c in p.constants})  # fmt: skip
        renderer.set_lights((Light(),))  # back: the maps are released
        renderer.render()
        assert renderer.shadow_maps is None


def test_only_stale_layers_are_rendered_again(gpu, meshes):
    other = Light(direction=(0.7, 1.0, -0.2), intensity=0.5, shadows=True)
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(box_scene(meshes, (LIGHT, other)))
        renderer.render()
        assert renderer.stats["shadow_maps"] == 2  # one layer per directional light
        renderer.set_object_style("cube", "ink")  # restyling: none
        renderer.render()
        assert renderer.stats["shadow_maps"] == 2
        nearby = dataclasses.replace(CAMERA, eye=(4.2, 5.0, 6.3))  # the camera moves; every object stays in view
        renderer.set_camera(nearby)
        renderer.render()
        assert renderer.stats["shadow_maps"] == 2
        assert renderer.stats["raster_passes"] == 2
        turned = dataclasses.replace(other, direction=(0.6, 1.0, -0.4))  # relighting: only the light that moved
        renderer.set_lights((LIGHT, turned))
        renderer.render()
        assert renderer.stats["shadow_maps"] == 3
        renderer.set_object_transform("ball", moved(x=-1.0, y=1.4, z=1.0))  # a caster moved: both
        renderer.render()
        assert renderer.stats["shadow_maps"] == 5


# -- the twin --------------------------------------------------------------------------------------


def test_shadows_match_the_ray_cast_twin(gpu, meshes):
    scene = box_scene(meshes)
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    ambient = scene.objects[0].style.ambient
    twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, ambient)
    assert 0.03 * covered.sum() < seen[covered].sum()  # shadows are there to be compared
    check_against_twin(intensity, twin, seen, covered)


def test_a_broken_twin_fails_the_comparison(gpu, meshes):
    """The comparison can fail: a twin casting from a light turned by about 10 degrees, or casting no
    shadow at all, differs from the GPU away from the excused edges."""
    scene = box_scene(meshes)
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    ambient = scene.objects[0].style.ambient
    turned = (dataclasses.replace(LIGHT, direction=(-0.75, 1.0, 0.2)),)
    for lights in (turned, (dataclasses.replace(LIGHT, shadows=False),)):
        twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, ambient, lights)
        with pytest.raises(AssertionError, match="differ from the ray-cast twin|excused"):
            check_against_twin(intensity, twin, seen, covered)


def test_a_point_light_s_shadows_match_the_twin(gpu, meshes):
    point = Light(position=(-1.5, 3.0, 1.0), intensity=0.9, range=20.0, shadows=True)
    scene = box_scene(meshes, (point,))
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, scene.objects[0].style.ambient)
    assert 0.05 * covered.sum() < seen[covered].sum()
    check_against_twin(intensity, twin, seen, covered)


# -- the bias's bounds -----------------------------------------------------------------------------


@pytest.mark.parametrize(("degrees", "smooth"), [(0.0, False), (45.0, False), (80.0, False), (88.5, False),
                                                 (45.0, True), (80.0, True)])  # fmt: skip
def test_no_acne_on_a_lit_plane(gpu, meshes, degrees, smooth):
    """A plane with nothing above it, lit at angle theta from its normal: with tan theta <= 50
    (n.l >= 0.02) no pixel loses light (the shadowed frame equals the unshadowed one). `smooth`:
    trimesh's box, whose corner normals are averaged over three faces (shading normals up to 55
    degrees off the face: the bias takes the geometric normal's slope where it is steeper)."""
    ground = load_mesh(trimesh.creation.box(extents=(6.0, 0.2, 6.0))) if smooth else meshes[0]
    angle = np.radians(degrees)
    toward = (np.sin(angle), np.cos(angle), 0.3 * np.sin(angle))
    camera = Camera(eye=(0.0, 4.0, 5.0), target=(0.0, 0.0, 0.0), fov_y_deg=40.0, near=0.5, far=30.0)
    results = []
    for shadows in (False, True):
        scene = Scene((SceneObject(ground, moved(y=-0.1), "hatch", name="ground"),),
                      lights=(Light(direction=toward, shadows=shadows),), camera=camera)  # fmt: skip
        results.append(gpu_light(gpu, scene))
    (plain, gbuffer, *_), (shadowed, *_) = results
    covered = gbuffer["normal"][..., 3] > 0.5
    assert covered.mean() > 0.3
    assert np.abs(plain - shadowed)[covered].max() <= 1e-6


def test_light_leaks_at_a_contact_stay_within_the_bound(gpu, meshes):
    """Peter panning: on the ground at the foot of the cube (light 45 degrees off the ground's
    normal, the draft preset's 1024-texel map and single tap) the GPU's shadow edge lies within
    leak_bound_texels map texels (plus a pixel) of the twin's, measured on the ground in world units."""
    light = Light(direction=(-1.0, 1.0, 0.0), intensity=0.9, shadows=True)
    camera = Camera(eye=(3.0, 2.5, 2.0), target=(0.8, 0.0, 0.0), fov_y_deg=30.0, near=0.2, far=30.0)
    scene = box_scene(meshes, (light,), camera=camera)
    size = (256, 192)
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene, size=size, quality="draft")
    ambient = scene.objects[0].style.ambient
    twin, shadowed, covered, world, normals = twin_light(scene, gbuffer, lighting, camera, ambient)
    top = (normals[:, 1] > 0.99) & (np.abs(world[:, 1]) < 1e-3)  # the ground's top face
    lit_there = ambient + 0.9 * np.cos(np.radians(45.0))
    gpu_dark = intensity[covered][top] < (ambient + lit_there) / 2
    twin_dark = shadowed[covered][top]
    assert twin_dark.sum() > 100
    points = world[top][:, [0, 2]]
    # The light frustum spans the receivers' box; a texel on the ground is its width / cos 45.
    span = np.ptp(np.array([o.world_bounds for o in scene.objects]).reshape(-1, 3) @ [1, 1, 0], axis=0) / np.sqrt(2)
    texel = span * 1.05 / 1024 / np.cos(np.radians(45.0))
    pixel = float(np.median(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    reach = leak_bound_texels(0, np.cos(np.radians(45.0))) * texel + 2 * pixel
    wrong = np.nonzero(gpu_dark != twin_dark)[0]
    other = np.nonzero(twin_dark)[0] if len(wrong) else []
    for i in wrong:  # every disagreement lies within reach of the twin's edge
        opposite = points[twin_dark != twin_dark[i]] if twin_dark[i] else points[twin_dark]
        assert np.min(np.linalg.norm(opposite - points[i], axis=1)) <= reach, (i, len(other))
    assert len(wrong) < 0.05 * len(points)


# -- hard cases ------------------------------------------------------------------------------------


def finite_frame(gpu, scene, size=SIZE):
    with Renderer(size, context=gpu) as renderer:
        renderer.set_scene(scene)
        picture = renderer.render()
        lighting = renderer.lighting
    assert picture.dtype == np.uint8
    assert np.isfinite(lighting.shadow_tiles).all()
    return picture


def test_hard_case_light_grazing_a_plane(gpu, meshes):
    grazing = Light(direction=(1.0, 1e-4, 0.0), shadows=True)  # n.l = 1e-4 on the ground
    picture = finite_frame(gpu, box_scene(meshes, (grazing,)))
    assert picture.std() > 0


def test_hard_case_light_exactly_behind_an_object(gpu, meshes):
    behind = Light(direction=tuple(-np.asarray(CAMERA.eye) / np.linalg.norm(CAMERA.eye)), shadows=True)
    scene = box_scene(meshes, (behind,))
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, scene.objects[0].style.ambient)
    assert np.isfinite(intensity[covered]).all()
    check_against_twin(intensity, twin, seen, covered)


def test_hard_case_light_inside_a_closed_mesh(gpu, meshes):
    """A point light inside the cube: nothing outside it is lit by that light."""
    inside = Light(position=(0.0, 0.5, 0.0), intensity=0.9, shadows=True)
    scene = box_scene(meshes, (inside,))
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    ambient = scene.objects[0].style.ambient
    covered = gbuffer["normal"][..., 3] > 0.5
    assert np.isfinite(intensity[covered]).all()
    assert np.abs(intensity[covered] - ambient).max() <= 1e-6


def test_hard_case_objects_far_outside_the_view_cast_into_it(gpu, meshes):
    """A slab high above the scene, outside the camera's view, shadows the ground below it."""
    ground, cube, _ = meshes
    slab = SceneObject(flat_box((2.0, 0.1, 2.0)), moved(y=40.0), "hatch", name="slab")
    overhead = Light(direction=(0.0, 1.0, 0.0), shadows=True)
    camera = Camera(eye=(0.0, 4.0, 6.0), target=(0.0, 0.0, 0.0), fov_y_deg=35.0, near=0.5, far=30.0)
    scene = Scene((SceneObject(ground, moved(y=-0.1), "hatch", name="ground"), slab), lights=(overhead,),
                  camera=camera)  # fmt: skip
    assert plan_scene(scene, SIZE).drawn == (0,)  # the slab is not in view
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, scene.objects[0].style.ambient)
    assert seen[covered].sum() > 200
    check_against_twin(intensity, twin, seen, covered)


def test_hard_case_a_scene_a_million_units_across(gpu, meshes):
    scale = 1e6 / 6.0
    ground, cube, ball = meshes
    objects = (
        SceneObject(ground, moved(y=-0.1 * scale, scale=scale), "hatch", name="ground"),
        SceneObject(cube, moved(y=0.5 * scale, scale=scale), "hatch", name="cube"),
    )
    camera = Camera(eye=tuple(np.asarray(CAMERA.eye) * scale), target=(0.0, 0.3 * scale, 0.0), fov_y_deg=40.0,
                    near=0.5 * scale, far=30.0 * scale)  # fmt: skip
    scene = Scene(objects, lights=(LIGHT,), camera=camera)
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, scene.objects[0].style.ambient)
    assert seen[covered].sum() > 50
    check_against_twin(intensity, twin, seen, covered)


def test_hard_case_a_point_light_on_a_surface(gpu, meshes):
    """A point light on the cube's top face: everything under that plane is in the cube's
    shadow, so the shadow edges run long (up to a quarter of the pixels lie next to one)."""
    on_top = Light(position=(0.0, 1.0, 0.0), intensity=0.9, shadows=True)
    scene = box_scene(meshes, (on_top,))
    intensity, gbuffer, lighting, camera = gpu_light(gpu, scene)
    covered = gbuffer["normal"][..., 3] > 0.5
    assert np.isfinite(intensity[covered]).all()
    twin, seen, covered, *_ = twin_light(scene, gbuffer, lighting, camera, scene.objects[0].style.ambient)
    check_against_twin(intensity, twin, seen, covered, share=0.25)


# -- billboards and light orbits ---------------------------------------------------------------------


def disc_drawing(radius: float) -> np.ndarray:
    """A 64x64 RGBA drawing: black ink covering a centred disc of `radius` (in half-widths)."""
    ys, xs = np.mgrid[0:64, 0:64]
    inside = np.hypot(xs - 31.5, ys - 31.5) <= radius * 32
    return np.dstack([np.zeros((64, 64, 3)), inside.astype(np.float64)])


def darkened(gpu, scene: Scene) -> np.ndarray:
    """(H, W) bool: covered pixels the scene's casting lights darken (by more than 0.01)."""
    plain = dataclasses.replace(scene, lights=tuple(dataclasses.replace(x, shadows=False) for x in scene.lights))
    shadowed, gbuffer, *_ = gpu_light(gpu, scene)
    plain_light = gpu_light(gpu, plain)[0]
    return ((plain_light - shadowed) > 0.01) & (gbuffer["normal"][..., 3] > 0.5)


def test_billboards_cast_from_their_coverage_and_receive(gpu, meshes):
    """A cut-out disc casts a disc, not its quad: its shadow on the ground is pi/4 of a fully
    covered drawing's of the same size (within 20 %); and a billboard under a slab receives the
    slab's shadow."""
    from vkhatch import Billboard

    ground = SceneObject(meshes[0], moved(y=-0.1), "hatch", name="ground")
    side = Light(direction=(1.0, 1.0, 0.0), shadows=True)
    above = Camera(eye=(0.0, 8.0, 0.5), target=(0.0, 0.0, 0.0), fov_y_deg=40.0, near=0.5, far=30.0)
    areas = []
    for radius in (1.0, 2.0):  # 2.0: the whole square is ink
        board = Billboard(disc_drawing(radius), position=(0.0, 1.5, 0.0), height=1.2)
        scene = Scene((ground, SceneObject.from_billboard(board)), lights=(side,), camera=above)
        areas.append(darkened(gpu, scene).sum())
    disc, square = areas
    assert square > 100
    assert 0.8 * np.pi / 4 < disc / square < 1.2 * np.pi / 4
    overhead = Light(direction=(0.0, 1.0, 0.35), shadows=True)
    camera = Camera(eye=(0.0, 5.0, 6.0), target=(0.0, 0.5, 0.0), fov_y_deg=40.0, near=0.5, far=30.0)
    board = SceneObject.from_billboard(Billboard(disc_drawing(2.0), position=(0.0, 0.8, 0.0), height=1.2))
    slab = SceneObject(flat_box((0.6, 0.05, 3.0)), moved(y=2.5, z=0.3), "hatch", name="slab")
    with Renderer(SIZE, context=gpu, fuse_lighting=False, extra_channels=("object_id",)) as renderer:
        renderer.set_scene(Scene((ground, board, slab), lights=(dataclasses.replace(overhead, shadows=False),),
                                 camera=camera))  # fmt: skip
        renderer.render()
        plain = renderer.image_arrays("light")[..., 0]
        renderer.set_lights((overhead,))
        renderer.render()
        shadowed = renderer.image_arrays("light")[..., 0]
        on_board = np.rint(renderer.gbuffer_arrays()["object_id"][..., 0]) == 2
    assert on_board.sum() > 50
    # only the board's pixels: tiles with no surface are not written (image_arrays), so may hold anything
    assert 0.1 < ((plain[on_board] - shadowed[on_board]) > 0.01).mean() < 0.9  # the slab's band across it


def test_a_light_orbit_moves_the_shadow_and_not_the_strokes(gpu, meshes):
    """A light orbit re-renders the map every frame and never rasterizes again (the G-buffer,
    hence where each stroke lies on the surfaces, stays); the shadow moves."""
    from vkhatch.app.animation import orbit_lights

    scene = box_scene(meshes)
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene)
        renderer.render()
        gbuffer = renderer.gbuffer_arrays()
        pictures = []
        for degrees in (0.0, 90.0, 180.0):
            renderer.set_lights(orbit_lights(scene.lights, degrees))
            pictures.append(renderer.render())
        assert renderer.stats["raster_passes"] == 1 and renderer.stats["shadow_maps"] == 3  # 0 degrees: as it was
        for name, channel in renderer.gbuffer_arrays().items():
            np.testing.assert_array_equal(channel, gbuffer[name])
    assert all(np.abs(a.astype(int) - b).sum() > 0 for a, b in zip(pictures, pictures[1:], strict=False))


# -- the command line ------------------------------------------------------------------------------


def test_the_command_line_casts_with_shadows(tmp_path):
    """--shadows: `vkhatch plan` lists the map, `vkhatch render` draws darker where the teapot
    shades itself; a scene file's shadows = "yes" is one line and no picture."""
    import json

    import imageio.v3 as iio
    from cli_harness import run_in_process

    rows = [json.loads(line) for line in run_in_process(["plan", "--shadows", "--json"], tmp_path).stdout.splitlines()]
    (row,) = [r for r in rows if r["name"] == "shadow maps"]
    assert row["kind"] == "image" and row["bytes"] == 2048 * 2048 * 4
    pictures = []
    for extra in ([], ["--shadows"]):
        out = tmp_path / f"t{len(extra)}.png"
        result = run_in_process(
            ["render", "-o", str(out), "--size", "160x120", "--light", "-1,1,0.3", *extra], tmp_path
        )
        assert result.returncode == 0, result.stderr
        pictures.append(iio.imread(out).astype(np.float64))
    assert pictures[1].mean() < pictures[0].mean()  # the spout and handle shade the body: more ink
    scene = tmp_path / "s.toml"
    scene.write_text('[[light]]\ndirection = [0, 1, 0]\nshadows = "yes"\n[[object]]\nmesh = "teapot"\n')
    result = run_in_process(["render", str(scene), "-o", str(tmp_path / "s.png")], tmp_path)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "shadows must be True or False" in result.stderr and not (tmp_path / "s.png").exists()
