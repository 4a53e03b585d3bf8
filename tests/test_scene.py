"""Scenes: several objects in their own styles in one frame, the planner, incremental frames."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy import ndimage

import vkhatch
from vkhatch import InputError, Material, Scene, SceneObject, explain_scene, load_mesh, plan_scene
from vkhatch.plan.frame import plan_frame
from vkhatch.reference.tiles import classify_group_tiles, classify_tiles
from vkhatch.rendering.renderer import Renderer

SIZE = (160, 96)


def moved(x: float, scale: float = 1.0, y: float = 0.0) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] *= scale
    matrix[0, 3], matrix[1, 3] = x, y
    return matrix


@pytest.fixture(scope="module")
def meshes():
    return load_mesh(None), load_mesh(trimesh.creation.icosphere(3, 1.0))


def three_styles(meshes) -> Scene:
    teapot, ball = meshes
    return Scene(
        (
            SceneObject(teapot, moved(-2.0), "hatch", name="teapot"),
            SceneObject(ball, moved(0.9, 1.3), "ink", name="ball"),
            SceneObject(teapot, moved(3.2, 0.7), "pencil", name="small"),
        )
    )


def output_blocks(ids: np.ndarray, factor: int) -> np.ndarray:
    """(H, W, factor * factor) object ids of each output pixel's block of render pixels."""
    height, width = ids.shape[0] // factor, ids.shape[1] // factor
    blocks = ids[: height * factor, : width * factor].reshape(height, factor, width, factor)
    return blocks.transpose(0, 2, 1, 3).reshape(height, width, factor * factor)


@pytest.mark.parametrize("supersample", [1, 2])
def test_three_styles_in_one_frame_match_each_object_alone(gpu, meshes, supersample):
    scene = three_styles(meshes)
    camera = plan_scene(scene, SIZE).camera
    with Renderer(SIZE, context=gpu, supersample=supersample) as renderer:
        renderer.set_scene(scene)
        picture = renderer.render()
        blocks = output_blocks(np.rint(renderer.gbuffer_arrays()["object_id"][..., 0]).astype(int), supersample)
        alone = []
        for obj in scene.objects:
            renderer.set_scene(Scene((obj,), camera=camera))
            alone.append(renderer.render())
        renderer.set_scene(Scene(scene.objects, camera=camera))
        renderer.set_style("hatch")  # every object in one style
        all_hatch = renderer.render()
    covered = (blocks > 0).any(axis=-1)  # supersampled: an output pixel partly on an object too
    # Pixels near another object's pixels may differ (outlines and brushes look at neighbours).
    excused_total = differ_total = 0
    for index, single in enumerate(alone):
        mine = (blocks == index + 1).all(axis=-1)
        assert mine.sum() > 100, f"object {index} covers too few pixels to test"
        others = ((blocks > 0) & (blocks != index + 1)).any(axis=-1)
        near = ndimage.binary_dilation(others, iterations=4) & mine
        differ = np.any(picture != single, axis=-1) & mine
        assert not (differ & ~near).any(), f"object {index}: pixels away from the others differ"
        excused_total += near.sum()
        differ_total += differ.sum()
        # Each object's own style shows: ink and pencil are not the hatch preset (the hatched
        # teapot differs only along the others, where object borders are drawn).
        changed = np.any(picture != all_hatch, axis=-1) & mine
        assert changed.mean() / mine.mean() > 0.2 if index else not (changed & ~near).any(), index
    # A 4-pixel band along the objects' mutual borders at this small size; few of them differ.
    print(f"near another object: {excused_total / covered.sum():.1%}, differing: {differ_total / covered.sum():.1%}")
    assert excused_total / covered.sum() < 0.15 and differ_total / covered.sum() < 0.05
    assert (picture[~covered] == 255).all()  # the hatch paper is white everywhere off the objects


@pytest.mark.parametrize("supersample", [1, 2, 4])
def test_a_one_object_scene_renders_as_the_single_mesh_api(gpu, meshes, supersample):
    """Supersampled too: one resolve pass for the frame, every pass at the output pixel's
    level of detail and the render size's line widths, as for the single mesh."""
    teapot, _ = meshes
    with Renderer(SIZE, context=gpu, style="ink", supersample=supersample) as renderer:
        renderer.set_mesh(teapot)
        single = renderer.render()
    with Renderer(SIZE, context=gpu, supersample=supersample) as renderer:
        renderer.set_scene(Scene.single(teapot, style="ink"))
        scene = renderer.render()
        assert "object_id" not in renderer.gbuffer.images  # one group: no object ids
        assert [p.name for p in renderer.passes].count("resolve") == (supersample > 1)
    np.testing.assert_array_equal(scene, single)


def test_plans_for_several_scenes(meshes):
    teapot, ball = meshes
    width, height = SIZE
    one = plan_scene(Scene.single(teapot, style="pencil"), SIZE)
    assert one.channels == plan_frame(vkhatch.as_style("pencil")).channels
    assert not one.grouped and [n for n, _ in one.passes] == list(plan_frame(vkhatch.as_style("pencil")).passes)

    three = plan_scene(three_styles(meshes), SIZE)
    assert three.channels == ("normal", "uv", "uv_deriv", "depth", "object_id")
    assert [g.style.scheme for g in three.groups] == ["threshold", "lookup", "lookup"]
    assert three.passes == (
        ("paper", 0), ("hatching", 0), ("outline", 0), ("lookup_hatching", 1), ("outline", 1),
        ("lookup_hatching", 2),
    )  # fmt: skip
    rows = {(r.kind, r.name): r for r in explain_scene(three)}
    assert rows[("channel", "object_id")].bytes == width * height * 4
    assert rows[("channel", "normal")].bytes == width * height * 4
    assert rows[("variant", "lookup_textures")].detail == "on"
    assert rows[("variant", "highlights")].detail == "off"
    assert ("left out", "base_color") in rows and ("left out", "brush") in rows
    assert ("pass", "outline:2") not in rows  # pencil draws no outline

    # One group of several objects: object ids only where outlines draw the borders between them.
    pair = (SceneObject(ball, moved(-1.5), name="l"), SceneObject(ball, moved(1.5), name="r"))
    lined = plan_scene(Scene(tuple(SceneObject(o.mesh, o.transform, "ink", name=o.name) for o in pair)), SIZE)
    plain = plan_scene(Scene(tuple(SceneObject(o.mesh, o.transform, "pencil", name=o.name) for o in pair)), SIZE)
    assert not lined.grouped and "object_id" in lined.channels and lined.variants["object_borders"]
    assert "object_id" not in plain.channels and not plain.variants["object_borders"]

    # A base-colour style adds the channel; a shiny material turns highlights on; an object
    # behind the camera is left out with its reason, and so is the effect only it used.
    far = np.eye(4)
    far[2, 3] = 1e4
    camera = vkhatch.Camera(eye=(0, 0, 12), target=(0, 0, 0))
    mixed = Scene(
        (
            SceneObject(ball, np.eye(4), vkhatch.HatchingStyle(surface="base"), Material(specular=0.5), name="shiny"),
            SceneObject(ball, moved(3.0), "hatch", name="plain"),
            SceneObject(ball, far, "brush", name="behind"),
        ),
        camera=camera,
    )
    plan = plan_scene(mixed, SIZE)
    assert plan.empty_reason is None
    assert "base_color" in plan.channels and plan.variants["highlights"]
    assert plan.left_out == (("behind", "entirely outside the camera's view"),)
    assert plan.drawn == (0, 1) and len(plan.groups) == 2
    rows = {(r.kind, r.name): r.detail for r in explain_scene(plan)}
    assert rows[("left out", "object behind")] == "entirely outside the camera's view"
    assert "brush" not in {n for n, _ in plan.passes} and ("left out", "brush") in rows


def test_an_effect_used_by_one_small_object_costs_only_its_tiles(gpu, meshes):
    teapot, ball = meshes
    size = (157, 93)  # off the tile grid
    scene = Scene(
        (
            SceneObject(teapot, np.eye(4), "hatch", name="big"),
            SceneObject(ball, moved(4.0, 0.3, 1.0), "pencil", name="small"),
        )
    )
    with Renderer(size, context=gpu) as renderer:
        renderer.set_scene(scene)
        renderer.render()
        gbuffer = renderer.gbuffer_arrays()
        groups = classify_group_tiles(gbuffer["normal"], gbuffer["object_id"], {1: 0, 2: 1})
        covered = renderer.tiles.count("covered")
        assert renderer.tiles.tiles("covered", 1) == groups[1]
        assert renderer.tiles.tiles("covered", 0) == groups[0]
        # A twin that ignored the object ids (every covered tile for every group) is caught.
        assert renderer.tiles.tiles("covered", 1) != classify_tiles(gbuffer["normal"])[0]
        dispatched = renderer.dispatched
    assert dispatched["lookup_hatching:1"] == len(groups[1]) > 0
    assert dispatched["hatching:0"] == len(groups[0])
    assert dispatched["lookup_hatching:1"] < 0.1 * covered
    print(f"pencil over {dispatched['lookup_hatching:1']} of {covered} covered tiles")


def test_incremental_frames(gpu, meshes):
    teapot, ball = meshes
    scene = Scene(
        (
            SceneObject(teapot, moved(-1.5), "hatch", name="a"),
            SceneObject(ball, moved(1.5), "ink", name="b"),
        )
    )
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene)
        first = renderer.render()
        assert renderer.stats["raster_passes"] == 1
        # Restyling one object: compute passes only; the groups are the same, no classification.
        renderer.set_object_style("b", "charcoal")
        restyled = renderer.render()
        assert renderer.stats["raster_passes"] == 1 and "classify" not in renderer.timings_ms
        assert (restyled != first).any()
        # A style that regroups the objects (both hatch): classification again, no raster.
        renderer.set_object_style("b", "hatch")
        renderer.render()
        assert renderer.stats["raster_passes"] == 1 and "classify" in renderer.timings_ms
        renderer.set_object_style("b", "ink")
        renderer.render()
        # Relighting: compute passes only.
        renderer.set_lights([(-1.0, 1.0, 0.5)])
        renderer.render()
        assert renderer.stats["raster_passes"] == 1
        # A new colour: nothing to rasterize while no style draws on the base colour.
        renderer.set_scene(
            Scene(
                tuple(
                    SceneObject(o.mesh, o.transform, o.style, Material(color=(0.9, 0.2, 0.1)), name=o.name)
                    for o in renderer.scene.objects
                )
            )  # fmt: skip
        )
        renderer.render()
        assert renderer.stats["raster_passes"] == 1
        # Moving an object, or the camera: rasterized again.
        renderer.set_object_transform("b", moved(1.8))
        renderer.render()
        assert renderer.stats["raster_passes"] == 2
        renderer.set_camera(vkhatch.Camera(eye=(0.0, 2.0, 14.0), target=(0.0, 0.0, 0.0)))
        renderer.render()
        assert renderer.stats["raster_passes"] == 3
        # An object with a style the scene has not seen: only that style's passes are made.
        made = renderer.stats["passes_made"]
        renderer.add_object(SceneObject(ball, moved(0.0, 0.5, 2.0), "pencil", name="c"))
        renderer.render()
        assert renderer.stats["passes_made"] == made + len(plan_frame(vkhatch.as_style("pencil")).passes) - 1
        assert renderer.stats["raster_passes"] == 4


def test_highlight_code_only_where_a_material_has_specular(gpu, meshes):
    teapot, ball = meshes
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_mesh(ball)
        default = renderer.style
        dull = renderer.render()
        assert not renderer.stroke_pass.specular  # the default material: no specular code
        renderer.set_material(Material(specular=0.9, shininess=8))
        toned = vkhatch.HatchingStyle(paper=(0.5, 0.5, 0.5), light_strokes=True, dark_strokes=False)
        shiny = renderer.render(style=toned)
        assert renderer.stroke_pass.specular and (shiny > 130).any()  # light strokes on the grey paper
        renderer.set_material(Material())
        renderer.set_style(default)
        np.testing.assert_array_equal(renderer.render(), dull)
        assert not renderer.stroke_pass.specular
        # In a scene each group's passes get their own material's variant.
        renderer.set_scene(
            Scene(
                (
                    SceneObject(teapot, moved(-1.5), "hatch", Material(specular=0.7), name="shiny"),
                    SceneObject(ball, moved(1.5), "hatch", name="dull"),
                )
            )
        )
        renderer.render()
        lit = {p.label: p.specular for p in renderer.passes if p.name != "paper"}
    assert lit == {"hatching:0": True, "outline:0": True, "hatching:1": False, "outline:1": False}


def test_instances_share_one_mesh(gpu, meshes):
    _, ball = meshes
    scene = Scene(tuple(SceneObject(ball, moved(2.5 * i - 2.5), "hatch", name=f"ball{i}") for i in range(3)))
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene)
        renderer.render()
        assert len(renderer.raster.meshes) == 1 and renderer.raster.stats["mesh_uploads"] == 1
        assert len(renderer.raster.slots) == 3
        covered = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
    labels, count = ndimage.label(covered)
    assert count == 3  # three separate balls


def test_bad_scenes_are_refused_in_one_line(gpu, meshes):
    _, ball = meshes
    flat = np.diag([1.0, 0.0, 1.0, 1.0])
    with pytest.raises(InputError, match="singular") as error:
        SceneObject(ball, flat, name="flat")
    assert "\n" not in str(error.value) and "'flat'" in str(error.value)
    with pytest.raises(InputError, match="Scene"):
        Scene(())
    with Renderer(SIZE, context=gpu) as renderer:
        with pytest.raises(InputError, match="vkhatch.Scene"):
            renderer.set_scene("scene.toml")
        with pytest.raises(InputError, match="no object named"):
            renderer.set_scene(Scene.single(ball))
            renderer.set_object_style("nobody", "ink")


@pytest.mark.parametrize("supersample", [1, 2])
def test_a_scene_with_no_object_in_view_draws_the_bare_paper(gpu, meshes, supersample):
    """Supersampled too: the page alone is resolved (a frame with no group once crashed)."""
    _, ball = meshes
    behind = np.eye(4)
    behind[2, 3] = 50.0
    camera = vkhatch.Camera(eye=(0.0, 0.0, 10.0), target=(0.0, 0.0, 0.0))
    with Renderer(SIZE, context=gpu, supersample=supersample) as renderer:
        renderer.set_scene(Scene((SceneObject(ball, np.eye(4), "hatch", name="ball"),), camera=camera))
        assert (renderer.render() < 255).any()
        renderer.set_scene(Scene((SceneObject(ball, behind, "hatch", name="ball"),), camera=camera))
        assert renderer.scene_plan.drawn == () and renderer.scene_plan.left_out[0][0] == "ball"
        assert renderer.scene_plan.empty_reason == "the scene's only object is outside the camera's view"
        picture = renderer.render()
        assert (picture == 255).all() and renderer.tiles.count("covered") == 0
        assert picture.shape == (SIZE[1], SIZE[0], 3)
        assert [p.name for p in renderer.passes] == ["paper", *(["resolve"] if supersample > 1 else [])]


def test_each_brush_group_paints_from_its_own_mesh_texture(gpu):
    from PIL import Image

    from vkhatch.data.painted import uv_sphere

    def painted(rgb) -> vkhatch.model.mesh.MeshData:
        sphere = uv_sphere(32, 16)
        image = Image.fromarray(np.broadcast_to(np.array(rgb, np.uint8), (16, 16, 3)).copy())
        sphere.visual = trimesh.visual.TextureVisuals(uv=sphere.visual.uv, image=image)
        return load_mesh(sphere)

    red, blue = painted((220, 30, 30)), painted((30, 30, 220))
    scene = Scene(
        (
            SceneObject(red, moved(-1.2), "mosaic", name="red"),
            SceneObject(blue, moved(1.2), "mosaic", name="blue"),
        )
    )
    assert len(plan_scene(scene, SIZE).groups) == 2  # one style, two textures: two groups
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene)
        picture = renderer.render().astype(int)
        ids = np.rint(renderer.gbuffer_arrays()["object_id"][..., 0]).astype(int)
    redness = picture[..., 0] - picture[..., 2]
    assert np.median(redness[ids == 1]) > 60 and np.median(redness[ids == 2]) < -60


def test_far_objects_render_as_near_ones(gpu, meshes):
    """Transforms compose with the view in float64: a scene moved to x = 1e9 (camera too)
    draws the same picture as at the origin."""
    _, ball = meshes
    shift = 1e9

    def scene(offset: float) -> Scene:
        objects = (
            SceneObject(ball, moved(offset - 1.2), "hatch", name="left"),
            SceneObject(ball, moved(offset + 1.2), "ink", name="right"),
        )
        return Scene(objects, camera=vkhatch.Camera(eye=(offset, 1.0, 8.0), target=(offset, 0.0, 0.0)))

    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene(0.0))
        near = renderer.render()
        renderer.set_scene(scene(shift))
        far = renderer.render()
    assert (near < 255).any()
    assert np.mean(np.any(near != far, axis=-1)) < 0.002


def test_the_single_mesh_api_after_a_scene(gpu, meshes):
    teapot, ball = meshes
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_mesh(teapot)
        before = renderer.render()
        renderer.set_scene(three_styles(meshes))
        renderer.render()
        renderer.set_mesh(teapot)
        assert renderer.scene is None
        np.testing.assert_array_equal(renderer.render(), before)


def test_too_many_groups_are_refused(meshes):
    _, ball = meshes
    objects = tuple(SceneObject(ball, moved(3.0 * i), vkhatch.HatchingStyle(seed=i), name=f"b{i}") for i in range(33))
    with pytest.raises(InputError, match="at most 32 distinct styles"):
        plan_scene(
            Scene(objects, camera=vkhatch.Camera(eye=(48.0, 0.0, 200.0), target=(48.0, 0.0, 0.0), far=1000.0)), SIZE
        )


@pytest.mark.parametrize("seeds", [(1, 2), (1, 1)], ids=["two groups", "one group"])
def test_outlines_part_objects_that_touch_without_a_depth_jump(gpu, seeds):
    """Two slabs facing the camera, the front one 1 % nearer (under the 5 % silhouette jump),
    in two groups or in one: the border is a line on the nearer slab's side, as the twin draws it."""
    from reference_bounds import check_exact

    from vkhatch.reference.outline import outline

    slab = load_mesh(trimesh.creation.box(extents=(2.0, 2.0, 0.02)))
    back = np.eye(4)
    back[:3, 3] = (1.0, 0.6, -0.1)
    camera = vkhatch.Camera(eye=(0.0, 0.0, 10.0), target=(0.0, 0.0, 0.0))
    pictures = []
    for outlined in (False, True):
        styles = [
            vkhatch.HatchingStyle(seed=seed, dark_strokes=False, outline=outlined, outline_width=30.0) for seed in seeds
        ]
        scene = Scene(
            (SceneObject(slab, np.eye(4), styles[0], name="front"), SceneObject(slab, back, styles[1], name="back")),
            camera=camera,
        )
        with Renderer(SIZE, context=gpu) as renderer:
            renderer.set_scene(scene)
            pictures.append(renderer.render())
            gbuffer = renderer.gbuffer_arrays()
            lighting = renderer.lighting
    before, after = pictures
    ids = np.rint(gbuffer["object_id"][..., 0]).astype(int)
    reference, margin = outline(gbuffer, before / 255.0, styles[0], lighting, return_margin=True, object_borders=True)
    check_exact("scene/outline/object borders", after, reference, margin)
    # The line lies on the front slab along the back one: dark there, none on the back slab's side.
    border_front = ndimage.binary_dilation(ids == 2, iterations=1) & (ids == 1)
    border_back = ndimage.binary_dilation(ids == 1, iterations=1) & (ids == 2)
    assert border_front.sum() > 20
    assert after[border_front].mean() < 128 and after[border_back].mean() > 200
    # The plain outline twin (no object borders) is caught.
    plain, plain_margin = outline(gbuffer, before / 255.0, styles[0], lighting, return_margin=True)
    with pytest.raises(AssertionError, match="differ"):
        check_exact("scene/outline without object borders", after, plain, plain_margin)


def test_scene_frames_create_no_vulkan_object_and_refusals_change_nothing(gpu, meshes):
    scene = three_styles(meshes)
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene)
        first = renderer.render()
        created = dict(gpu.created)
        renderer.render(light=(-1.0, 0.5, 1.0))
        renderer.set_object_transform("ball", scene.objects[1].transform)  # the same place: no change
        renderer.render()
        assert renderer.stats["raster_passes"] == 1
        renderer.set_object_transform("ball", moved(1.0, 1.3))  # moved: rasterized, nothing made
        renderer.render()
        renderer.set_object_transform("ball", scene.objects[1].transform)
        renderer.render(light=vkhatch.Light())
        assert dict(gpu.created) == created and renderer.stats["raster_passes"] == 3
        nine = tuple(vkhatch.Light(direction=(1.0, 1.0, float(i))) for i in range(9))
        with pytest.raises(InputError, match="at most 8 lights"):
            renderer.set_scene(Scene(scene.objects, lights=nine))
        with pytest.raises(InputError, match="missing"):
            renderer.set_object_style("ball", vkhatch.HatchingStyle(scheme="lookup", strokes=("missing.png",)))
        assert renderer.scene.objects[1].style == scene.objects[1].style
        np.testing.assert_array_equal(renderer.render(), first)


def test_lighting_as_a_pass_of_its_own_draws_the_same_scene(gpu, meshes):
    scene = three_styles(meshes)
    pictures = []
    for fuse in (True, False):
        with Renderer(SIZE, context=gpu, fuse_lighting=fuse) as renderer:
            renderer.set_scene(scene)
            pictures.append(renderer.render())
            labels = [p.label for p in renderer.passes]
    assert "lighting:0" in labels and "lighting:2" in labels  # one per group
    np.testing.assert_array_equal(pictures[0], pictures[1])


def test_restyling_a_scene_without_a_camera_fits_its_camera_once(gpu, meshes, monkeypatch):
    """The camera that frames every vertex is fitted once per geometry: restyling reuses it,
    moving an object fits it again (and frames the object where it went)."""
    import vkhatch.plan.scene as scene_plan_module

    fitted = []  # every fit over the vertices, the renderer's and plan_scene's alike
    real = scene_plan_module.fit_camera
    monkeypatch.setattr(scene_plan_module, "fit_camera", lambda *a: fitted.append(1) or real(*a))
    scene = three_styles(meshes)
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_scene(scene)
        first = renderer.render()
        renderer.set_object_style("ball", "pencil")
        renderer.set_object_style("ball", "ink")
        assert len(fitted) == 1
        np.testing.assert_array_equal(renderer.render(), first)  # the same camera, the same picture
        renderer.set_object_transform("ball", moved(8.0))
        assert len(fitted) == 2
        assert renderer.scene_plan.camera == plan_scene(renderer.scene, SIZE).camera


@pytest.mark.parametrize(
    "offset",
    [
        (-0.4489235373761842, 1.1666248223613622, 0.42054635711005783),
        (-0.3954233553418174, -0.5959045494616526, 1.8965377179459524),
    ],
)
def test_a_zero_area_mesh_draws_nothing(gpu, meshes, offset):
    """Collinear corners, rounded to float32 and projected, made a sliver that covered a pixel
    with normal 0 (NaN once normalized), which the outline drew black. A zero-area face covers nothing."""
    teapot = meshes[0]
    line = load_mesh(trimesh.Trimesh([[0, 0, 0], [1, 0.5, 0.25], [2, 1, 0.5]], [[0, 1, 2]], process=False))
    placed = np.eye(4)
    placed[:3, 3] = offset  # where the sliver crossed a pixel centre
    camera = vkhatch.Camera(eye=(3.0, 2.0, 5.0), target=(0.0, 0.5, 0.0))
    alone = Scene((SceneObject(teapot, style="ink", name="teapot"),), camera=camera)
    both = Scene(alone.objects + (SceneObject(line, placed, "ink", name="line"),), camera=camera)
    with Renderer((96, 72), context=gpu) as renderer:
        renderer.set_scene(alone)
        expected = renderer.render()
        renderer.set_scene(both)
        picture = renderer.render()
        gbuffer = renderer.gbuffer_arrays()
    assert not any(np.isnan(v).any() for v in gbuffer.values() if v.dtype.kind == "f")
    assert np.array_equal(picture, expected)
