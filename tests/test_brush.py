"""Uni-coloured strokes (glsl/brush.comp; the seed's "Stroke Colors & Pointillism") against
their twin (vkhatch/reference/brush.py), and what they must be: one colour per stroke while
the base colour varies under it, every anchor inside its own stroke, the seed's offset
formula as written (with scale != 1), stroke counts that follow `scale`, mip levels
generated rather than filtered, and style changes that re-run compute passes only."""

from __future__ import annotations

import dataclasses

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from cli_harness import run_in_process
from reference_bounds import check_exact

from vkhatch.data.painted import painted_texture
from vkhatch.errors import DeviceError, InputError
from vkhatch.io.builtin_meshes import painted_sphere, painted_teapot
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.style_file import load_style_file
from vkhatch.model.camera import Camera
from vkhatch.model.presets import PRESETS, with_brush_text
from vkhatch.model.style import BrushStyle, HatchingStyle
from vkhatch.passes.brush import brush_texture_for
from vkhatch.plan.frame import explain, plan_frame
from vkhatch.reference.brush import TIE, brush, brush_lookup, mesh_color
from vkhatch.rendering.renderer import Renderer
from vkhatch.textures import brushes as brush_shapes
from vkhatch.textures.brush_texture import _make_cached, make_brush_texture

LIGHT = (-0.6, 0.8, 0.7)
HEAD_ON = Camera(eye=(0.0, 0.0, 2.0), target=(0.0, 0.0, 0.0))  # a quad of side 2 fills the view
STYLES = {
    "pointillism": PRESETS["pointillism"],
    "mosaic": PRESETS["mosaic"],
    "oil": PRESETS["oil"],
    "word": with_brush_text(PRESETS["pointillism"], "vkhatch"),
}


def brush_style(style: HatchingStyle | str = "pointillism", **changes) -> HatchingStyle:
    style = STYLES[style] if isinstance(style, str) else style
    return dataclasses.replace(style, brush=dataclasses.replace(style.brush, **changes))


def quad(texture: np.ndarray | None = None, colors=None, cells: int = 16):
    """A square of side 2 in the xy plane, facing +z: UVs (x + 1, y + 1), so 2 UV units
    across; with `colors(x, y)` vertex colours instead (and the box-projection UVs, the same)."""
    ticks = np.linspace(-1.0, 1.0, cells + 1)
    x, y = np.meshgrid(ticks, ticks)
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    index = np.arange(vertices.shape[0]).reshape(cells + 1, cells + 1)
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]
    faces = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    if colors is not None:
        rgb = np.clip(colors(vertices[:, 0], vertices[:, 1]), 0, 1)
        mesh.visual.vertex_colors = np.c_[np.round(rgb * 255), np.full(len(rgb), 255)].astype(np.uint8)
    else:
        mesh.visual = trimesh.visual.TextureVisuals(uv=vertices[:, :2] + 1.0)
    data = load_mesh(mesh)
    return dataclasses.replace(data, texture=texture) if texture is not None else data


def rainbow(x, y):
    return np.stack([0.5 + 0.5 * np.sin(3 * x), 0.5 + 0.5 * np.sin(2.5 * y + 1), 0.5 + 0.4 * np.cos(2 * (x + y))], 1)


def render(gpu, mesh, style, size=(160, 160), camera=None, light=LIGHT):
    """(picture, G-buffer, brush texture, lighting) of one frame."""
    with Renderer(size, context=gpu, style=style) as renderer:
        renderer.set_mesh(mesh)
        if camera is not None:
            renderer.set_camera(camera)
        picture = renderer.render(light=light)
        texture = next(p for p in renderer.passes if p.name == "brush").texture
        return picture, renderer.gbuffer_arrays(), texture, renderer.lighting


def paper(style, picture):
    return np.broadcast_to(np.asarray(style.paper, np.float64), picture.shape)


def strokes_of(strokes: dict, margin: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """(pixel mask, stroke index per masked pixel, stroke count): painted pixels away from
    any tie, grouped by stroke on the surface (its id and the texture repeat of its anchor)."""
    mask = (strokes["id"] >= 0) & (margin >= TIE)
    keys = np.stack([strokes["id"][mask], strokes["tile"][mask][:, 0], strokes["tile"][mask][:, 1]], axis=1)
    _, index = np.unique(keys, axis=0, return_inverse=True)
    index = index.ravel()
    return mask, index, int(index.max()) + 1 if len(index) else 0


def spread(values: np.ndarray, index: np.ndarray, count: int) -> np.ndarray:
    """Per stroke, the largest max - min over the channels of `values` (N, 3)."""
    high = np.full((count, values.shape[1]), -np.inf)
    low = np.full((count, values.shape[1]), np.inf)
    np.maximum.at(high, index, values)
    np.minimum.at(low, index, values)
    return (high - low).max(axis=1)


# -- the offset brush textures ----------------------------------------------------------------


@pytest.mark.parametrize("name", list(STYLES))
def test_every_anchor_lies_inside_its_own_stroke_and_every_offset_points_to_it(name):
    """On every level: the anchor's texel belongs to the stroke, and every texel of the stroke
    decodes (centre + (RG - 0.5) * offset_scale) to exactly its anchor: levels are generated."""
    texture = brush_texture_for(STYLES[name])
    assert texture.stroke_count > 50
    for level, ids in enumerate(texture.ids):
        s = ids.shape[0]
        present = np.unique(ids[ids >= 0])
        if level == 0:
            assert len(present) == texture.stroke_count  # every stroke kept at level 0 got its anchor
        anchor_texels = np.floor(texture.anchors[present] * s).astype(int)
        assert np.array_equal(ids[anchor_texels[:, 1], anchor_texels[:, 0]], present)
        decoded = texture.decoded_anchors(level)[ids >= 0]
        error = np.abs(decoded - texture.anchors[ids[ids >= 0]])
        error = np.minimum(error, 1.0 - error)  # wrapping
        assert error.max() * texture.size < 1e-3  # within a thousandth of a level-0 texel


def test_mip_levels_are_generated_because_filtered_offsets_are_wrong():
    """A box-filtered level (the mean of 2x2 texels) mixes strokes' offsets at their borders:
    there the offsets point to neither anchor. The generated levels have no such texel."""
    texture = brush_texture_for(STYLES["pointillism"])
    fine = texture.levels[0].astype(np.float64)
    s = fine.shape[0] // 2
    filtered = fine.reshape(s, 2, s, 2, 4).mean(axis=(1, 3))
    ids = texture.ids[0].reshape(s, 2, s, 2).transpose(0, 2, 1, 3).reshape(s, s, 4)
    mixed = (ids.min(axis=-1) >= 0) & (ids.min(axis=-1) != ids.max(axis=-1))  # two strokes, no gap
    ys, xs = np.mgrid[0:s, 0:s]
    centre = np.stack([(xs + 0.5) / s, (ys + 0.5) / s], axis=-1)
    decoded = centre + (filtered[..., :2] - 0.5) * np.asarray(texture.offset_scale)
    anchors = texture.anchors[ids]  # (s, s, 4, 2): the four strokes' anchors
    miss = np.abs(decoded[..., None, :] - anchors)
    miss = np.minimum(miss, 1.0 - miss).max(axis=-1).min(axis=-1) * texture.size  # level-0 texels
    assert mixed.sum() > 100
    assert np.median(miss[mixed]) > 2.0  # filtered: off every anchor by texels
    generated = texture.decoded_anchors(1)[texture.ids[1] >= 0]
    error = np.abs(generated - texture.anchors[texture.ids[1][texture.ids[1] >= 0]])
    assert np.minimum(error, 1.0 - error).max() * texture.size < 1e-3


@pytest.mark.parametrize("name", ["pointillism", "oil"])
def test_smaller_brushes_use_a_smaller_interval_of_offsets(name):
    """A stroke of relative size s keeps |RG - 0.5| <= s / 2 (level 0): the seed's rule for
    brushes of different sizes in one texture; the largest brushes use nearly all of [0, 1]."""
    texture = brush_texture_for(STYLES[name])
    ids, texels = texture.ids[0], texture.levels[0].astype(np.float64)
    mask = ids >= 0
    reach = np.zeros(texture.stroke_count)
    np.maximum.at(reach, ids[mask], np.abs(texels[mask][:, :2] - 0.5).max(axis=1))
    assert np.all(reach <= texture.sizes / 2 + 1e-6)
    sizes = sorted(set(texture.sizes))
    assert len(sizes) >= 2
    for s in sizes:
        assert reach[texture.sizes == s].max() > 0.8 * s / 2  # each size fills its own interval (to a texel)
    # Coarser levels: the anchor's texel may reach half a texel farther.
    for level in range(1, len(texture.levels)):
        ids_l, texels_l = texture.ids[level], texture.levels[level].astype(np.float64)
        m = ids_l >= 0
        slack = 0.5 / (ids_l.shape[0] * min(texture.offset_scale))
        assert np.all(np.abs(texels_l[m][:, :2] - 0.5).max(axis=1) <= texture.sizes[ids_l[m]] / 2 + slack + 1e-6)


@pytest.mark.parametrize("name", list(STYLES))
def test_thresholds_are_the_strokes_priorities_and_the_mask_is_the_strokes(name):
    texture = brush_texture_for(STYLES[name])
    thresholds = texture.thresholds
    assert thresholds[0] == 1.0 and np.all(np.diff(thresholds) < 0) and thresholds[-1] > 0
    for ids, texels in zip(texture.ids, texture.levels, strict=True):
        assert np.array_equal(texels[..., 3] > 0.5, ids >= 0)
        np.testing.assert_allclose(texels[ids >= 0][:, 2], thresholds[ids[ids >= 0]], atol=1e-7)


def test_the_brush_texture_is_deterministic_from_its_seed():
    args = dict(shapes=("dot", "daub"), sizes=(1.0, 0.5), offset_scale=(0.1, 0.1), size=128, n_levels=3)
    first = make_brush_texture(**args, seed=5)
    _make_cached.cache_clear()
    again = make_brush_texture(**args, seed=5)
    assert first is not again
    for a, b in zip(first.levels + first.ids, again.levels + again.ids, strict=True):
        assert np.array_equal(a, b)
    other = make_brush_texture(**args, seed=6)
    assert not np.array_equal(first.ids[0], other.ids[0])


@pytest.mark.parametrize("scale", [1.0, 3.0])
def test_the_offsets_are_the_seed_formula_as_written(scale):
    """offset = (offset_texture(Tex * scale).xy - 0.5) * offset_scale / scale: exactly the
    texel's value at texel centres; continued linearly inside the stroke elsewhere, so that
    newTex lands on the anchor (in Tex units: (repeat + anchor) / scale) from any point."""
    texture = brush_texture_for(STYLES["pointillism"])
    os_ = np.asarray(texture.offset_scale)
    rng = np.random.default_rng(3)
    ids, texels = texture.ids[0], texture.levels[0].astype(np.float64)
    ty, tx = np.nonzero(ids >= 0)
    pick = rng.choice(len(tx), 400, replace=False)
    tx, ty = tx[pick], ty[pick]
    repeat = rng.integers(-3, 4, (400, 2))
    flat = np.zeros((400, 4))  # derivatives of zero: the level of detail is level 0
    centres = (np.stack([tx, ty], 1) + 0.5) / texture.size
    uv = (repeat + centres) / scale
    offset = brush_lookup(texture, uv, flat, scale)["offset"]
    np.testing.assert_allclose(offset, (texels[ty, tx, :2] - 0.5) * os_ / scale, rtol=0, atol=1e-12)  # exactly
    # Anywhere inside the texel: newTex is the stroke's anchor.
    inside = (np.stack([tx, ty], 1) + rng.random((400, 2))) / texture.size
    uv = (repeat + inside) / scale
    new_tex = uv + brush_lookup(texture, uv, flat, scale)["offset"]
    landed = new_tex * scale - repeat - texture.anchors[ids[ty, tx]]  # a stroke may wrap into the next repeat
    np.testing.assert_allclose(landed - np.round(landed), 0.0, rtol=0, atol=1e-7)  # float32 texels
    # The same point of the texture at another scale: the offset divides by the scale.
    at_one = brush_lookup(texture, uv * scale, flat, 1.0)["offset"]
    np.testing.assert_allclose(at_one / scale, new_tex - uv, rtol=0, atol=1e-12)


def test_the_word_brush_is_the_word():
    mask = brush_shapes.text_mask("vkhatch")
    from scipy import ndimage

    assert mask.shape[1] > 3 * mask.shape[0]  # a word: wide
    assert ndimage.label(mask)[1] >= 6  # its letters (k, h, t, c, h and a; the v's arms may join)
    word = brush_shapes.brush("text:vkhatch")
    assert word.mask[word.anchor[1], word.anchor[0]]  # the anchor paints, even between letters


def test_the_word_brush_falls_back_to_pillows_bitmap_font(monkeypatch):
    from PIL import ImageFont

    original = ImageFont.load_default

    def no_sizes(size=None):
        if size is not None:
            raise TypeError("this Pillow has no scalable default font")
        return original()

    monkeypatch.setattr(ImageFont, "load_default", no_sizes)
    mask = brush_shapes.text_mask("abc", size=40)
    assert mask.any() and mask.shape[0] >= 30


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(sizes=(1.0, 0.0)), "brush sizes"),
        (dict(sizes=(1, 0.9, 0.8, 0.7, 0.6)), "1 to 4 numbers"),
        (dict(offset_scale=(0.8, 0.1)), "offset_scale must be two numbers in"),
        (dict(offset_scale=(0.01, 0.01)), "under one texel"),
        (dict(layout="spiral"), "layout must be one of"),
        (dict(colors="paint"), "brush colors must be one of"),
        (dict(text="x" * 40), "at most 32 characters"),
        (dict(text="a\nb"), "printable"),
        (dict(scale=0.0), "brush scale must be a positive number"),
        (dict(shapes=()), "1 to 8 shapes"),
        (dict(light=2.0), "brush light"),
    ],
)
def test_brush_fields_are_checked(changes, message):
    with pytest.raises(InputError, match=message):
        BrushStyle(**changes)


def test_an_unknown_brush_shape_fails_before_any_device_work(tmp_path):
    style = HatchingStyle(brush=BrushStyle(shapes=("nope",)))  # the style itself cannot know
    with pytest.raises(InputError, match="unknown brush 'nope'"):
        brush_texture_for(style)
    iio.imwrite(tmp_path / "star.png", np.zeros((8, 8), np.uint8))
    assert brush_texture_for(HatchingStyle(brush=BrushStyle(shapes=(str(tmp_path / "star.png"),)))).stroke_count


def test_the_style_file_brush_table(tmp_path):
    mask = np.full((32, 32, 2), 0, np.uint8)
    mask[8:24, 8:24, 1] = 255  # grey + alpha: a square
    iio.imwrite(tmp_path / "blob.png", mask)
    (tmp_path / "paint.toml").write_text(
        'base = "pointillism"\n[brush]\nshapes = ["dot", "blob.png"]\nsizes = [1.0, 0.5]\n'
        'offset_scale = [0.1, 0.05]\nscale = 3.5\ncolors = "screen"\ntone = true\nhatching = true\n'
    )
    style = load_style_file(tmp_path / "paint.toml")
    assert style.brush.shapes == ("dot", str((tmp_path / "blob.png").resolve()))
    assert style.brush.sizes == (1.0, 0.5) and style.brush.offset_scale == (0.1, 0.05)
    assert (style.brush.scale, style.brush.colors, style.brush.tone, style.brush.hatching) == (
        3.5,
        "screen",
        True,
        True,
    )
    assert style.brush.jitter == PRESETS["pointillism"].brush.jitter  # the rest from the base preset
    (tmp_path / "bad.toml").write_text('[brush]\nshape = ["dot"]\n')
    with pytest.raises(InputError, match="unknown brush keys: shape"):
        load_style_file(tmp_path / "bad.toml")
    (tmp_path / "bad2.toml").write_text("[brush]\nsizes = 1.0\n")
    with pytest.raises(InputError, match="brush sizes must be a list of 1 to 4 numbers"):
        load_style_file(tmp_path / "bad2.toml")


# -- planning -------------------------------------------------------------------------------------


def test_the_planner_adds_the_brush_pass_and_the_base_colour_only_where_called_for():
    assert "brush" not in plan_frame(PRESETS["hatch"]).passes
    assert "base_color" not in plan_frame(PRESETS["hatch"]).channels
    textured = plan_frame(brush_style(colors="texture"))
    assert textured.passes == ("paper", "brush") and "base_color" not in textured.channels  # no hatching either
    assert "base_color" in plan_frame(brush_style(colors="auto")).channels  # for meshes without a texture
    assert "base_color" in plan_frame(brush_style(colors="screen")).channels
    combined = plan_frame(dataclasses.replace(brush_style(hatching=True), outline=True))
    assert combined.passes == ("paper", "hatching", "brush", "outline")
    # `vkhatch plan` says why (vkhatch.plan.frame.explain).
    rows = {(r.kind, r.name): r.detail for r in explain(textured, brush_style(colors="texture"), (64, 48))}
    assert ("pass", "brush") in rows and "without hatching" in rows[("left out", "hatching")]
    assert "mesh's texture" in rows[("left out", "base_color")]
    assert ("left out", "brush") in {
        (r.kind, r.name) for r in explain(plan_frame(PRESETS["hatch"]), PRESETS["hatch"], (64, 48))
    }


# -- the pass on the GPU ----------------------------------------------------------------------------


def test_the_gpu_offsets_follow_the_seed_formula(gpu):
    """A texture that encodes its own UVs as colours (R = column, G = row) turns the picture
    into a map of newTex: it is the formula with scale = 3, not with the offset left
    unscaled (what forgetting "/ scale" gives) nor without any offset."""
    ramp = np.zeros((256, 256, 4), np.uint8)
    ramp[..., 0], ramp[..., 1], ramp[..., 3] = np.arange(256)[None, :], np.arange(256)[:, None], 255
    scale = 3.0
    style = brush_style(colors="texture", scale=scale, offset_scale=(0.1, 0.1), sizes=(1.0,), light=0.0, jitter=0.0)
    picture, gbuffer, texture, lighting = render(gpu, quad(ramp), style, (192, 192), camera=HEAD_ON)
    covered = gbuffer["normal"][..., 3] > 0.5
    assert covered.all()
    uv = gbuffer["uv"][..., :2].reshape(-1, 2).astype(np.float64)
    look = brush_lookup(texture, uv, gbuffer["uv_deriv"].reshape(-1, 4).astype(np.float64), scale)
    in_stroke = look["values"][:, 3] > 0.5
    measured = picture.reshape(-1, 3)[:, :2].astype(np.float64)  # texel coordinates of newTex, minus 1/2

    def texels(new_tex):
        return (new_tex - np.floor(new_tex)) * 256 - 0.5

    predicted = texels(uv + look["offset"])
    usable = in_stroke & np.all((predicted > 1) & (predicted < 254), axis=1) & (look["margin"] >= TIE)
    assert usable.mean() > 0.3
    assert np.abs(measured[usable] - predicted[usable]).max() <= 1.0
    unscaled = texels(uv + look["offset"] * scale)
    assert np.mean(np.abs(measured[usable] - unscaled[usable]).max(axis=1) > 2) > 0.5
    assert np.mean(np.abs(measured[usable] - texels(uv)[usable]).max(axis=1) > 2) > 0.5


@pytest.mark.parametrize(
    "colors, light, uniform",
    [("texture", 0.0, 1.0), ("texture", 0.6, 0.99), ("screen", 0.6, 0.97)],
)
def test_every_stroke_is_one_colour_while_the_base_colour_under_it_varies(gpu, colors, light, uniform):
    """The painted sphere: the spread of colours within each stroke (pixels grouped by the
    twin's stroke id) is within one 8-bit level, while the texture's colour under the same
    pixels varies by 8 levels or more in most strokes. Texture colours unlit: every stroke.
    Lit (the light read at the anchor's pixel) and screen-space colours (read there too):
    the strokes that are not uniform have their anchor hidden at the silhouette."""
    mesh = painted_sphere()
    style = brush_style(colors=colors, light=light)
    picture, gbuffer, texture, lighting = render(gpu, mesh, style, (192, 192))
    reference, margin, strokes = brush(
        gbuffer, paper(style, picture), texture, style, lighting, mesh.texture, return_margin=True, return_strokes=True
    )
    check_exact(f"sphere/{colors}/light {light}", picture, reference, margin)
    mask, index, count = strokes_of(strokes, margin)
    sizes = np.bincount(index, minlength=count)
    big = sizes >= 4
    colours = spread(picture[mask].astype(np.float64), index, count)[big]
    under = spread(np.round(255 * mesh_color(mesh.texture, gbuffer["uv"][mask][:, :2].astype(np.float64))), index,
                   count)[big]  # fmt: skip
    print(f"{colors}, light {light}: {big.sum()} strokes, {np.mean(colours <= 1):.2%} within one level, "
          f"base colour under them varying by a median {np.median(under):g} levels")  # fmt: skip
    assert big.sum() > 300
    assert np.mean(under >= 8) > 0.5
    assert np.mean(colours <= 1) >= uniform
    if uniform < 1.0:
        near = near_the_edge(gbuffer)[mask]
        for k in np.nonzero(big)[0][colours > 1]:
            assert near[index == k].any(), "a stroke away from the silhouette has more than one colour"


STROKE_PIXELS = 12  # the dots' size on screen in these tests


def near_the_edge(gbuffer) -> np.ndarray:
    """(H, W): pixels within a stroke's size of the background or the image's border, where a
    stroke's anchor may be hidden behind the silhouette or out of view (its pixels then take
    their own colours)."""
    from scipy import ndimage

    outside = np.pad(gbuffer["normal"][..., 3] <= 0.5, 1, constant_values=True)
    return ndimage.binary_dilation(outside, iterations=STROKE_PIXELS)[1:-1, 1:-1]


def test_screen_colours_on_a_plane_are_one_colour_per_stroke(gpu):
    """Vertex colours (no texture): the colour is read at the anchor's pixel; on a plane
    facing the camera the UVs are affine in screen space and every stroke has one colour
    (but those cut by the image's border, whose anchors may be out of view)."""
    mesh = quad(colors=rainbow)
    style = brush_style(colors="auto", light=0.6)  # auto: no texture, so screen colours
    picture, gbuffer, texture, lighting = render(gpu, mesh, style, (160, 160), camera=HEAD_ON)
    reference, margin, strokes = brush(
        gbuffer, paper(style, picture), texture, style, lighting, None, return_margin=True, return_strokes=True
    )
    check_exact("plane/screen", picture, reference, margin)
    mask, index, count = strokes_of(strokes, margin)
    big = np.bincount(index, minlength=count) >= 4
    inside = np.ones(count, bool)
    inside[index[near_the_edge(gbuffer)[mask]]] = False  # strokes cut by the image's border
    colours = spread(picture[mask].astype(np.float64), index, count)[big & inside]
    under = spread(gbuffer["base_color"][mask][:, :3].astype(np.float64), index, count)[big & inside]
    assert len(colours) > 100 and np.mean(under >= 4) > 0.5
    assert colours.max() <= 1


PASS_CASES = [
    ("pointillism", dict(colors="texture", tone=True)),
    ("pointillism", dict(colors="screen", hatching=True)),
    ("mosaic", dict(colors="texture")),
    ("oil", dict(colors="screen")),
    ("word", dict(colors="texture", light=0.0)),
]


@pytest.mark.parametrize("name, changes", PASS_CASES, ids=[f"{n}-{'-'.join(c)}" for n, c in PASS_CASES])
def test_the_brush_pass_matches_its_twin(gpu, name, changes):
    """On the painted teapot; with hatching the picture before the pass (the hatching) comes
    from the GPU itself, the same frame without the brush, as the pass reads it (8-bit)."""
    mesh = painted_teapot()
    style = brush_style(name, **changes)
    picture, gbuffer, texture, lighting = render(gpu, mesh, style, (200, 150))
    before = paper(style, picture)
    if style.brush.hatching:
        before = render_without_brush(gpu, mesh, style, (200, 150)) / 255.0
    reference, margin = brush(gbuffer, before, texture, style, lighting, mesh.texture, return_margin=True)
    assert (np.abs(picture.astype(float) - before * 255).max(axis=-1) > 2).mean() > 0.05  # the pass painted
    check_exact(f"teapot/{name}/{changes}", picture, reference, margin)


def render_without_brush(gpu, mesh, style, size):
    with Renderer(size, context=gpu, style=style) as renderer:  # same channels as the brush frame
        renderer.set_mesh(mesh)
        renderer.set_style(dataclasses.replace(style, brush=None))
        return renderer.render(light=LIGHT)


def test_a_broken_brush_twin_is_caught(gpu):
    """A twin whose texture has no offsets (R = G = 1/2: each pixel reads its own texel's
    centre, not the anchor) differs from the pass, and the tie excuse does not hide it."""
    mesh = painted_teapot()
    style = brush_style(colors="texture", light=0.0)
    picture, gbuffer, texture, lighting = render(gpu, mesh, style, (200, 150))
    levels = []
    for level in texture.levels:
        flat = level.copy()
        flat[..., :2] = np.where(level[..., 3:] > 0.5, 0.5, 0.0)
        levels.append(flat)
    broken = dataclasses.replace(texture, levels=tuple(levels))
    reference, margin = brush(gbuffer, paper(style, picture), broken, style, lighting, mesh.texture, return_margin=True)
    with pytest.raises(AssertionError, match="differ"):
        check_exact("broken brush twin", picture, reference, margin)


def test_the_stroke_count_follows_scale(gpu):
    """On a plane facing the camera, strokes are counted by their anchors: the strokes whose
    anchor lies in the view are exactly those of the texture's level that are present, over
    the repeats the view holds; doubling `scale` about quadruples them."""
    mesh = quad(painted_texture(256))
    counts = {}
    for scale in (1.0, 2.0):
        style = brush_style(colors="texture", scale=scale, light=0.0)
        picture, gbuffer, texture, lighting = render(gpu, mesh, style, (192, 192), camera=HEAD_ON)
        reference, margin, strokes = brush(
            gbuffer, paper(style, picture), texture, style, lighting, mesh.texture, return_margin=True,
            return_strokes=True,
        )  # fmt: skip
        check_exact(f"plane/scale {scale}", picture, reference, margin)  # the GPU draws the twin's strokes
        uv = gbuffer["uv"][..., :2].astype(np.float64)
        low, high = uv.reshape(-1, 2).min(axis=0) + 0.05, uv.reshape(-1, 2).max(axis=0) - 0.05  # inside the view
        painted = strokes["id"] >= 0
        keys = np.unique(np.stack([strokes["id"][painted], *strokes["tile"][painted].T], axis=1), axis=0)
        anchors = (keys[:, 1:] + texture.anchors[keys[:, 0]]) / scale
        seen = np.all((anchors > low) & (anchors < high), axis=1).sum()
        level = int(np.round(np.median(brush_lookup(texture, uv.reshape(-1, 2),
                                                    gbuffer["uv_deriv"].reshape(-1, 4).astype(np.float64),
                                                    scale)["level"])))  # fmt: skip
        present = np.unique(texture.ids[level][texture.ids[level] >= 0])
        expected = 0
        for tx in range(int(np.floor(low[0] * scale)), int(np.floor(high[0] * scale)) + 1):
            for ty in range(int(np.floor(low[1] * scale)), int(np.floor(high[1] * scale)) + 1):
                a = (np.array([tx, ty]) + texture.anchors[present]) / scale
                expected += np.all((a > low) & (a < high), axis=1).sum()
        print(f"scale {scale}: level {level}, {seen} strokes with their anchor in view, {expected} expected")
        assert abs(seen - expected) <= 0.02 * expected
        counts[scale] = seen
    assert 3.0 < counts[2.0] / counts[1.0] < 4.5


def test_style_changes_rerun_compute_passes_only(gpu):
    """Between brush styles (and a brush scale) no rasterization and no pipeline, image or
    lasting buffer is made: the brush texture is uploaded into the buffer the pass has."""
    styles = [STYLES["pointillism"], STYLES["mosaic"], STYLES["oil"], STYLES["word"]]
    styles.append(brush_style("pointillism", scale=3.0))
    with Renderer((96, 72), context=gpu, style=styles[0]) as renderer:
        renderer.set_mesh(painted_teapot(128))
        pictures = [renderer.render()]
        created = dict(gpu.created)
        for style in styles[1:] + styles[:1]:
            pictures.append(renderer.render(style=style))
        assert renderer.stats["raster_passes"] == 1
        for kind in ("pipeline", "image"):
            assert gpu.created[kind] == created.get(kind, 0), f"a style change made a new {kind}"
        # Uploads go through the context's kept staging buffer, command buffer and fence: none is made.
        for kind in ("buffer", "fence", "command_buffer"):
            assert gpu.created[kind] == created.get(kind, 0), f"a style change made a new {kind}"
    assert all(not np.array_equal(a, b) for a, b in zip(pictures[:-1], pictures[1:], strict=True))
    assert np.array_equal(pictures[0], pictures[-1])  # back to pointillism: the same picture


def test_the_mesh_texture_is_rebound_when_it_is_replaced(gpu):
    """The pass samples the raster pass's texture ("mesh_texture", a scene texture the graph
    binds): a mesh with a texture of another size replaces it, and the pass follows."""
    red = np.zeros((64, 64, 4), np.uint8)
    red[..., 0], red[..., 3] = 230, 255
    blue = np.zeros((128, 128, 4), np.uint8)
    blue[..., 2], blue[..., 3] = 230, 255
    style = brush_style(colors="texture", light=0.0, jitter=0.0)
    with Renderer((64, 64), context=gpu, style=style) as renderer:
        renderer.set_mesh(quad(red))
        renderer.set_camera(HEAD_ON)
        first = renderer.render()
        renderer.set_mesh(quad(blue))
        second = renderer.render()
        painted = np.any(first != 255, axis=-1)
        assert painted.mean() > 0.3
        assert np.all(first[painted] == (230, 0, 0)) and np.all(second[painted] == (0, 0, 230))
        renderer.graph.scene_textures.pop("mesh_texture")
        with pytest.raises(DeviceError, match="binds the scene texture 'mesh_texture', which nobody provides"):
            renderer.graph.build(renderer.passes)


def test_the_brush_pass_runs_over_the_covered_tiles_and_is_timed(gpu):
    with Renderer((96, 72), context=gpu, style=dataclasses.replace(STYLES["pointillism"], outline=True)) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        names = [p.name for p in renderer.passes]
        assert names == ["paper", "brush", "outline"] and renderer.stroke_pass is None
        assert renderer.timings_ms["brush"] >= 0.0
        assert renderer.dispatched["brush"] == len(renderer.tiles.tiles("covered"))


# -- the command line -----------------------------------------------------------------------------


def test_the_cli_paints_with_the_presets_and_a_word_brush(tmp_path):
    for args in (["--style", "pointillism"], ["--style", "mosaic", "--brush-scale", "3"], ["--brush-text", "vk"]):
        result = run_in_process(["render", *args, "-o", "out.png", "--size", "96x64"], tmp_path)
        assert result.returncode == 0 and result.stderr == "", (args, result.stderr, result.crash)
        picture = iio.imread(tmp_path / "out.png")
        assert (picture < 200).any()
    result = run_in_process(["render", "--brush-scale", "2", "-o", "x.png"], tmp_path)
    assert result.returncode == 2 and "--brush-scale needs a brush style" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "x.png").exists()
    result = run_in_process(["render", "--brush-text", "a" * 40, "-o", "x.png"], tmp_path)
    assert result.returncode == 2 and "at most 32 characters" in result.stderr


def test_the_cli_paints_a_textured_mesh_file_with_its_own_texture(tmp_path):
    """A GLB with a texture: the brush styles take their colours from it ("auto")."""
    from PIL import Image

    from vkhatch.data.painted import uv_sphere

    sphere = uv_sphere(48, 24)
    sphere.visual = trimesh.visual.TextureVisuals(
        uv=sphere.visual.uv, image=Image.fromarray(painted_texture(128)[::-1])
    )
    sphere.export(tmp_path / "painted.glb")
    for args in (["--style", "pointillism"], ["--style", "oil"], ["--brush-text", "vkhatch"]):
        result = run_in_process(["render", "painted.glb", *args, "-o", "out.png", "--size", "128x96"], tmp_path)
        assert result.returncode == 0 and result.stderr == "", (args, result.stderr, result.crash)
        picture = iio.imread(tmp_path / "out.png").astype(np.int32)
        saturation = picture.max(axis=-1) - picture.min(axis=-1)
        assert (saturation > 60).mean() > 0.1, args  # the texture's colours, not a grey teapot
