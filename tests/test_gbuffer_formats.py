"""The G-buffer's channel formats: what the raster pass stores, what the plan says it
allocates, and what the twins read back (the normal packed in two 16-bit values,
vkhatch/reference/packing.py, read back decoded in float64; UV derivatives as float16, UVs as
float32: tools/accuracy.py measured float32 normals and derivatives no more accurate)."""

from __future__ import annotations

import dataclasses

import numpy as np
from conftest import DATA
from reference_bounds import check_exact
from snapshot_scenes import BY_NAME, SNAPSHOT_STYLES, stored_material

from vkhatch import Scene, explain_scene, plan_scene
from vkhatch.gpu.memory import FORMATS
from vkhatch.graph.gbuffer import CHANNELS, LOCATIONS
from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.depth import depth_terms
from vkhatch.model.light import Lighting
from vkhatch.model.style import HatchingStyle
from vkhatch.model.tone import LUMINANCE
from vkhatch.plan.frame import explain, gbuffer_pixel_bytes, plan_frame
from vkhatch.reference.hatching import hatch
from vkhatch.reference.packing import (
    BACKGROUND,
    DEPTH_ERROR,
    NORMAL_ERROR,
    as_packed,
    pack_depth,
    pack_normal,
    unpack_depth,
    unpack_normal,
)
from vkhatch.rendering.renderer import Renderer

SIZE = (64, 48)


def test_the_channels_read_back_in_their_formats_and_match_the_twin(gpu):
    with Renderer(SIZE, context=gpu, style=HatchingStyle()) as renderer:
        renderer.set_mesh(None)
        picture = renderer.render()
        arrays = renderer.gbuffer_arrays()
        reference, _, margin = hatch(
            arrays, renderer.stroke_pass.texture, renderer.style, renderer.lighting, return_margin=True
        )
    assert arrays["normal"].dtype == np.float64 and arrays["uv_deriv"].dtype == np.float16
    assert arrays["uv"].dtype == np.float32
    covered = arrays["normal"][..., 3] > 0.5
    normal = arrays["normal"][covered, :3]
    assert np.abs(np.linalg.norm(normal, axis=1) - 1).max() < 1e-12  # decoded in float64: unit
    # Coverage: exactly where the depth channel has a surface (0 = background).
    assert covered.any() and np.array_equal(covered, arrays["depth"][..., 0] > 0)
    check_exact("teapot", picture, reference, margin)


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0))


def test_the_packed_normal_keeps_every_direction_within_its_bound():
    """The float64 packing: every unit vector (both hemispheres, the folds and the poles) comes
    back within NORMAL_ERROR radians; no normal packs to the background's value."""
    rng = np.random.default_rng(7)
    n = rng.normal(size=(200_000, 3))
    special = [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, -1, 0), (1, 1, 0), (-1, 0, -1e-9), (1e-9, 1e-9, -1)]
    n = np.concatenate([n, np.array(special, dtype=np.float64)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    normal = np.concatenate([n, np.ones((len(n), 1))], axis=1)[None]
    packed = pack_normal(normal)
    assert not np.any(np.all(packed == BACKGROUND, axis=-1))
    decoded = unpack_normal(packed)
    assert np.all(decoded[..., 3] == 1.0)
    error = _angles(decoded[0, :, :3], n)
    print(f"packed normal: largest error {error.max():.3g} rad (bound {NORMAL_ERROR:g})")
    assert error.max() < NORMAL_ERROR
    background = unpack_normal(pack_normal(np.zeros((1, 3, 4))))
    assert np.array_equal(background, np.zeros((1, 3, 4)))


def test_a_broken_packing_twin_fails_the_bound():
    """The bound above can fail: a decoding that forgets the fold of the far hemisphere, or
    one off by a single 16-bit step, is refused by it."""
    rng = np.random.default_rng(11)
    n = rng.normal(size=(20_000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    packed = pack_normal(np.concatenate([n, np.ones((len(n), 1))], axis=1)[None])
    e = packed[0].astype(np.float64) / 32767 * 2.0
    unfolded = np.concatenate([e, (1.0 - np.abs(e).sum(axis=1))[:, None]], axis=1)
    assert _angles(unfolded, n).max() > NORMAL_ERROR
    off_by_one = unpack_normal(packed + np.array([1, 0], np.int16))[0, :, :3]
    assert _angles(off_by_one, n).max() > NORMAL_ERROR


def test_the_raster_pass_packs_normals_as_the_twin_decodes_them(gpu):
    """The GPU's packed teapot normals, decoded by the twin, against the stored G-buffer's
    (rasterized before the packing, float16): within the packing's and float16's error on
    99.9 % of the pixels both cover, none off by more than a degree (silhouettes: drivers)."""
    scene = BY_NAME["teapot"]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    with Renderer(scene.size, context=gpu, extra_channels=("depth",)) as renderer:
        mesh = scene.load()
        renderer.set_mesh(mesh)
        renderer.set_camera(scene.camera(mesh))
        renderer.render()
        arrays = renderer.gbuffer_arrays()
        raw = renderer.gbuffer.download_stored("normal")
    assert raw.dtype == np.int16 and raw.shape[-1] == 2
    covered = arrays["normal"][..., 3] > 0.5
    assert np.all(raw[~covered] == BACKGROUND) and np.all(np.abs(raw[covered]).max(axis=-1) <= 32767 // 2 + 1)
    both = covered & (stored["normal"][..., 3] > 0.5)
    error = _angles(arrays["normal"][both, :3], stored["normal"][both, :3].astype(np.float64))
    float16 = 2.0**-10  # radians: the stored float16 normal's rounding, generously
    print(f"teapot: packed vs stored normals, 99.9 % within {np.quantile(error, 0.999):.3g} rad")
    assert np.quantile(error, 0.999) < NORMAL_ERROR + float16 and error.max() < np.radians(1.0)
    # The packed value round-trips through the twin's decoding and packing.
    assert np.abs(pack_normal(arrays["normal"]).astype(int) - raw).max() <= 1


def test_the_plan_shows_each_channel_s_format_and_bytes():
    """explain and explain_scene list every channel with its format and bytes."""
    style = HatchingStyle()
    every = explain(plan_frame(style), style, (64, 48))
    rows = {r.name: r for r in every if r.kind == "channel"}
    assert rows["normal"].detail == "G-buffer rg16snorm" and rows["normal"].bytes == 64 * 48 * 4
    assert rows["uv_deriv"].detail == "G-buffer rgba16f" and rows["uv"].detail == "G-buffer rg32f"
    assert all(row.detail == f"G-buffer {CHANNELS[name].format}" for name, row in rows.items())
    scene_rows = {r.name: r for r in explain_scene(plan_scene(Scene.single(load_mesh(None)), (64, 48)))}
    assert scene_rows["normal"].bytes == rows["normal"].bytes
    # The depth channel is the raster's depth buffer (reversed-Z D32): counted once, in its row.
    depth_row = next(r for r in every if r.name == "depth buffer")
    per_pixel = gbuffer_pixel_bytes(rows)
    assert rows["depth"].detail == "G-buffer d32" and rows["depth"].bytes == 64 * 48 * 4
    assert depth_row.bytes == 0 and f"{per_pixel} bytes per pixel" in depth_row.detail
    assert per_pixel == sum(r.bytes for r in rows.values()) // (64 * 48) == 24  # issue 22's goal
    # Without a depth channel the raster still has its own depth buffer.
    assert gbuffer_pixel_bytes(("normal", "uv")) == 4 + 4 + 8


def test_every_channel_set_fits_lavapipe_s_attachments():
    """All channels together: at most 7 colour attachments (lavapipe has 8), one per location;
    the depth channel is the depth attachment, no colour one."""
    assert CHANNELS["depth"].location is None
    attached = [c.location for c in CHANNELS.values() if c.location is not None]
    assert LOCATIONS == len(attached) == len(set(attached)) == len(CHANNELS) - 1 <= 7
    assert all(c.format in FORMATS for c in CHANNELS.values())


def test_what_the_packing_costs_the_twin_s_picture(gpu):
    """The float64 twin on a stored G-buffer as rasterized before the packing (float16 normals)
    against the same G-buffer with its normal packed: the packing's cost in the picture, on
    the snapshot scene it moves most (measured 2026-12-23: 0.076 % of pixels more than one
    8-bit level apart, luminance MAE 1.5e-4; docs/accuracy.md)."""
    scene = BY_NAME["teapot_side"]
    with np.load(DATA / f"gbuffer_{scene.name}.npz") as data:
        raw = {name: data[name] for name in data.files}
    assert raw["normal"].dtype == np.float16  # the stored file holds the channel as it was
    style = dataclasses.replace(SNAPSHOT_STYLES[scene.name]["highlights"], outline=False)
    lighting = Lighting(raw["lights"], stored_material(raw), tuple(raw["view_tan"]))
    with Renderer(scene.size, context=gpu, style=style) as renderer:
        texture = renderer.stroke_pass.texture
    before, after = hatch(raw, texture, style, lighting), hatch(as_packed(raw), texture, style, lighting)
    apart = np.abs(np.round(before * 255) - np.round(after * 255)).max(axis=2) > 1
    mae = np.mean(np.abs((before - after)[..., :3] @ LUMINANCE))
    print(f"packing: {apart.mean():.3%} of pixels more than one level apart, luminance MAE {mae:.2g}")
    assert 0 < apart.mean() < 0.0025 and mae < 5e-4


def test_the_depth_reconstruction_matches_the_interpolated_linear_depth(gpu):
    """The depth channel is the raster's reversed-Z D32 attachment: read back as linear depth,
    it is within DEPTH_ERROR (relative) of the linear depth the raster interpolated before
    (the stored G-buffer's r32f channel, same camera); read with a far plane 1 % off, it is not."""
    scene = BY_NAME["teapot_side"]  # the nearest near plane of the stored scenes: the largest error
    with np.load(DATA / f"gbuffer_{scene.name}.npz") as data:
        stored = data["depth"][..., 0].astype(np.float64)
    mesh = scene.load()
    camera = scene.camera(mesh)
    with Renderer(scene.size, context=gpu, style=HatchingStyle()) as renderer:
        renderer.set_mesh(mesh)
        renderer.set_camera(camera)
        renderer.render()
        depth = renderer.gbuffer_arrays()["depth"][..., 0].astype(np.float64)
        raw = renderer.gbuffer.download_stored("depth")[..., 0]
        assert renderer.gbuffer.depth_terms == depth_terms(camera.near, camera.far)
    both = (depth > 0) & (stored > 0)
    assert np.mean((depth > 0) != (stored > 0)) < 0.005 and both.sum() > 10_000  # coverage: along silhouettes
    assert np.all(raw[~(depth > 0)] == 0.0) and np.all((raw[both] > 0) & (raw[both] < 1))  # reversed: 0 = background
    error = np.abs(depth[both] / stored[both] - 1)
    print(
        f"reconstructed depth: relative error at most {error.max():.2g}, 99.9 % within {np.quantile(error, 0.999):.2g}"
    )
    assert error.max() < DEPTH_ERROR
    broken = unpack_depth(raw, depth_terms(camera.near, camera.far * 1.01))
    assert np.abs(broken[both] / stored[both] - 1).max() > 10 * DEPTH_ERROR


def test_the_depth_packing_round_trips_what_stored_g_buffers_hold():
    """Linear depth packed as the D32 value and read back: 0 stays 0 (the background), +inf
    and negative depths read +inf, NaN stays NaN, and depths from the near plane to ten times
    the far one come back within 1e-6 (relative)."""
    terms = depth_terms(0.1, 100.0)
    special = unpack_depth(pack_depth(np.array([0.0, np.inf, -2.0, -np.inf, np.nan]), terms), terms)
    assert special[0] == 0.0 and np.all(special[1:4] == np.inf) and np.isnan(special[4])
    depth = np.geomspace(0.1, 1000.0, 10_001)
    back = unpack_depth(pack_depth(depth, terms), terms)
    assert np.abs(back / depth - 1).max() < 1e-6
    assert np.all(pack_depth(depth[depth > 100.0], terms) < 0)  # beyond the far plane: below 0, still read back
