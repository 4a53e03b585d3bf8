"""Hard cases, named: each G-buffer (or scene) runs through every pass — classification,
lighting, thresholding, stroke lookup, outlines — against each pass's float64 twin, and
twice for bitwise equality. Each case states what it expects beyond matching the twins.

Tolerances: the light image matches its twin to LIGHT_TOLERANCE where both are finite and
is NaN exactly where the twin's is; the pictures are held as everywhere else
(tests/reference_bounds.py: at most one 8-bit level apart except near a decision, with the
excused fraction bounded).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pytest
import trimesh
from reference_bounds import MAX_TIES, check_exact

from vkhatch.model.camera import Camera
from vkhatch.model.presets import PRESETS
from vkhatch.model.style import Application, HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.reference.lighting import light_image
from vkhatch.reference.lookup import lookup_hatch
from vkhatch.reference.outline import outline
from vkhatch.reference.packing import as_packed
from vkhatch.reference.tiles import classify_tiles
from vkhatch.rendering.renderer import Renderer

LIGHT_TOLERANCE = 1e-5
W, H = 48, 32
HEAD_ON = (0.0, 0.0, 1.0, 0.8, 0, 0, 0, 0)
F16_MAX = 65504.0


def plane(width: int = W, height: int = H) -> dict[str, np.ndarray]:
    """A camera-facing plane filling the view: normal +z, depth 4, UVs a gentle ramp."""
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    normal = np.zeros((height, width, 4))
    normal[..., 2] = normal[..., 3] = 1.0
    uv = np.stack([(xs + 0.5) / 37.0, (ys + 0.5) / 41.0], axis=-1)
    deriv = np.zeros((height, width, 4))
    deriv[..., 0], deriv[..., 3] = 1 / 37.0, 1 / 41.0
    return {"normal": normal, "uv": uv, "uv_deriv": deriv, "depth": np.full((height, width, 1), 4.0)}


def left(g: dict, channel: str, value) -> dict:
    """The left half of a channel set to a value (the right half stays a plain plane)."""
    g[channel][:, : g[channel].shape[1] // 2] = value
    return g


@dataclass
class Case:
    name: str
    expectation: str
    gbuffer: Callable[[], dict] = plane
    lights: tuple = (HEAD_ON,)
    style: dict = field(default_factory=dict)
    check: Callable[[np.ndarray, dict], None] | None = None  # (hatched picture, light image) -> asserts
    # Cases built to sit exactly on a decision (with values float32 holds exactly, so the
    # pass and the twin decide alike) excuse more ties; never more differing pixels.
    max_ties: float = MAX_TIES


def paper_everywhere(picture, light):
    assert np.all(picture == 255)


def intensity_is_ambient_on_the_left(ambient):
    def check(picture, light):
        assert np.all(light[:, : W // 2, 0] == np.float32(ambient))

    return check


def intensity_on_the_left(value):
    def check(picture, light):
        assert np.all(np.abs(light[:, : W // 2, 0] - value) <= LIGHT_TOLERANCE)

    return check


def paper_where_not(mask_fn):
    """Paper wherever the mask is False (background pixels)."""

    def check(picture, light):
        assert np.all(picture[~mask_fn()] == 255)

    return check


def tilted(angle_cos: float) -> Callable[[], dict]:
    """Normals whose n.l with a head-on light is angle_cos (before the packing)."""

    def make():
        g = plane()
        sin = np.sqrt(max(0.0, 1 - angle_cos**2))
        g["normal"][..., :3] = (sin, 0.0, angle_cos)
        return g

    return make


def checkerboard():
    ys, xs = np.mgrid[0:H, 0:W]
    return (xs + ys) % 2 == 0


CASES = [
    # The normal channel is packed (vkhatch/reference/packing.py): a broken normal cannot be
    # stored; it loads as the raster pass stores one (a NaN converts to 0): facing the camera.
    Case("nan_normals", "NaN normals load facing the camera: lit head-on (0.15 + 0.3), as the twin says",
         lambda: left(plane(), "normal", (np.nan, np.nan, np.nan, 1.0)), lights=((0.0, 0.0, 1.0, 0.3, 0, 0, 0, 0),),
         style={"ambient": 0.15}, check=intensity_on_the_left(0.45)),
    Case("inf_normals", "infinite normals load facing the camera, as the twin says",
         lambda: left(plane(), "normal", (np.inf, -np.inf, np.inf, 1.0))),
    Case("huge_normals", "normals of float16's largest length load as unit normals: no overflow",
         lambda: left(plane(), "normal", (0.0, 0.0, F16_MAX, 1.0))),
    Case("zero_normals", "a zero normal loads facing the camera: lit head-on (0.1875 + 0.8)",
         lambda: left(plane(), "normal", (0.0, 0.0, 0.0, 1.0)), style={"ambient": 0.1875},
         check=intensity_on_the_left(0.9875)),
    Case("nan_coverage", "coverage NaN counts as background: paper there",
         lambda: left(plane(), "normal", (0.0, 0.0, 1.0, np.nan)),
         check=paper_where_not(lambda: np.arange(W)[None, :].repeat(H, 0) >= W // 2)),
    Case("depth_zero_point_light", "depth 0 on the mesh: the point light still lights it, no NaN leaks",
         lambda: left(plane(), "depth", 0.0), lights=((0.0, 0.0, 2.0, 0.73, 1, 0.0, 0, 0),), style={},
         max_ties=1.0),  # every depth 0: the outline's depth comparisons all tie (0 vs 0) and agree
    Case("depth_inf_point_light", "infinitely far pixels: the point light's direction is NaN, it adds nothing",
         lambda: left(plane(), "depth", np.inf), lights=((0.0, 0.0, 2.0, 0.9, 1, 0.0, 0, 0),), style={"ambient": 0.3},
         check=intensity_is_ambient_on_the_left(0.3)),
    Case("depth_inf_specular", "infinitely far pixels with a specular light: the highlight is NaN-free",
         lambda: left(plane(), "depth", np.inf), style={"light_strokes": True, "paper": (0.6, 0.6, 0.6)}),
    # Packed, n.l = +-1e-7 and 0 load as the nearest stored normals: n.l = +3.05e-5 and -3.05e-5
    # (no stored normal has n.l = 0 with a head-on light: |x| + |y| = 1 needs an odd sum of steps).
    Case("grazing_plus", "n.l = +1e-7, stored as +3.05e-5: a hair of light", tilted(1e-7)),
    Case("grazing_minus", "n.l = -1e-7, stored as -3.05e-5: no light", tilted(-1e-7)),
    Case("grazing_zero", "n.l = 0, stored as -3.05e-5: no light", tilted(0.0)),
    Case("intensity_at_interval_ends", "intensity exactly 0.5, an interval end: the pass and the twin agree",
         lights=(), style={"ambient": 0.5}, max_ties=1.0),
    Case("intensity_one", "fully lit beyond 1: clamps to 1, no dark stroke",
         lights=((0.0, 0.0, 1.0, 3.0, 0, 0, 0, 0),), check=paper_everywhere),
    Case("intensity_zero", "no light, no ambient: every application's strokes; thresholds of 0 tie, and agree",
         lights=(), style={"ambient": 0.0}, max_ties=1.0),
    Case("narrow_interval", "an interval 1e-6 wide: every threshold of it is a near-tie, bounded",
         style={"applications": (Application(0.4, 0.400001), Application(0.0, 0.75, swap=True))}),
    Case("overlapping_intervals", "overlapping intervals: both applications draw where both reach",
         style={"applications": (Application(0.0, 0.85), Application(0.2, 0.95, swap=True, offset=(0.3, 0.1)))}),
    Case("nan_uv_deriv", "NaN derivatives pick level 0 in the pass and in both twins",
         lambda: left(plane(), "uv_deriv", np.nan), lights=(), style={"ambient": 0.2}),
    Case("zero_uv_deriv", "zero derivatives (log2 0 = -inf) pick level 0", lambda: left(plane(), "uv_deriv", 0.0),
         lights=(), style={"ambient": 0.2}),
    Case("huge_uv_deriv", "derivatives of float16's largest value pick the coarsest level",
         lambda: left(plane(), "uv_deriv", F16_MAX), lights=(), style={"ambient": 0.2}),
    Case("inf_uv_deriv", "infinite derivatives (float16 overflow) pick the coarsest level",
         lambda: left(plane(), "uv_deriv", np.inf), lights=(), style={"ambient": 0.2}),
    Case("nan_uv", "NaN UVs: every threshold comparison is false, so no stroke there",
         lambda: left(plane(), "uv", np.nan), lights=(), style={"ambient": 0.2}),
    Case("large_uv_1e3", "UVs offset by 1e3: reduced to one repeat before the offsets, the pattern holds",
         lambda: {**plane(), "uv": plane()["uv"] + 1e3}, lights=(), style={"ambient": 0.3, "uv_scale": 1.7}),
    Case("large_uv_1e4", "UVs offset by 1e4: the pass still matches the twin away from ties",
         lambda: {**plane(), "uv": plane()["uv"] + 1e4}, lights=(), style={"ambient": 0.3, "uv_scale": 1.7}),
    Case("size_1x1", "a single covered pixel", lambda: plane(1, 1), lights=(), style={"ambient": 0.2}),
    Case("size_3x7", "3x7: partial tiles", lambda: plane(3, 7), lights=(), style={"ambient": 0.2}),
    Case("odd_size_33x17", "33x17: partial tiles on two sides", lambda: plane(33, 17), lights=(), style={"ambient": 0.2}),
    Case("all_background", "nothing covered: paper, no light written",
         lambda: {**plane(), "normal": np.zeros((H, W, 4))}, check=paper_everywhere),
    Case("checkerboard_coverage", "every other pixel covered: every tile covered, outlines everywhere they apply",
         lambda: {**plane(), "normal": np.where(checkerboard()[..., None], plane()["normal"], 0.0)},
         check=paper_where_not(checkerboard)),
    Case("depth_step", "a depth step through the view: a silhouette line on its near side",
         lambda: left(plane(), "depth", 2.0)),
]  # fmt: skip


def upload_ready(g: dict) -> dict:
    """What the G-buffer stores: the normal packed (and decoded, as the passes read it),
    derivatives in float16, the rest in float32."""
    return as_packed({
        "normal": g["normal"],
        "uv": g["uv"].astype(np.float32),
        "uv_deriv": g["uv_deriv"].astype(np.float16),
        "depth": g["depth"].astype(np.float32),
    })  # fmt: skip


def run_case(gpu, gbuffer: dict, lights: np.ndarray, style: HatchingStyle, fuse: bool = False):
    """The frame of a style on a stored G-buffer: (picture, renderer state for the twins)."""
    height, width = gbuffer["depth"].shape[:2]
    with Renderer((width, height), context=gpu, style=style, fuse_lighting=fuse) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(lights, (0.6, 0.4))
        picture = renderer.render()
        again = renderer.render()
        state = {
            "light": renderer.image_arrays("light") if not fuse else None,
            "tiles": (renderer.tiles.tiles("covered"), renderer.tiles.tiles("background")),
            "lighting": renderer.lighting,
            "pass": renderer.stroke_pass,
        }
        assert np.array_equal(picture, again), "the same frame twice differs"
    return picture, state


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_hard_case_through_every_pass(gpu, case):
    stored = upload_ready(case.gbuffer())
    lights = np.array(case.lights, dtype=np.float64).reshape(-1, 8)
    bare = dataclasses.replace(HatchingStyle(), **case.style)

    # Thresholding (lighting as a pass of its own, so its image can be compared too).
    picture, state = run_case(gpu, stored, lights, bare)
    assert state["tiles"] == classify_tiles(stored["normal"]), "classification differs from its twin"
    twin_light = light_image(stored, bare.ambient, state["lighting"])
    # Off the mesh the light image is never written (an all-background frame: all of it), so
    # it may hold any bits, signalling NaNs too: cast quietly, compare covered pixels only.
    with np.errstate(invalid="ignore"):
        gpu_light = state["light"].astype(np.float64)
    covered = stored["normal"][..., 3] > 0.5
    both_nan = np.isnan(gpu_light) & np.isnan(twin_light)
    assert np.array_equal(np.isnan(gpu_light[covered]), np.isnan(twin_light[covered])), "NaN where the twin has none"
    close = np.abs(gpu_light - twin_light) <= LIGHT_TOLERANCE
    assert np.all((close | both_nan)[covered]), "the light image differs from its twin"
    reference, _, margin = hatch(stored, state["pass"].texture, bare, state["lighting"], return_margin=True)
    check_exact(f"{case.name}/hatching", picture, reference, margin, case.max_ties)
    fused, _ = run_case(gpu, stored, lights, bare, fuse=True)
    assert np.array_equal(fused, picture), "fused lighting draws another picture"
    if case.check is not None:
        case.check(picture, gpu_light)

    # Stroke lookup.
    lookup_style = dataclasses.replace(PRESETS["ink"], outline=False, **case.style)
    lookup_picture, lookup_state = run_case(gpu, stored, lights, lookup_style)
    lookup_pass = lookup_state["pass"]
    reference, _, margin = lookup_hatch(
        stored, lookup_pass.texture, lookup_pass.singles, lookup_style, lookup_state["lighting"], return_margin=True
    )
    check_exact(f"{case.name}/lookup", lookup_picture, reference, margin, case.max_ties)

    # Outlines over the thresholding picture (the pass reads the 8-bit picture before it).
    lined_style = dataclasses.replace(bare, outline=True, outline_width=40.0)
    lined, lined_state = run_case(gpu, stored, lights, lined_style)
    reference, margin = outline(stored, picture / 255.0, lined_style, lined_state["lighting"], return_margin=True)
    check_exact(f"{case.name}/outline", lined, reference, margin, case.max_ties)
    assert np.isfinite(picture).all()


def test_an_empty_interval_is_refused_up_front():
    with pytest.raises(Exception, match="0 <= start < end <= 1"):
        HatchingStyle(applications=(Application(0.4, 0.4),))


# -- scenes through the raster pass ------------------------------------------------------------


def render_scene(gpu, mesh, camera: Camera | None, size=(64, 48)) -> tuple[np.ndarray, dict]:
    with Renderer(size, context=gpu, style=PRESETS["hatch"]) as renderer:
        renderer.set_mesh(mesh)
        if camera is not None:
            renderer.set_camera(camera)
        picture = renderer.render()
        assert np.array_equal(renderer.render(style=PRESETS["ink"]), renderer.render(style=PRESETS["ink"]))
        return picture, renderer.gbuffer_arrays()


def gbuffer_is_finite(g: dict) -> None:
    covered = g["normal"][..., 3] > 0.5
    for name in ("normal", "uv", "uv_deriv", "depth"):
        assert np.isfinite(g[name][covered].astype(np.float64)).all(), f"{name} has non-finite values on the mesh"


def test_the_near_plane_through_the_mesh(gpu):
    """The camera's near plane cuts the teapot: what is in front is clipped, the rest drawn."""
    near = 4.6
    picture, g = render_scene(gpu, None, Camera(eye=(0.0, 1.5, 6.0), target=(0.0, 1.5, 0.0), near=near))
    covered = g["normal"][..., 3] > 0.5
    whole, _ = render_scene(gpu, None, Camera(eye=(0.0, 1.5, 6.0), target=(0.0, 1.5, 0.0), near=0.1))
    assert 0 < covered.mean() < 1 and np.all(g["depth"][covered] >= near * 0.999)
    assert not np.array_equal(picture, whole)  # something was clipped
    gbuffer_is_finite(g)


def test_a_camera_inside_a_closed_mesh_sees_nothing_and_no_nan(gpu):
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=5.0)
    picture, g = render_scene(gpu, sphere, Camera(eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0)))
    assert not (g["normal"][..., 3] > 0.5).any() and np.all(
        picture == 255
    )  # back faces culled (docs/architecture.md, Meshes)


def test_slivers_and_edge_on_faces_stay_finite(gpu):
    sliver = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [0.5, 1e-6, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1]],
        faces=[[0, 1, 2], [3, 4, 5]],
        process=False,
    )
    edge_on = Camera(eye=(0.5, 0.4, 6.0), target=(0.5, 0.4, 0.0))
    _, g = render_scene(gpu, sliver, edge_on)
    gbuffer_is_finite(g)
    plane_mesh = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]], process=False)
    _, g = render_scene(gpu, plane_mesh, Camera(eye=(5.0, 0.3, 0.0), target=(0.0, 0.3, 0.0)))  # exactly edge-on
    gbuffer_is_finite(g)
