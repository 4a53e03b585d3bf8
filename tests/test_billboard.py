"""Billboards: hand drawings lit in a scene. The primitive-normals pass against
its float64 twin and against closed forms; shape = "auto"; the drawing's coverage; bad input;
and the lit drawing through a G-buffer of a camera-facing billboard."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import trimesh
from cli_harness import run_in_process
from reference_bounds import check_normal_map, normal_angles_deg

from vkhatch import Camera, InputError, Light, Renderer
from vkhatch.data.vase import PAPER, PRIMITIVES, vase_drawing
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.scene_file import load_scene
from vkhatch.model.billboard import Billboard, Primitive
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.billboard_normals import render_normal_map
from vkhatch.reference.billboard import facing_gbuffer, primitive_normals, texel_centres, unstable_texels
from vkhatch.rendering.billboards import normal_map
from vkhatch.textures.inflate import inflate_normals

MIXED = (
    Primitive("sphere", (0.0, 0.2, 0.0), 0.2),
    Primitive("ellipsoid", (0.2, -0.1, 0.05), (0.1, 0.2, 0.08), (10, 20, 30)),
    Primitive("capsule", (-0.25, 0.0, 0.0), (0.06, 0.15), (30, 40, 50)),
    Primitive("cylinder", (0.0, -0.3, 0.0), (0.1, 0.1), (60, 10, 20)),
    Primitive("box", (0.3, 0.3, 0.0), (0.08, 0.05, 0.1), (20, 30, 40)),
    Primitive("cone", (-0.3, -0.3, 0.0), (0.1, 0.2), (-30, 10, 50)),
    Primitive("box", (0.05, 0.05, -0.05), (0.12, 0.12, 0.12), (0, 0, 45)),  # overlaps the sphere: nearest wins
)
SHAPES = {"mixed": (MIXED, 160, 120), "vase": (PRIMITIVES, 96, 128), "one sphere": ((Primitive("sphere"),), 64, 64)}


def disc(size: int, radius: float) -> np.ndarray:
    x, y = texel_centres(size, size)
    return x * x + y * y <= radius * radius


# -- the pass and its twin ------------------------------------------------------------------


@pytest.mark.parametrize("name", SHAPES)
def test_the_normals_pass_matches_its_twin(gpu, name):
    primitives, width, height = SHAPES[name]
    normal_map = render_normal_map(gpu, primitives, width, height)
    twin = primitive_normals(primitives, width, height)
    assert (twin.hit >= 0).mean() > 0.1
    check_normal_map(name, normal_map, twin.normals, unstable_texels(primitives, width, height, 0.1))


def test_every_kind_is_seen_in_the_mixed_shape():
    hit = primitive_normals(MIXED, 160, 120).hit
    assert set(np.unique(hit)) == set(range(-1, len(MIXED)))


def test_the_twin_gives_closed_forms():
    """A sphere's normal is (x, y, z) / r and its depth z; an axis-aligned box shows its
    front face; a cylinder along y its side (no y component); nothing hit: (0, 0, 1), 0."""
    x, y = texel_centres(64, 64)
    r = 0.4
    sphere = primitive_normals((Primitive("sphere", (0, 0, 0), r),), 64, 64).normals
    inside = x * x + y * y < r * r
    z = np.sqrt(np.maximum(r * r - x * x - y * y, 0.0))
    np.testing.assert_allclose(sphere[inside, :3], np.stack([x, y, z], -1)[inside] / r, atol=1e-9)
    np.testing.assert_allclose(sphere[inside, 3], z[inside], atol=1e-9)
    np.testing.assert_array_equal(sphere[~inside], np.tile([0.0, 0.0, 1.0, 0.0], (np.count_nonzero(~inside), 1)))
    box = primitive_normals((Primitive("box", (0, 0, 0.1), (0.2, 0.3, 0.05)),), 64, 64).normals
    front = (np.abs(x) < 0.2) & (np.abs(y) < 0.3)
    np.testing.assert_allclose(box[front], np.tile([0.0, 0.0, 1.0, 0.15], (np.count_nonzero(front), 1)))
    cylinder = primitive_normals((Primitive("cylinder", (0, 0, 0), (0.3, 0.2)),), 64, 64).normals
    side = (np.abs(x) < 0.3) & (np.abs(y) < 0.2)
    np.testing.assert_allclose(cylinder[side, 1], 0.0, atol=1e-12)
    np.testing.assert_allclose(cylinder[side, 0], x[side] / 0.3, atol=1e-9)


def test_the_nearest_primitive_wins():
    big = Primitive("sphere", (0, 0, 0), 0.4)
    front = primitive_normals((big, Primitive("sphere", (0, 0, 0.5), 0.1)), 64, 64).hit
    behind = primitive_normals((big, Primitive("sphere", (0, 0, -0.5), 0.1)), 64, 64).hit
    centre = disc(64, 0.09)
    assert (front[centre] == 1).all() and (behind[centre] == 0).all()


def test_a_rotated_capsule_lies_along_its_rotated_axis():
    """A capsule rotated 90 degrees about z lies along x: wide, not tall."""
    hit = primitive_normals((Primitive("capsule", (0, 0, 0), (0.05, 0.3), (0, 0, 90)),), 96, 96).hit >= 0
    rows, cols = np.nonzero(hit)
    assert np.ptp(cols) > 3 * np.ptp(rows)


# -- shape = "auto" -------------------------------------------------------------------------


def test_auto_normals_of_a_disc_are_a_hemisphere_and_perpendicular_at_the_edge():
    """Inflating a disc gives the sphere's normals (within 5 degrees inside 0.9 of its
    radius, 2 degrees median) and, at the outermost texels, normals nearly in the plane and
    pointing away from the centre (perpendicular to the silhouette)."""
    size, r = 96, 0.4
    covered = disc(size, r)
    auto = inflate_normals(covered)
    sphere = primitive_normals((Primitive("sphere", (0, 0, 0), r),), size, size).normals
    x, y = texel_centres(size, size)
    rho = np.hypot(x, y)
    angles = normal_angles_deg(auto, sphere)
    inner = covered & (rho < 0.9 * r)
    assert angles[inner].max() < 5.0 and np.median(angles[inner]) < 2.0, (angles[inner].max(), np.median(angles[inner]))
    from scipy import ndimage

    rim = covered & ~ndimage.binary_erosion(covered)
    assert auto[rim, 2].max() < 0.5
    radial = np.stack([x, y], -1)[rim] / rho[rim, None]
    outward = np.sum(auto[rim, :2] * radial, axis=-1) / np.linalg.norm(auto[rim, :2], axis=-1)
    assert outward.min() > np.cos(np.radians(15))
    assert (auto[~covered] == (0, 0, 1, 0)).all()


# -- billboards: coverage, shape and bad input ------------------------------------------------


def test_an_ink_drawing_covers_the_inside_of_its_outline():
    b = Billboard(vase_drawing(128), paper=PAPER, shape=PRIMITIVES)
    assert b.pixels == (96, 128)
    assert b.coverage[64, 48] and not b.coverage[2, 2] and not b.coverage[64, 2]
    assert 0.3 < b.coverage.mean() < 0.6
    rgba = Billboard(np.dstack([np.zeros((8, 4, 3)), np.eye(8, 4)]), shape="auto")
    assert rgba.coverage.sum() == 4  # an RGBA image: its alpha


def test_a_billboard_s_normal_map_follows_its_shape(gpu):
    image = np.ones((32, 32, 4))
    sphere = Billboard(image, shape=(Primitive("sphere", (0, 0, 0), 0.5),))
    np.testing.assert_allclose(normal_map(sphere, gpu), normal_map(sphere), atol=2e-3)
    given = np.zeros((32, 32, 3))
    given[..., 0], given[..., 2] = 1.0, 0.5  # n = (1, -1, 0) normalized
    np.testing.assert_allclose(normal_map(Billboard(image, shape=given))[0, 0], (2**-0.5, -(2**-0.5), 0, 0), atol=1e-6)


def one_line(excinfo) -> str:
    message = str(excinfo.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(
    "kwargs, expected",
    [
        (dict(image="/nonexistent/drawing.png"), "drawing.png: no such file"),
        (dict(image=None), "image is missing"),
        (dict(height=0.0), "height must be positive"),
        (dict(height=-2.0), "height must be positive"),
        (dict(height=float("nan")), "height must be a finite number"),
        (dict(shape=(Primitive.__new__(Primitive),)), None),  # replaced below
        (dict(shape=({"kind": "sphere", "size": -0.1},)), "sphere radius must be positive"),
        (dict(shape=({"kind": "capsule", "size": (0.1, 0.0)},)), "capsule half length must be positive"),
        (dict(shape=({"kind": "blob"},)), "primitive kind must be one of"),
        (dict(shape=()), "at least one primitive"),
        (dict(shape=np.zeros((16, 8, 3))), "normal map is 8x16 pixels, the drawing 32x32"),
        (dict(facing="sideways"), "facing must be one of camera, vertical, fixed"),
        (dict(image=np.ones((8, 8, 4)) * (1, 1, 1, 0)), "covers nothing"),
        (dict(paper=(2, 0, 0)), "paper colour must be three numbers in [0, 1]"),
    ],
)
def test_bad_billboards_get_one_line(kwargs, expected):
    if expected is None:
        with pytest.raises(InputError) as excinfo:
            Primitive("sphere", size=-1.0)
        assert one_line(excinfo) == "sphere radius must be positive, got -1"
        return
    arguments = dict(image=np.ones((32, 32, 4)), shape="auto") | kwargs
    with pytest.raises(InputError) as excinfo:
        Billboard(**arguments)
    assert expected in one_line(excinfo)


def test_a_missing_normal_map_file_is_named(tmp_path):
    with pytest.raises(InputError) as excinfo:
        Billboard(np.ones((8, 8, 4)), shape=tmp_path / "normals.png")
    assert one_line(excinfo).endswith("normals.png: no such file")


# -- lit: the normal map through a camera-facing billboard's G-buffer --------------------------


def lit(gbuffer: dict, light, style: HatchingStyle) -> np.ndarray:
    height, width = gbuffer["depth"].shape[:2]
    with Renderer((width, height), style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        return renderer.render(light=light).astype(np.float64).mean(axis=-1)


def test_a_light_moved_from_left_to_right_moves_the_hatched_side():
    """A disc drawing shaped as one sphere, lit from the left, is darker (more strokes) on
    its right half, and lit from the right on its left half."""
    drawing = np.ones((64, 64, 4))
    drawing[..., 3] = disc(64, 0.45)
    b = Billboard(drawing, shape=(Primitive("sphere", (0, 0, 0), 0.45),))
    gbuffer = facing_gbuffer(b.drawing, normal_map(b), (96, 96))
    covered = gbuffer["normal"][..., 3] > 0.5
    left = covered & (np.arange(96)[None, :] < 48)
    right = covered & (np.arange(96)[None, :] >= 48)
    style = HatchingStyle(ambient=0.05)
    from_left = lit(gbuffer, (-1.0, 0.0, 0.6), style)
    from_right = lit(gbuffer, (1.0, 0.0, 0.6), style)
    assert from_left[right].mean() < from_left[left].mean() - 40
    assert from_right[left].mean() < from_right[right].mean() - 40


def test_the_drawing_s_lines_stay_under_the_hatching():
    """With surface = "base" the drawing is the surface: its ink stays dark wherever it is,
    lit or not, and hatching darkens the paper between its lines on the shadow side only."""
    b = Billboard(vase_drawing(96), paper=PAPER, shape=PRIMITIVES)
    gbuffer = facing_gbuffer(b.drawing, normal_map(b), (96, 96))
    ink = (gbuffer["base_color"][..., :3].mean(axis=-1) < 100) & (gbuffer["normal"][..., 3] > 0.5)
    picture = lit(gbuffer, (-1.0, 0.3, 0.8), HatchingStyle(surface="base", ambient=0.1))
    assert ink.sum() > 50 and picture[ink].mean() < 100
    paper = (gbuffer["base_color"][..., :3].mean(axis=-1) > 200) & (gbuffer["normal"][..., 3] > 0.5)
    columns = np.arange(96)[None, :]
    assert picture[paper & (columns > 56)].mean() < picture[paper & (columns < 40)].mean() - 30


# -- billboards in scenes -----------------------------------------------------------------------

RADIUS = 1.0
FAR_CAMERA = Camera(eye=(0.0, 0.0, 40.0), target=(0.0, 0.0, 0.0), fov_y_deg=4.0)


def disc_billboard(**kwargs) -> Billboard:
    """A disc drawing (radius: half the drawing's height) shaped as one sphere of that radius,
    standing where a sphere mesh of RADIUS at the origin would be; UV density as the mesh's
    box projection gives it (BOX_PROJECTION_REPEATS UV units over the sphere's diameter)."""
    drawing = np.ones((128, 128, 4))
    drawing[..., 3] = disc(128, 0.5)
    settings = dict(height=2 * RADIUS, shape=(Primitive("sphere", (0, 0, 0), 0.5),), uv_density=1.0 / RADIUS) | kwargs
    return Billboard(drawing, **settings)


def sphere_object() -> SceneObject:
    return SceneObject(mesh=load_mesh(trimesh.creation.icosphere(5, radius=RADIUS)), name="sphere")


def scene_frame(renderer: Renderer, obj: SceneObject, light, camera: Camera = FAR_CAMERA, *others):
    renderer.set_scene(Scene(objects=(obj, *others), lights=(Light(light),), camera=camera))
    return renderer.render().astype(np.float64).mean(axis=-1), renderer.gbuffer_arrays()


def unit(normals: np.ndarray) -> np.ndarray:
    n = normals[..., :3].astype(np.float64)
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)


#: Stroke-texture seeds the sphere tone comparison averages over.
TONE_SEEDS = (0, 1, 2, 3)


def test_a_sphere_billboard_has_the_sphere_mesh_s_normals_and_tone(gpu):
    """The strongest test: over the disc, the billboard's G-buffer normals are within 2
    degrees of the rasterized sphere's inside 0.95 of its radius (the camera is 40 radii away:
    perspective alone turns the mesh's normals by up to asin(1/40) = 1.4 degrees against the
    billboard's orthographic ones), and its hatched tone matches: the mean grey of the inner
    disc, and of each half, within 5 levels, and 16x16-pixel tone within 6 levels on average
    (the box-projected mesh has UV seams near its rim, the billboard none). The tone is
    averaged over TONE_SEEDS stroke textures, the same for mesh and billboard: the two map
    different parts of the tile onto the disc (about one tile at 11 texels per pixel), so
    with one layout the half-disc difference is that layout's luck (1.6 to 5.6 levels over
    seeds 0-4, the seed-0 layout changing with the stroke generator)."""
    mesh_pictures, board_pictures = [], []
    with Renderer((128, 128), context=gpu) as renderer:
        for seed in TONE_SEEDS:
            style = HatchingStyle(seed=seed)
            mesh = dataclasses.replace(sphere_object(), style=style)
            mesh_picture, mesh_g = scene_frame(renderer, mesh, (-1.0, 0.3, 1.0))
            board = SceneObject.from_billboard(disc_billboard(), style=style)
            board_picture, board_g = scene_frame(renderer, board, (-1.0, 0.3, 1.0))
            mesh_pictures.append(mesh_picture)
            board_pictures.append(board_picture)
    mesh_picture, board_picture = np.mean(mesh_pictures, axis=0), np.mean(board_pictures, axis=0)
    on_mesh, on_board = mesh_g["normal"][..., 3] > 0.5, board_g["normal"][..., 3] > 0.5
    assert abs(int(on_mesh.sum()) - int(on_board.sum())) < 0.01 * on_mesh.sum()
    rows, cols = np.mgrid[0:128, 0:128]
    rho = np.hypot(cols - 63.5, rows - 63.5) / np.sqrt(on_mesh.sum() / np.pi)
    angles = np.degrees(np.arccos(np.clip(np.sum(unit(mesh_g["normal"]) * unit(board_g["normal"]), -1), -1, 1)))
    inner = on_mesh & on_board & (rho < 0.95)
    print(f"normals: max {angles[inner].max():.2f} deg, median {np.median(angles[inner]):.2f} deg")
    assert angles[inner].max() < 2.0
    tone = on_mesh & on_board & (rho < 0.8)
    for part in (tone, tone & (cols < 64), tone & (cols >= 64)):
        assert abs(mesh_picture[part].mean() - board_picture[part].mean()) < 5.0
    from scipy import ndimage

    blocks = np.abs(ndimage.uniform_filter(mesh_picture, 16) - ndimage.uniform_filter(board_picture, 16))
    assert blocks[tone].mean() < 6.0, blocks[tone].mean()


def test_relighting_a_billboard_moves_its_hatched_side_and_runs_no_raster_pass(gpu):
    board = SceneObject.from_billboard(disc_billboard())
    cols = np.arange(128)[None, :]
    with Renderer((128, 128), context=gpu) as renderer:
        renderer.set_scene(Scene(objects=(board,), lights=(Light((-1.0, 0.0, 0.6)),), camera=FAR_CAMERA))
        from_left = renderer.render().astype(np.float64).mean(axis=-1)
        covered = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
        from_right = renderer.render(light=(1.0, 0.0, 0.6)).astype(np.float64).mean(axis=-1)
        assert renderer.stats["raster_passes"] == 1
    left, right = covered & (cols < 64), covered & (cols >= 64)
    assert from_left[right].mean() < from_left[left].mean() - 40
    assert from_right[left].mean() < from_right[right].mean() - 40


def orbit_camera(azimuth_deg: float, elevation_deg: float = 25.0) -> Camera:
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    eye = 12.0 * np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
    return Camera(eye=tuple(eye), target=(0.0, 0.0, 0.0), fov_y_deg=20.0)


@pytest.mark.parametrize("facing", ["camera", "vertical", "fixed"])
def test_facing_modes_keep_the_billboard_facing_the_camera_as_it_moves(gpu, facing):
    """A flat billboard (one thin box) seen from three azimuths: "camera" keeps its normal
    on the view axis, "vertical" keeps it horizontal and toward the eye (and the billboard
    upright), both keep its area on screen; "fixed" turns edge-on and shrinks."""
    board = Billboard(np.ones((64, 64, 4)), height=2.0, facing=facing, shape=(Primitive("box", size=(0.5, 0.5, 0.01)),))
    areas = []
    with Renderer((96, 96), context=gpu) as renderer:
        for azimuth in (0.0, 50.0, 80.0):
            camera = orbit_camera(azimuth)
            renderer.set_scene(Scene(objects=(SceneObject.from_billboard(board),), camera=camera))
            renderer.render()
            g = renderer.gbuffer_arrays()
            covered = g["normal"][..., 3] > 0.5
            areas.append(covered.sum())
            centre = unit(g["normal"])[48, 48]
            world = board.transform_for(camera.view_matrix())[:3, :3] / board.height
            to_eye = np.asarray(camera.eye) / np.linalg.norm(camera.eye)
            if facing == "camera":
                np.testing.assert_allclose(centre, (0.0, 0.0, 1.0), atol=2e-3)
            if facing == "vertical":
                assert abs(world[1, 2]) < 1e-12 and np.allclose(world[:, 1], (0, 1, 0))
                horizontal = to_eye * (1, 0, 1) / np.linalg.norm(to_eye * (1, 0, 1))
                np.testing.assert_allclose(world[:, 2], horizontal, atol=1e-12)
    if facing == "fixed":
        assert areas[2] < 0.3 * areas[0]
    else:
        assert max(areas) < 1.1 * min(areas), areas


def test_a_vertical_billboard_seen_from_straight_above_stays_upright():
    board = Billboard(np.ones((8, 8, 4)), position=(1.0, 0.0, 0.0), facing="vertical")
    view = Camera(eye=(1.0, 10.0, 0.0), target=(1.0, 0.0, 0.0), up=(0.0, 0.0, -1.0)).view_matrix()
    rotation = board.transform_for(view)[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(rotation[:, 1], (0.0, 1.0, 0.0))
    np.testing.assert_allclose(rotation[:, 2], (0.0, 0.0, 1.0), atol=1e-12)  # toward the screen's bottom


def test_a_billboard_occludes_and_is_occluded_through_the_depth_buffer(gpu):
    """A box behind the billboard shows only through the drawing's uncovered corners; a box
    in front hides the billboard where it stands."""
    board = SceneObject.from_billboard(disc_billboard(shape="auto"))
    behind = SceneObject(mesh=load_mesh(trimesh.creation.box((2.2, 2.2, 0.2))), name="behind",
                         transform=_translation(0, 0, -3))  # fmt: skip
    front = SceneObject(mesh=load_mesh(trimesh.creation.box((0.4, 0.4, 0.4))), name="front",
                        transform=_translation(0.5, 0.5, 3))  # fmt: skip
    with Renderer((128, 128), context=gpu) as renderer:
        _, g = scene_frame(renderer, board, (0, 0, 1), FAR_CAMERA, behind, front)
    depth = g["depth"][..., 0]
    rows, cols = np.mgrid[0:128, 0:128]
    rho = np.hypot(cols - 63.5, rows - 63.5)  # the disc's radius: 128 / 2.8 = 46 pixels
    assert ((depth > 38.5) & (depth < 40.5))[rho < 40].mean() > 0.9  # the disc: the billboard
    corner = depth[24, 24]  # inside the square drawing's bounds, outside its disc: the box behind
    assert 42.5 < corner < 43.5, corner
    assert 38.5 < depth[64, 40] < 40.5  # the billboard (in front of the box behind)
    front_pixel = depth[int(64 - 0.5 * 128 / 2.8), int(64 + 0.5 * 128 / 2.8)]
    assert 36.5 < front_pixel < 37.5, front_pixel


def _translation(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


# -- scene files ------------------------------------------------------------------------------

FIGURE6 = Path(__file__).resolve().parents[1] / "docs" / "figure6.toml"


def test_figure6_renders_from_its_scene_file_with_one_command(gpu, tmp_path):
    """`vkhatch render docs/figure6.toml`: the vase billboard among meshes, its lines kept and
    its shadow side (right, away from the light) hatched darker than its lit side."""
    import imageio.v3 as iio

    from tests.cli_harness import run_in_process

    result = run_in_process(["render", str(FIGURE6), "-o", "figure6.png", "--size", "320x200"], tmp_path)
    assert result.returncode == 0, result.stderr + result.crash
    picture = iio.imread(tmp_path / "figure6.png").astype(np.float64).mean(axis=-1)
    scene = load_scene(FIGURE6)
    (vase,) = [o for o in scene.objects if o.billboard is not None]
    assert vase.billboard.primitives == PRIMITIVES and vase.billboard.facing == "vertical"
    with Renderer((320, 200), context=gpu) as renderer:
        renderer.set_scene(scene)
        renderer.render()
        ids = renderer.gbuffer_arrays()["object_id"][..., 0]
    on_vase = ids == scene.objects.index(vase) + 1
    columns = np.nonzero(on_vase.any(axis=0))[0]
    middle = (columns.min() + columns.max()) / 2
    cols = np.arange(320)[None, :]
    assert on_vase.sum() > 1000
    assert picture[on_vase & (cols > middle + 5)].mean() < picture[on_vase & (cols < middle - 5)].mean() - 15


def test_billboard_keys_of_a_scene_file(tmp_path):
    from imageio.v3 import imwrite

    imwrite(tmp_path / "ink.png", np.where(disc(32, 0.4)[..., None], 0, 255).astype(np.uint8).repeat(3, -1))
    (tmp_path / "s.toml").write_text(
        """
[[billboard]]
name = "blob"
image = "ink.png"
paper = [1.0, 1.0, 1.0]
position = [1.0, 2.0, 3.0]
height = 0.5
facing = "fixed"
rotate = [0.0, 90.0, 0.0]
uv_density = 3.0
shape = [{ kind = "sphere", size = 0.4 }, { kind = "box", position = [0.1, 0.0, 0.0], size = [0.1, 0.2, 0.05], rotation = [0, 0, 30] }]
style = "pencil"
"""
    )
    (obj,) = load_scene(tmp_path / "s.toml").objects
    board = obj.billboard
    assert obj.name == "blob" and board.position == (1.0, 2.0, 3.0) and board.height == 0.5
    assert board.facing == "fixed" and board.rotation == (0.0, 90.0, 0.0) and board.uv_density == 3.0
    assert [p.kind for p in board.primitives] == ["sphere", "box"] and board.primitives[1].rotation == (0, 0, 30)
    assert board.coverage.sum() == disc(32, 0.4).sum()
    np.testing.assert_allclose(board.transform_for(None)[:3, 2], (0.5, 0, 0), atol=1e-12)  # +z turned to +x


@pytest.mark.parametrize(
    "table, expected",
    [
        ('image = "vase"\nheight = -1.0', "[[billboard]] 1: billboard 'billboard 1' height must be positive"),
        ("height = 1.0", "[[billboard]] 1: image is missing"),
        ('image = "missing.png"', "missing.png: no such file"),
        ('image = "vase"\ncolour = 1', "unknown billboard keys: colour"),
        ('image = "vase"\nshape = [{ kind = "sphere", size = -0.2 }]', "sphere radius must be positive, got -0.2"),
        (
            'image = "vase"\nshape = [{ kind = "cone", size = 0.2 }]',
            "cone size (radius, height) must be 2 finite numbers",
        ),
        ('image = "vase"\nshape = "normals.png"', "normal map"),
        ('image = "vase"\nfacing = 3', "facing must be a string"),
    ],
)
def test_bad_billboard_tables_get_one_line(tmp_path, table, expected):
    path = tmp_path / "bad.toml"
    path.write_text(f"[[billboard]]\n{table}\n")
    with pytest.raises(InputError) as excinfo:
        load_scene(path)
    message = one_line(excinfo)
    assert message.startswith(f"scene file {str(path)!r}") and expected in message, message


def test_move_billboard_moves_it_and_set_object_transform_refuses_one(gpu):
    """A billboard's transform follows the camera, so `set_object_transform` would be
    silently undone: it is refused in one line, and `move_billboard` moves it (the drawing,
    quad and normal map shared, not made again)."""
    board = disc_billboard()
    with Renderer((96, 96), context=gpu) as renderer:
        renderer.set_scene(Scene(objects=(SceneObject.from_billboard(board),), camera=FAR_CAMERA))
        renderer.render()
        covered = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
        with pytest.raises(InputError, match="is a billboard.*move_billboard"):
            renderer.set_object_transform("billboard", np.eye(4))
        renderer.move_billboard("billboard", (0.3, 0.0, 0.0))  # right, still inside the view
        renderer.render()
        moved = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
        assert renderer.stats["raster_passes"] == 2
        moved_board = renderer.scene.objects[0].billboard
        assert moved_board.position == (0.3, 0.0, 0.0) and moved_board.quad_mesh() is board.quad_mesh()
    cols = np.nonzero(covered.any(axis=0))[0]
    moved_cols = np.nonzero(moved.any(axis=0))[0]
    assert moved.sum() == pytest.approx(covered.sum(), rel=0.05)
    assert moved_cols.min() - cols.min() == pytest.approx(moved_cols.max() - cols.max(), abs=1)
    assert moved_cols.min() - cols.min() > 5  # moved right on screen
    with pytest.raises(InputError, match="position"):
        board.moved_to((0.0, float("nan"), 0.0))


def test_move_billboard_refuses_a_mesh(gpu):
    with Renderer((32, 32), context=gpu) as renderer:
        renderer.set_scene(Scene(objects=(sphere_object(),), camera=FAR_CAMERA))
        with pytest.raises(InputError, match="'sphere' is not a billboard"):
            renderer.move_billboard("sphere", (1.0, 0.0, 0.0))


def checkerboard_billboard(**kwargs) -> Billboard:
    """A 256-texel drawing of 1-texel black and white squares, opaque everywhere."""
    rows, cols = np.indices((256, 256))
    grey = ((rows + cols) % 2).astype(np.float64)
    return Billboard(np.dstack([grey, grey, grey, np.ones_like(grey)]), height=3.7, shape="auto", **kwargs)


def minified_base_colour(gpu) -> np.ndarray:
    """The base colour a checkerboard billboard rasterizes, its drawing seen about 8 times
    smaller than it is (256 texels over 29.6 pixels: the pixels meet the texels at every phase)."""
    camera = Camera(eye=(0.0, 0.0, 40.0), target=(0.0, 0.0, 0.0), fov_y_deg=22.6)  # 16 units over 128 px
    with Renderer((128, 128), context=gpu) as renderer:
        renderer.set_scene(Scene(objects=(SceneObject.from_billboard(checkerboard_billboard()),), camera=camera))
        renderer.render()
        arrays = renderer.gbuffer_arrays()
    covered = arrays["normal"][..., 3] > 0.5
    inner = ndimage_erosion(covered, 3)  # away from the quad's edges
    assert 500 < covered.sum() < 1200 and inner.sum() > 250
    return arrays["base_color"][..., 0][inner].astype(np.float64) / 255.0


def ndimage_erosion(mask: np.ndarray, iterations: int) -> np.ndarray:
    from scipy import ndimage

    return ndimage.binary_erosion(mask, iterations=iterations)


def test_a_far_billboard_is_filtered_over_its_footprint_not_aliased(gpu):
    """The raster pass's textures carry mip chains: a drawing seen 8 times smaller than it is
    gives the mean of its texels (a checkerboard's grey, 0.5), not a sample of one (black or
    white, what the drawing without mips gives: the test fails that way, below)."""
    grey = minified_base_colour(gpu)
    print(f"minified checkerboard: mean {grey.mean():.3f}, spread {grey.std():.3f}")
    assert abs(grey.mean() - 0.5) < 0.03 and grey.std() < 0.03


def test_the_far_billboard_test_fails_without_mips(gpu, monkeypatch):
    import vkhatch.rendering.raster

    monkeypatch.setattr(vkhatch.rendering.raster, "cutout_mip_chain", lambda image: [image])
    monkeypatch.setattr(vkhatch.rendering.raster, "mip_chain", lambda image, weights=None: [image])
    grey = minified_base_colour(gpu)
    print(f"without mips: spread {grey.std():.3f}")
    assert grey.std() > 0.1  # aliased: single texels, black and white


def test_the_depth_test_is_at_the_shape_s_surface_not_the_quad_s_plane(gpu):
    """A small plate half a radius in front of the quad's plane, at the disc's centre: behind
    the sphere's bulge there (a radius high), so the billboard hides it; moved in front of
    the bulge (1.2 radii), it shows. The plate is drawn in another style, so the object ids
    say which one won."""
    board = SceneObject.from_billboard(disc_billboard())
    plate_mesh = load_mesh(trimesh.creation.box((0.3 * RADIUS, 0.3 * RADIUS, 0.02)))
    centre = (slice(60, 68), slice(60, 68))
    for z, board_wins in ((0.5 * RADIUS, True), (1.2 * RADIUS, False)):
        plate = SceneObject(mesh=plate_mesh, name="plate", style="ink", transform=_translation(0, 0, z))
        with Renderer((128, 128), context=gpu) as renderer:
            _, g = scene_frame(renderer, board, (0, 0, 1), FAR_CAMERA, plate)
        ids = np.rint(g["object_id"][..., 0]).astype(int)[centre]
        assert (ids == (1 if board_wins else 2)).all(), (z, np.unique(ids))


@pytest.mark.parametrize("pixels", [(1, 1), (1, 7), (7, 1)])
def test_a_drawing_one_texel_wide_or_high_renders(gpu, pixels):
    """shape = "auto" of a 1x1 (or one-row, one-column) drawing: flat along its single texel, not a
    numpy error; the billboard is drawn where it stands."""
    board = Billboard(np.ones((*pixels, 4)), height=2.0)
    normals = normal_map(board)
    assert normals.shape == (*pixels, 4) and np.isfinite(normals).all()
    with Renderer((32, 24), context=gpu) as renderer:
        renderer.set_scene(Scene(objects=(SceneObject.from_billboard(board),), camera=FAR_CAMERA))
        renderer.render()
        assert (renderer.gbuffer_arrays()["normal"][..., 3] > 0.5).any()


def test_a_scene_file_billboard_of_a_one_pixel_png_renders(tmp_path):
    from imageio.v3 import imread, imwrite

    imwrite(tmp_path / "dot.png", np.zeros((1, 1, 3), np.uint8))
    (tmp_path / "s.toml").write_text('[[billboard]]\nimage = "dot.png"\nheight = 2.0\n')
    result = run_in_process(["render", "s.toml", "-o", "out.png", "--size", "32x24"], tmp_path)
    assert (result.returncode, result.stderr, result.crash) == (0, "", ""), result.stderr + result.crash
    assert imread(tmp_path / "out.png").shape == (24, 32, 3)
