"""The frame graph: passes plug in through one interface, run only over the tiles that need
them, and every pass's shader sees exactly the interface the Python declarations give."""

from __future__ import annotations

import dataclasses
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from conftest import DATA
from snapshot_scenes import BY_NAME, use_stored

from vkhatch.errors import DeviceError
from vkhatch.gpu.std140 import layout_of, uniform
from vkhatch.graph.frame_graph import order_passes
from vkhatch.graph.pass_interface import OUTPUT, ComputePass, FrameInputs, ImageSlot
from vkhatch.graph.registry import register_pass, registered_passes, unregister_pass
from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.model.effects import NO_SURFACE
from vkhatch.model.style import HatchingStyle
from vkhatch.reference.lighting import light_image
from vkhatch.reference.tiles import classify_tiles, tile_mask
from vkhatch.rendering.renderer import Renderer
from vkhatch.rendering.shader_interface import pass_header

ROOT = Path(__file__).resolve().parents[1]
GLSLANG = shutil.which("glslangValidator")
needs_glslang = pytest.mark.skipif(GLSLANG is None, reason="glslangValidator not installed")
LIGHT_TOLERANCE = 1e-5  # float32 lighting (pow, inversesqrt) against the float64 twin; decisions use 1e-4


def flat_gbuffer(width: int, height: int, covered: np.ndarray) -> dict[str, np.ndarray]:
    """A camera-facing plane where `covered` is True, background elsewhere."""
    normal = np.zeros((height, width, 4), np.float32)
    normal[covered] = (0.0, 0.0, 1.0, 1.0)
    ys, xs = np.mgrid[0:height, 0:width]
    uv = np.stack([xs / 97.0, ys / 89.0], axis=-1).astype(np.float32)
    deriv = np.zeros((height, width, 4), np.float32)
    deriv[..., 0], deriv[..., 3] = 1 / 97.0, 1 / 89.0
    depth = np.where(covered, 3.0, 0.0).astype(np.float32)[..., None]
    return {"normal": normal, "uv": uv, "uv_deriv": deriv, "depth": depth}


GRAZING = np.array([[0.0, 0.6, 0.8, 0.8, 0, 0, 0, 0]])


# -- a pass added without touching the renderer ----------------------------------------------


@dataclass(frozen=True)
class TintParams:
    tint: tuple = uniform("vec3", (1.0, 1.0, 1.0))


TINT_SOURCE = """#version 450
#extension GL_GOOGLE_include_directive : require
// A test-only post effect: multiplies the picture by a colour, in place, over the covered tiles.
#include "generated/tint.glsl"
void main() {
    ivec2 pixel = pass_pixel();
    if (any(greaterThanEqual(pixel, imageSize(color_image)))) return;
    vec4 c = imageLoad(color_image, pixel);
    imageStore(color_image, pixel, vec4(c.rgb * params.tint, 1.0));
}
"""


@pytest.fixture
def tint_pass(tmp_path):
    """Its own shader (compiled here), its own declarations, registered: nothing else."""

    class TintPass(ComputePass):
        name = "test_tint"
        shader = str(tmp_path / "tint")
        images = (ImageSlot(OUTPUT, "rgba8", "read_write"),)
        Params = TintParams
        twin = "tests.test_graph:tint_twin"

        def params(self, frame: FrameInputs) -> TintParams:
            return TintParams(tint=(1.0, 0.5, 0.25))

    generated = tmp_path / "generated"
    generated.mkdir()
    shutil.copy(ROOT / "glsl" / "generated" / "constants.glsl", generated)
    (generated / "tint.glsl").write_text(pass_header(TintPass))
    (tmp_path / "tint.comp").write_text(TINT_SOURCE)
    subprocess.run(
        [GLSLANG, "-V", "--target-env", "vulkan1.2", "-I" + str(tmp_path), "-o", str(tmp_path / "tint.comp.spv"),
         str(tmp_path / "tint.comp")],
        check=True, capture_output=True,
    )  # fmt: skip
    register_pass(TintPass)
    yield TintPass
    unregister_pass(TintPass.name)


def tint_twin(picture: np.ndarray, covered_tiles: np.ndarray) -> np.ndarray:
    out = picture.astype(np.float64) / 255.0
    out[covered_tiles] *= (1.0, 0.5, 0.25)
    return out


@needs_glslang
def test_a_pass_plugs_in_without_touching_the_renderer(gpu, tint_pass):
    with Renderer((96, 64), context=gpu) as plain, Renderer((96, 64), context=gpu, effects=[tint_pass.name]) as tinted:
        for renderer in (plain, tinted):
            renderer.set_mesh(None)
        before, after = plain.render(), tinted.render()
        order = [p.name for p in tinted.passes]
        covered = tile_mask(tinted.tiles.tiles("covered"), 96, 64)
        assert tinted.timings_ms[tint_pass.name] >= 0.0
        assert tinted.dispatched[tint_pass.name] == tinted.dispatched["hatching"] == len(tinted.tiles.tiles("covered"))
    assert order.index(tint_pass.name) > order.index("hatching") > order.index("paper")
    expected = tint_twin(before, covered)
    assert np.abs(after.astype(np.float64) / 255.0 - expected).max() <= 1.5 / 255
    assert np.array_equal(after[~covered], before[~covered])  # background tiles untouched
    assert (after[covered] != before[covered]).any()


# -- tiles ------------------------------------------------------------------------------------


def test_each_pass_runs_over_the_covered_tiles_only_and_the_picture_is_unchanged(gpu):
    """A disc over about 10 % of the frame dispatches about 10 % of the tiles, exactly the
    tiles the twin classifies as covered; dispatching the full screen gives the same picture."""
    width, height = 320, 240
    ys, xs = np.mgrid[0:height, 0:width]
    disc = (xs - 150.5) ** 2 + (ys - 100.5) ** 2 < 49.0**2  # 9.8 % of the pixels
    gbuffer = flat_gbuffer(width, height, disc)
    covered, background = classify_tiles(gbuffer["normal"])
    with Renderer((width, height), context=gpu) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.set_view_lighting(GRAZING)
        tiled = renderer.render()
        assert renderer.tiles.tiles("covered") == covered and renderer.tiles.tiles("background") == background
        fraction = renderer.dispatched["hatching"] / renderer.tiles.total
        renderer.stroke_pass.tiles = "all"  # the same pass over the whole screen
        renderer.graph.build(renderer.passes)
        full = renderer.render()
        assert renderer.dispatched["hatching"] == renderer.tiles.total
    assert renderer.dispatched["paper"] == 0  # the paper is a clear, not a dispatch
    assert abs(fraction - disc.mean()) < 0.03 and len(covered) == round(fraction * len(covered | background))
    assert np.array_equal(tiled, full)


@pytest.mark.parametrize("size", [(1, 1), (9, 7), (33, 17), (8, 16)])
def test_classification_matches_its_twin_on_sizes_off_the_tile_grid(gpu, size):
    width, height = size
    rng = np.random.default_rng(width * 100 + height)
    covered = rng.random((height, width)) < 0.15
    gbuffer = flat_gbuffer(width, height, covered)
    with Renderer(size, context=gpu) as renderer:
        renderer.load_gbuffer(gbuffer)
        renderer.render()
        assert (renderer.tiles.tiles("covered"), renderer.tiles.tiles("background")) == classify_tiles(
            gbuffer["normal"]
        )


def test_an_empty_view_dispatches_no_effect_workgroup(gpu):
    gbuffer = flat_gbuffer(64, 48, np.zeros((48, 64), bool))
    style = HatchingStyle(paper=(0.9, 0.8, 0.7))
    with Renderer((64, 48), context=gpu, style=style) as renderer:
        renderer.load_gbuffer(gbuffer)
        picture = renderer.render()
        assert renderer.dispatched == {"paper": 0, "hatching": 0}
    assert np.all(picture == np.round(np.array(style.paper) * 255))


def test_classification_runs_after_rasterization_not_per_frame(gpu):
    with Renderer((64, 48), context=gpu) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        assert "classify" in renderer.timings_ms
        renderer.render(light=(1, 0, 1))
        assert "classify" not in renderer.timings_ms and "raster" not in renderer.timings_ms


# -- lighting as a node -------------------------------------------------------------------------


def lighting_mismatch(gpu_light: np.ndarray, twin: np.ndarray, covered: np.ndarray) -> float:
    """Largest difference over the mesh pixels (intensity and highlight)."""
    return float(np.abs(gpu_light[covered] - twin[covered]).max())


@pytest.mark.parametrize("scene_name", ["teapot", "teapot_side"])
def test_the_lighting_pass_matches_its_twin(gpu, scene_name):
    scene = BY_NAME[scene_name]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    style = HatchingStyle(ambient=0.15)
    with Renderer(scene.size, context=gpu, style=style, fuse_lighting=False) as renderer:
        use_stored(renderer, stored)
        renderer.render()
        assert [p.name for p in renderer.passes] == ["paper", "lighting", "hatching"]
        with np.errstate(invalid="ignore"):  # background tiles are never written: any bits, NaNs too
            gpu_light = renderer.image_arrays("light").astype(np.float64)
        lighting = renderer.lighting
    covered = stored["normal"][..., 3] > 0.5
    twin = light_image(stored, style.ambient, lighting)
    assert lighting_mismatch(gpu_light, twin, covered) <= LIGHT_TOLERANCE
    in_covered_tiles = tile_mask(classify_tiles(stored["normal"])[0], *scene.size)
    assert np.all(gpu_light[in_covered_tiles & ~covered, 0] == NO_SURFACE)
    # The comparison can fail: a twin with the ambient off by 1/1000 is caught.
    broken = light_image(stored, style.ambient + 1e-3, lighting)
    assert lighting_mismatch(gpu_light, broken, covered) > LIGHT_TOLERANCE


@pytest.mark.parametrize("style_name", ["hatch", "ink"])
def test_fused_and_separate_lighting_draw_the_same_picture(gpu, style_name):
    from vkhatch.model.presets import PRESETS

    scene = BY_NAME["teapot_side"]
    stored = load_gbuffer(DATA / f"gbuffer_{scene.name}.npz")
    style = dataclasses.replace(PRESETS[style_name], light_strokes=True)
    pictures = []
    for fused in (True, False):
        with Renderer(scene.size, context=gpu, style=style, fuse_lighting=fused) as renderer:
            use_stored(renderer, stored)
            pictures.append(renderer.render())
            assert ("lighting" in [p.name for p in renderer.passes]) is not fused
    off = np.abs(pictures[0].astype(int) - pictures[1]).max(axis=-1) > 1
    assert off.mean() <= 0.001  # a flipped threshold comparison at most, where float32 ties


# -- ordering -----------------------------------------------------------------------------------


class FakePass(ComputePass):
    def __init__(self, name, reads=(), writes=(), order=0):
        self.name, self._reads, self._writes, self.order = name, reads, writes, order

    def reads(self):
        return self._reads

    def writes(self):
        return self._writes


def test_passes_are_ordered_by_their_reads_and_writes_and_unread_ones_dropped():
    paper = FakePass("paper", writes=(OUTPUT,), order=-1)
    light = FakePass("lighting", reads=("normal",), writes=("light",))
    hatch = FakePass("hatch", reads=("light",), writes=(OUTPUT,))
    outline = FakePass("outline", reads=(OUTPUT,), writes=(OUTPUT,), order=2)
    grain = FakePass("grain", reads=(OUTPUT,), writes=(OUTPUT,), order=1)
    unused = FakePass("unused", reads=("normal",), writes=("nobody_reads_this",))
    ordered = order_passes([outline, hatch, grain, unused, light, paper])
    assert [p.name for p in ordered] == ["paper", "lighting", "hatch", "grain", "outline"]
    with pytest.raises(DeviceError, match="cycle"):
        order_passes([FakePass("a", reads=("x",), writes=("y", OUTPUT)), FakePass("b", reads=("y",), writes=("x",))])


def test_a_pass_reading_what_no_pass_writes_is_refused(gpu):
    with Renderer((16, 16), context=gpu, fuse_lighting=False) as renderer:
        hatching = renderer.stroke_pass
        with pytest.raises(DeviceError, match="reads 'light', an image no pass writes"):
            renderer.graph.build([hatching])


def test_every_pass_gets_timed_with_no_limit_on_their_number(gpu):
    with Renderer((32, 32), context=gpu, fuse_lighting=False) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        assert set(renderer.timings_ms) >= {"paper", "lighting", "hatching", "readback", "raster", "classify"}
        assert renderer.graph.queries.count == 2 * len(renderer.graph.nodes) + 2


# -- one source of truth for the shader interface ---------------------------------------------


@needs_glslang
@pytest.mark.parametrize("name", [n for n, c in registered_passes(builtin_only=True).items() if c.kind == "compute"])
def test_the_shader_sees_the_declared_bindings_and_offsets(name, tmp_path):
    """glslang's reflection of the compiled shader agrees with the Python declarations."""
    cls = registered_passes()[name]
    source = ROOT / "glsl" / f"{cls.shader}.comp"
    out = subprocess.run(
        [GLSLANG, "-V", "-q", "--target-env", "vulkan1.2", "-I" + str(ROOT / "glsl"), "-o", str(tmp_path / "x.spv"),
         str(source)],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    bindings = {m[0]: int(m[1]) for m in re.findall(r"^(\w+): offset -1, .*?binding (-?\d+)", out, re.M)}
    declared = cls.bindings()
    identifiers = {"TileList": "tiles", "Params": "params"}  # GLSL block names of the generated blocks
    for n in declared:
        identifiers |= {n: n, f"{n}_image": n, "".join(part.capitalize() for part in n.split("_")): n}
    assert bindings, out
    for resource, binding in bindings.items():
        key = identifiers[resource]
        assert binding == declared[key], f"{name}: {resource} at binding {binding}, declared {declared[key]}"
    if cls.Params is not None:
        offsets = {m.name: m.offset for m in layout_of(cls.Params).members}
        seen = dict(re.findall(r"^Params\.(\w+): offset (\d+)", out, re.M))
        assert seen and all(int(offset) == offsets[member] for member, offset in seen.items()), seen


@needs_glslang
def test_the_raster_shaders_see_the_declared_camera_block(tmp_path):
    from vkhatch.rendering.raster import CAMERA_BINDING, CameraParams

    out = subprocess.run(
        [GLSLANG, "-V", "-q", "--target-env", "vulkan1.2", "-I" + str(ROOT / "glsl"), "-o", str(tmp_path / "x.spv"),
         str(ROOT / "glsl" / "gbuffer.vert")],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    seen = dict(re.findall(r"^Camera\.(\w+): offset (\d+)", out, re.M))
    offsets = {m.name: m.offset for m in layout_of(CameraParams).members}
    assert seen and all(int(offset) == offsets[name] for name, offset in seen.items()), seen
    assert re.search(rf"^Camera: offset -1, type ffffffff, .*?binding {CAMERA_BINDING}\b", out, re.M)
