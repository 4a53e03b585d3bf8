"""Stroke coordinates from the direction field (uv = "field", vkhatch/geometry/field_uv.py):
the UV gradients follow the field at the box projection's density; the planner reads them
as mesh UVs (uv and uv_deriv, no object channels); the rasterized sphere is held to the
float64 twin; under uniform light the tone at patch borders stays within 0.03 of the tone
inside, on a sphere and on a lumpy blob; a textured mesh is refused in one line."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from reference_bounds import check_exact

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import seam_tone  # noqa: E402

from vkhatch.errors import InputError
from vkhatch.geometry import field_uv as field_uv_module
from vkhatch.geometry.direction_field import direction_field, face_frames, weld
from vkhatch.geometry.field_uv import field_uv
from vkhatch.io.mesh_file import prepare_mesh
from vkhatch.model.camera import Camera
from vkhatch.model.light import Light
from vkhatch.model.mesh import BOX_PROJECTION_REPEATS
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.hatching import stroke_texture_for
from vkhatch.plan.frame import plan_frame
from vkhatch.reference.hatching import hatch
from vkhatch.rendering.renderer import Renderer
from vkhatch.textures import disk_cache

STYLE = HatchingStyle(texture_size=128, texture_levels=4, uv="field")
SEAM_TONE = 0.03  # the bound: tone across patch borders against the tone inside


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(tmp_path))


def lumpy_blob() -> trimesh.Trimesh:
    """An icosphere with bumps of several sizes: curvature of every kind, a stand-in for a scan."""
    mesh = trimesh.creation.icosphere(subdivisions=4)
    p = mesh.vertices
    bump = 0.12 * np.sin(3 * p[:, 0] + 1) * np.cos(2 * p[:, 1]) + 0.05 * np.sin(7 * p[:, 2] + 2 * p[:, 0])
    mesh.vertices = p * (1.0 + bump)[:, None] * [1.0, 1.3, 0.9]
    return mesh


def face_gradients(positions: np.ndarray, faces: np.ndarray, uv: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """(F, 2, 3): the 3D gradients of u and v on each face from its corner UVs."""
    p = positions[faces]
    opposite = np.roll(p, -2, axis=1) - np.roll(p, -1, axis=1)
    double_area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    basis = np.cross(normal[:, None, :], opposite) / double_area[:, None, None]
    return np.einsum("fic,fia->fac", basis, uv)


def border_jumps(uv: np.ndarray, patch: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """|UV jump| (N, 2) between the corners of two patches on one mesh vertex."""
    u, vertex, owner = uv.reshape(-1, 2), faces.ravel(), np.repeat(patch, 3)
    order = np.lexsort((owner, vertex))
    vertex, owner, u = vertex[order], owner[order], u[order]
    border = (vertex[1:] == vertex[:-1]) & (owner[1:] != owner[:-1])
    return np.abs(u[1:] - u[:-1])[border]


def test_the_patch_tree_lets_strokes_run_on_across_the_borders(monkeypatch):
    """Across the borders a spanning tree of the patches joins (field_uv.patch_tree) the
    potentials are one, so the strokes run on: at most border vertices the two patches' UVs
    agree to a thousandth of a texture tile (a UV unit), where with every border cut (each
    patch its own potentials) half of them are a quarter of a tile apart or more; only borders closing
    a loop keep a jump."""
    data = prepare_mesh(lumpy_blob())
    welded = weld(data.vertices)
    extent = float(np.max(data.bounds[1] - data.bounds[0]))
    frames, field = face_frames(welded, extent), direction_field(welded, extent)
    joined = border_jumps(*field_uv(welded, frames, field, extent), welded.faces)
    monkeypatch.setattr(field_uv_module, "patch_tree", lambda *_: np.zeros(0, np.int64))
    cut = border_jumps(*field_uv(welded, frames, field, extent), welded.faces)
    print(f"|jump| at {len(joined)} border vertices, 25th / 50th percentile: joined "
          f"{np.round(np.percentile(joined, [25, 50], axis=0), 4).tolist()}, every border cut "
          f"{np.round(np.percentile(cut, [25, 50], axis=0), 4).tolist()} (UV units)")  # fmt: skip
    assert len(joined) > 100
    assert (np.median(joined, axis=0) < 1e-3).all()
    assert (np.median(cut, axis=0) > 0.2).all()


@pytest.mark.parametrize("cut", [True, False])
def test_u_and_v_cross_at_right_angles_where_the_combing_switches(monkeypatch, cut):
    """The mesh is cut along the combing's switch lines (field_uv.cut_vertices): with the cut,
    u and v cross within 15 degrees of a right angle on nine tenths of the lumpy blob's faces
    (87.8 degrees at the tenth percentile); without it (every pair of faces counted as
    agreeing) the potentials average the crossing directions there (63.7 degrees)."""
    if not cut:
        monkeypatch.setattr(field_uv_module, "AGREEMENT", -2.0)
    data = prepare_mesh(lumpy_blob())
    welded = weld(data.vertices)
    extent = float(np.max(data.bounds[1] - data.bounds[0]))
    frames = face_frames(welded, extent)
    uv, _ = field_uv(welded, frames, direction_field(welded, extent), extent)
    gradient = face_gradients(welded.positions, welded.faces, uv, frames.normal)
    cosine = np.abs(np.einsum("fc,fc->f", gradient[:, 0], gradient[:, 1])) / np.prod(
        np.linalg.norm(gradient, axis=2), axis=1
    )
    crossing = np.degrees(np.arccos(np.percentile(cosine, 90)))
    print(f"u and v cross at {crossing:.1f} degrees or more on 90 % of the faces (cut: {cut})")
    assert (crossing > 75.0) == cut


@pytest.mark.parametrize("anchored", [True, False])
def test_the_first_layer_runs_round_an_upright_body(monkeypatch, anchored):
    """The combing starts from the steep faces whose field plainly runs round the up axis
    (field_uv.around_up), so on an upright capsule u, which the first layer of strokes
    follows, runs round it on the sides; combed from one root per part instead (no anchors)
    it took the root's direction nearest up and ran up the side."""
    if not anchored:
        monkeypatch.setattr(field_uv_module, "around_up", lambda field, frames: (
            np.zeros(len(frames.normal), bool), np.zeros_like(frames.normal)))  # fmt: skip
    capsule = trimesh.creation.capsule(height=2.0, radius=0.6)
    capsule.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # its axis along y
    data = prepare_mesh(capsule)
    welded = weld(data.vertices)
    extent = float(np.max(data.bounds[1] - data.bounds[0]))
    frames = face_frames(welded, extent)
    uv, _ = field_uv(welded, frames, direction_field(welded, extent), extent)
    gradient = face_gradients(welded.positions, welded.faces, uv, frames.normal)[:, 0]
    side = np.abs(frames.normal[:, 1]) < 0.1
    upward = np.median(np.abs(gradient[side, 1]) / np.linalg.norm(gradient[side], axis=1))
    print(f"median |du/dy| / |grad u| on the sides: {upward:.3f} (anchored: {anchored})")
    assert (upward < 0.2) == anchored


def test_field_uv_gradients_follow_the_field_at_the_box_density():
    data = prepare_mesh(lumpy_blob())
    welded = weld(data.vertices)
    extent = float(np.max(data.bounds[1] - data.bounds[0]))
    frames = face_frames(welded, extent)
    field = direction_field(welded, extent)
    uv, patch = field_uv(welded, frames, field, extent)
    assert (patch >= 0).all() and patch.max() > 10
    gradient = face_gradients(welded.positions, welded.faces, uv, frames.normal)
    density = BOX_PROJECTION_REPEATS / extent
    length = np.linalg.norm(gradient, axis=2) / density
    assert 0.85 < np.median(length) < 1.15
    assert np.percentile(np.abs(np.log(length)), 90) < np.log(1.5)  # low distortion
    du = gradient[:, 0] / np.linalg.norm(gradient[:, 0], axis=1, keepdims=True)
    angle = np.degrees(np.arccos(np.clip(np.abs(np.einsum("fc,fc->f", du, field.direction)), 0, 1)))
    angle = np.minimum(angle, 90 - angle)  # the field's four directions
    assert np.median(angle) < 5.0 and np.percentile(angle, 90) < 15.0
    orthogonal = np.abs(np.einsum("fc,fc->f", gradient[:, 0], gradient[:, 1])) / np.prod(
        np.linalg.norm(gradient, axis=2), axis=1
    )
    assert np.median(orthogonal) < 0.1  # u and v cross at right angles


def test_the_planner_reads_field_uvs_as_mesh_uvs():
    channels = set(plan_frame(STYLE).channels)
    assert {"uv", "uv_deriv"} <= channels and not channels & {"object_position", "object_rate"}
    HatchingStyle(uv="field", antialias="smooth")  # the UV derivatives are there: allowed


def render_sphere_like(gpu, mesh: trimesh.Trimesh, style: HatchingStyle, size=(256, 256), light=None):
    camera = Camera(eye=(1.2, 1.6, 3.2), target=(0.0, 0.0, 0.0), fov_y_deg=34.0)
    with Renderer(size, context=gpu, style=style) as renderer:
        renderer.set_mesh(prepare_mesh(mesh, name="blob"))
        renderer.set_camera(camera)
        renderer.set_lights([light or Light(direction=(0.4, 0.6, 1.0), intensity=1.0)])
        return renderer.render(), renderer.gbuffer_arrays(), renderer.lighting


def test_a_rasterized_field_parametrization_matches_the_twin(gpu):
    picture, gbuffer, lighting = render_sphere_like(gpu, trimesh.creation.icosphere(subdivisions=3), STYLE, (96, 72))
    reference, _, margin = hatch(gbuffer, stroke_texture_for(STYLE), STYLE, lighting, return_margin=True)
    check_exact("threshold field", picture, reference, margin)
    covered = gbuffer["normal"][..., 3] > 0.5
    assert (picture[covered] < 128).any(), "no strokes drawn"


@pytest.mark.parametrize("shape", ["sphere", "lumpy blob"])
def test_the_tone_at_patch_borders_is_the_tone_inside(gpu, shape):
    """Uniform light (ambient only): the mean tone of the pixels at patch borders against
    that of the pixels well inside the patches, each smoothed over a 9x9 window
    (tools/seam_tone.py, which measures the shared meshes the same way)."""
    mesh = trimesh.creation.icosphere(subdivisions=4) if shape == "sphere" else lumpy_blob()
    style = dataclasses.replace(HatchingStyle(uv="field"), ambient=0.45, outline=False)
    picture, gbuffer, _ = render_sphere_like(gpu, mesh, style, light=Light(direction=(0, 0, 1), intensity=0.0))
    at_border, inside, count = seam_tone.border_tone(picture, gbuffer)
    print(f"{shape}: tone at borders {at_border:.3f}, inside {inside:.3f}")
    assert count > 50, "no patch border in view"
    assert inside > 0.1, "nothing drawn"
    assert abs(at_border - inside) < SEAM_TONE


def test_a_textured_mesh_is_refused_with_field_uvs(gpu):
    sphere = trimesh.creation.uv_sphere(count=[8, 8])
    image = np.full((4, 4, 3), 200, np.uint8)
    from PIL import Image

    sphere.visual = trimesh.visual.TextureVisuals(uv=np.zeros((len(sphere.vertices), 2)), image=Image.fromarray(image))
    mesh = prepare_mesh(sphere)
    assert mesh.texture is not None
    with Renderer((32, 24), context=gpu, style=STYLE) as renderer:
        with pytest.raises(InputError, match="textured"):
            renderer.set_mesh(mesh)


def test_a_twin_that_swaps_the_field_uvs_is_caught(gpu, monkeypatch):
    """Held to a twin that reads the field UVs' u and v the other way round (strokes at right
    angles to the drawn ones, the field's other direction), the sphere fails."""
    import vkhatch.reference.surface as surface

    picture, gbuffer, lighting = render_sphere_like(gpu, trimesh.creation.icosphere(subdivisions=3), STYLE, (96, 72))
    real = surface.surface_layers

    def swapped(gbuffer, covered, mode, scale):
        layers = real(gbuffer, covered, mode, scale)
        return [dataclasses.replace(layer, uv=layer.uv[:, ::-1], rate=layer.rate[:, ::-1]) for layer in layers]

    monkeypatch.setattr(surface, "surface_layers", swapped)
    reference, _, margin = hatch(gbuffer, stroke_texture_for(STYLE), STYLE, lighting, return_margin=True)
    with pytest.raises(AssertionError, match="differ from the reference"):
        check_exact("field swapped", picture, reference, margin)


def test_the_cli_draws_a_broken_mesh_with_field_uvs_and_says_so_once(tmp_path):
    """Non-manifold edges, a zero-area face, an isolated vertex, a lone upward triangle:
    `vkhatch render --uv field` writes the picture, exit 0, one warning line."""
    from cli_harness import run_in_process
    from test_direction_field import broken_mesh

    path = tmp_path / "broken.ply"
    broken_mesh().export(path)
    out = tmp_path / "broken.png"
    result = run_in_process(["render", str(path), "--uv", "field", "--size", "64x48", "-o", str(out)], tmp_path)
    assert result.returncode == 0 and not result.crash, result.stderr
    assert out.is_file()
    lines = [line for line in result.stderr.splitlines() if "direction field" in line]
    assert len(lines) == 1 and "box projection" in lines[0], result.stderr


def test_field_uvs_are_attached_to_the_surface(gpu):
    """Two cameras: wherever both see the same surface point (object positions within a
    hundredth of a box unit), the rasterized field UVs agree there (no swimming), away
    from the patch borders."""
    from scipy.spatial import cKDTree

    mesh = prepare_mesh(lumpy_blob(), name="blob")
    views = []
    for eye in ((1.2, 1.6, 3.2), (2.2, 1.0, 2.6)):
        with Renderer((160, 120), context=gpu, style=STYLE, extra_channels=("object_position",)) as renderer:
            renderer.set_mesh(mesh)
            renderer.set_camera(Camera(eye=eye, target=(0.0, 0.0, 0.0), fov_y_deg=40.0))
            renderer.render()
            gbuffer = renderer.gbuffer_arrays()
        border, covered = seam_tone.patch_borders(gbuffer)
        keep = covered & ~seam_tone.grow(border, 2) & ~seam_tone.grow(~covered, 2)
        views.append((gbuffer["object_position"][keep, :3].astype(np.float64), gbuffer["uv"][keep, :2]))
    distance, nearest = cKDTree(views[0][0]).query(views[1][0])
    same = distance < 0.01
    assert same.sum() > 200
    difference = np.abs(views[1][1][same].astype(np.float64) - views[0][1][nearest[same]])
    assert np.median(difference) < 0.01  # a UV unit spans a box unit: the lookups' own distance
    assert np.percentile(difference, 95) < 0.05
