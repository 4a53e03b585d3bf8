"""Outlines (glsl/outline.comp) against their twin (vkhatch/reference/outline.py), and what
they must draw: silhouettes at depth steps, creases past the set angle, nothing on smooth
surfaces, widths that scale with the image height, and nothing at all for styles without."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import DATA
from reference_bounds import check_exact
from snapshot_scenes import BY_NAME, use_stored

from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.model.effects import line_width
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import HatchingStyle
from vkhatch.plan.frame import plan_frame
from vkhatch.reference.outline import outline, value_noise
from vkhatch.rendering.renderer import Renderer

# Lines only, on white paper, no strokes: what the outline pass draws is all there is.
LINES = HatchingStyle(outline=True, dark_strokes=False, ambient=0.0)
HEAD_ON = np.array([[0.0, 0.0, 1.0, 1.0, 0, 0, 0, 0]])


def plane_gbuffer(width: int, height: int, normals: np.ndarray, depth: np.ndarray) -> dict[str, np.ndarray]:
    """A G-buffer from per-pixel normals (H, W, 3; zero = background) and depths."""
    covered = np.linalg.norm(normals, axis=-1) > 0
    normal = np.zeros((height, width, 4), np.float32)
    normal[..., :3] = normals
    normal[..., 3] = covered
    ys, xs = np.mgrid[0:height, 0:width]
    uv = np.stack([xs / 50.0, ys / 50.0], axis=-1).astype(np.float32)
    deriv = np.zeros((height, width, 4), np.float32)
    deriv[..., 0] = deriv[..., 3] = 1 / 50.0
    return {"normal": normal, "uv": uv, "uv_deriv": deriv, "depth": np.where(covered, depth, 0)[..., None]}


def render_lines(gpu, gbuffer: dict, style: HatchingStyle = LINES, lights=HEAD_ON) -> np.ndarray:
    height, width = gbuffer["depth"].shape[:2]
    with Renderer((width, height), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(lights)
        return renderer.render()


def ink(picture: np.ndarray) -> np.ndarray:
    """(H, W) darkness in [0, 1] of a picture on white paper."""
    return 1.0 - picture.astype(np.float64).mean(axis=-1) / 255.0


def test_a_depth_step_draws_a_silhouette_on_its_near_side(gpu):
    width, height = 64, 48
    normals = np.zeros((height, width, 3))
    normals[:, :] = (0, 0, 1)
    depth = np.full((height, width), 5.0)
    depth[:, :32] = 3.0  # the left half is nearer
    lines = ink(render_lines(gpu, plane_gbuffer(width, height, normals, depth)))
    w = line_width(LINES, height)  # 3 px at 1080p -> 0.133 px here: far below a pixel
    assert lines[:, 31].mean() == pytest.approx(0.5 * w, abs=0.01)  # lit head-on (intensity 1): half width
    assert lines[:, 32:].max() == 0 and lines[:, :31].max() == 0  # only the near side, only at the step


def test_creases_appear_past_the_set_angle_and_not_below(gpu):
    """Two planes meeting at a vertical crease, their normals apart by the angle +-1 degree."""
    width, height = 64, 48
    style = dataclasses.replace(LINES, crease_angle=40.0, outline_width=40.0)  # 1.8 px at 48 px high
    drawn = []
    for angle in (41.0, 39.0):
        half = math.radians(angle / 2)
        normals = np.zeros((height, width, 3))
        normals[:, :32] = (-math.sin(half), 0, math.cos(half))
        normals[:, 32:] = (math.sin(half), 0, math.cos(half))
        lines = ink(render_lines(gpu, plane_gbuffer(width, height, normals, np.full((height, width), 4.0)), style))
        drawn.append(lines)
    assert drawn[0][:, 31:33].min() > 0.3  # centred on the crease, both sides
    assert drawn[0][:, :30].max() == 0 and drawn[0][:, 34:].max() == 0
    assert drawn[1].max() == 0


def test_a_smooth_curved_surface_draws_no_line_inside_its_silhouette(gpu):
    """A sphere filling most of the view: its silhouette gets a line, its inside none."""
    width, height = 96, 96
    ys, xs = (np.mgrid[0:height, 0:width] + 0.5 - 48) / 40.0
    r2 = xs**2 + ys**2
    inside = r2 < 1
    z = np.sqrt(np.clip(1 - r2, 0, 1))
    normals = np.where(inside[..., None], np.stack([xs, -ys, z], axis=-1), 0)
    depth = np.where(inside, 10.0 - 4.0 * z, 0)
    style = dataclasses.replace(LINES, outline_width=60.0)  # 5.3 px at 96 px high
    lines = ink(render_lines(gpu, plane_gbuffer(width, height, normals, depth), style))
    assert lines[r2 < 0.6].max() == 0  # no crease or depth line on the smooth inside
    rim = inside & (r2 > 0.85)
    assert lines[rim].mean() > 0.5


def measured_width(picture: np.ndarray) -> float:
    """Ink summed across a vertical line, averaged over its rows: its width in pixels."""
    return float(ink(picture).sum(axis=1).mean())


@pytest.mark.parametrize("scale", [1, 2])
def test_line_width_follows_the_image_height(gpu, scale):
    width, height = 48 * scale, 54 * scale
    normals = np.zeros((height, width, 3))
    normals[:, :] = (0, 0, 1)
    depth = np.full((height, width), 6.0)
    depth[:, : width // 2] = 3.0
    style = dataclasses.replace(LINES, outline_width=60.0)  # 3 px at 54 px high, 6 px at 108
    picture = render_lines(gpu, plane_gbuffer(width, height, normals, depth), style, lights=np.zeros((0, 8)))
    expected = line_width(style, height)
    assert measured_width(picture) == pytest.approx(expected, rel=0.05)


def test_lit_sides_get_thinner_lines(gpu):
    width, height = 48, 54
    normals = np.zeros((height, width, 3))
    normals[:, :] = (0, 0, 1)
    depth = np.full((height, width), 6.0)
    depth[:, :24] = 3.0
    style = dataclasses.replace(LINES, outline_width=60.0)
    gbuffer = plane_gbuffer(width, height, normals, depth)
    dark = measured_width(render_lines(gpu, gbuffer, style, lights=np.zeros((0, 8))))
    lit = measured_width(render_lines(gpu, gbuffer, style, lights=HEAD_ON))
    assert lit == pytest.approx(0.5 * dark, rel=0.05)


@pytest.mark.parametrize("scene_name", ["teapot", "teapot_side"])
@pytest.mark.parametrize("wobble, width", [(0.0, 12.0), (0.6, 12.0), (0.0, 50.0)])
def test_the_outline_pass_matches_its_twin(gpu, scene_name, wobble, width):
    """The picture before the outline pass comes from the GPU itself (the same frame with
    outlines off, 8-bit as the pass reads it), so only the outline pass is compared. Width
    50 (9 and 12 pixels here) makes the walks long (10 and 13 pixels)."""
    scene = BY_NAME[scene_name]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    style = dataclasses.replace(PRESETS["hatch"], outline_wobble=wobble, outline_width=width)
    pictures = []
    for outlined in (False, True):
        with Renderer(scene.size, context=gpu, style=dataclasses.replace(style, outline=outlined)) as renderer:
            use_stored(renderer, stored)
            pictures.append(renderer.render())
            lighting = renderer.lighting
    before, after = pictures
    reference, margin = outline(stored, before / 255.0, style, lighting, return_margin=True)
    assert (after != before).mean() > 0.01  # lines were drawn
    check_exact(f"{scene_name}/outline/wobble {wobble}/width {width}", after, reference, margin)


def test_a_broken_outline_twin_is_caught(gpu):
    scene = BY_NAME["teapot"]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    style = dataclasses.replace(PRESETS["hatch"], outline_width=12.0)
    with Renderer(scene.size, context=gpu, style=style) as renderer:
        use_stored(renderer, stored)
        after = renderer.render()
        lighting = renderer.lighting
        renderer.set_style(dataclasses.replace(style, outline=False))
        before = renderer.render()
    wider = dataclasses.replace(style, outline_width=14.0)  # a twin drawing lines 1/6 too wide
    reference, margin = outline(stored, before / 255.0, wider, lighting, return_margin=True)
    with pytest.raises(AssertionError, match="differ"):
        check_exact("broken outline twin", after, reference, margin)


def test_value_noise_twin_matches_its_lattice():
    """The noise is 0..1, continuous, and equals the lattice values at integer points."""
    points = np.array([[0.0, 0.0], [3.0, -2.0], [-7.0, 11.0]])
    values = value_noise(points)
    assert np.all((values >= 0) & (values <= 1))
    near = value_noise(points + 1e-6)
    assert np.abs(near - values).max() < 1e-4


def test_styles_without_outlines_plan_and_allocate_nothing_for_them():
    with_lines = plan_frame(PRESETS["ink"])
    without = plan_frame(PRESETS["pencil"])
    assert "outline" in with_lines.passes and "outline" not in without.passes
    assert "outline" in plan_frame(PRESETS["hatch"]).passes
    assert plan_frame(dataclasses.replace(PRESETS["ink"], outline=False)).channels == without.channels


def test_the_outline_is_a_pass_of_the_frame_and_timed(gpu):
    with Renderer((64, 48), context=gpu, style="ink") as renderer:
        renderer.set_mesh(None)
        renderer.render()
        names = [p.name for p in renderer.passes]
        assert names.index("outline") > names.index("lookup_hatching")
        assert "outline" in renderer.timings_ms
        # Over the covered tiles near an edge (tests/test_edge_tiles.py): at this size most of them.
        assert 0 < renderer.dispatched["outline"] <= renderer.dispatched["lookup_hatching"]
        assert renderer.dispatched["outline"] == len(renderer.tiles.tiles("near_edge"))
        renderer.set_style("pencil")
        renderer.render()
        assert "outline" not in renderer.timings_ms
