#!/usr/bin/env python3
"""Render the pictures of README.md and docs/ into docs/ (small greyscale PNGs).

    .venv/bin/python tools/gallery.py                 # every picture
    .venv/bin/python tools/gallery.py knot uv_modes   # only the named entries (ENTRIES)
    .venv/bin/python tools/gallery.py billboards scene  # the billboard and scene pictures

`stretched_uv` sets the pictures of this checkout beside those of another one (the code
before the across-stroke level of detail): render those first with
    cd /tmp/before && PYTHONPATH=$PWD python <this checkout>/tools/gallery.py --views /tmp/before.npz
then `tools/gallery.py stretched_uv --before /tmp/before.npz`. `closeup` (strokes magnified,
below level 0) likewise: `--closeup-views /tmp/closeup.npz` in the other checkout, then
`tools/gallery.py closeup --before /tmp/closeup.npz`.

Every picture here is made by the public API; look at each one after changing it.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parents[1]
if (
    "--views" not in sys.argv and "--closeup-views" not in sys.argv
):  # --views renders with whichever vkhatch PYTHONPATH names
    sys.path.insert(0, str(ROOT))

from vkhatch import HatchingStyle, Light, Renderer, fit_camera, load_mesh  # noqa: E402
from vkhatch.data.knot import torus_knot  # noqa: E402
from vkhatch.io.builtin_meshes import painted_teapot  # noqa: E402
from vkhatch.io.style_file import load_style_file  # noqa: E402
from vkhatch.model.light import Material  # noqa: E402
from vkhatch.model.presets import PRESETS, with_brush_text  # noqa: E402
from vkhatch.passes.brush import brush_texture_for  # noqa: E402
from vkhatch.passes.hatching import stroke_texture_for  # noqa: E402
from vkhatch.reference.surface import lit_surface  # noqa: E402

DOCS = ROOT / "docs"
HATCHING_PRESETS = [name for name, style in PRESETS.items() if style.brush is None]  # the brush ones have their own


def save(name: str, picture: np.ndarray, palette: bool = False) -> None:
    """Greyscale when the picture has no colour: a quarter of the bytes. `palette`: 256
    colours, dithered (for the many-coloured brush pictures about half the bytes; for hatching
    on a coloured paper or in a tinted ink a third, 0.3 levels from the original on average)."""
    grey = picture[..., 0] if np.all(picture == picture[..., :1]) else picture
    if palette and grey.ndim == 3:
        from PIL import Image

        image = Image.fromarray(grey)
        colours = image.quantize(256, method=Image.Quantize.MEDIANCUT)  # the palette; then dithered to it
        image.quantize(palette=colours, dither=Image.Dither.FLOYDSTEINBERG).save(DOCS / name, optimize=True)
    else:
        iio.imwrite(DOCS / name, grey, optimize=True)
    print(f"docs/{name}: {picture.shape[1]}x{picture.shape[0]}, {(DOCS / name).stat().st_size // 1024} KiB")


def label_free_grid(pictures: list[np.ndarray], columns: int, gap: int = 8) -> np.ndarray:
    rows = [side_by_side(pictures[i : i + columns], gap) for i in range(0, len(pictures), columns)]
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, gap), (0, width - r.shape[1]), (0, 0)), constant_values=255) for r in rows]
    return np.concatenate(rows, axis=0)[:-gap]


def plain_shading(renderer: Renderer) -> np.ndarray:
    """Plain shading of the renderer's G-buffer (the paper's Figure 5a): intensity plus
    highlight, from the float64 lighting twin; paper-white background."""
    surface = lit_surface(renderer.gbuffer_arrays(), renderer.style, renderer.lighting)
    shade = np.ones((renderer.height, renderer.width))
    shade[surface.covered] = np.clip(surface.intensity + surface.highlight, 0.0, 1.0)
    return np.repeat(np.round(shade * 255).astype(np.uint8)[..., None], 3, axis=2)


def example_stroke() -> Path:
    """A user stroke: a wavy, tapering brush line drawn here as a grey+alpha PNG."""
    ys, xs = np.mgrid[0:48, 0:192].astype(np.float64)
    centre = 24 + 6 * np.sin(xs / 192 * 2 * np.pi)
    half_width = 14 * np.sin(np.pi * np.clip(xs / 191, 0, 1)) ** 0.7 + 0.5
    alpha = np.clip(half_width - np.abs(ys - centre), 0, 1)
    path = DOCS / "example_stroke.png"
    iio.imwrite(path, np.stack([np.full_like(alpha, 20), alpha * 255], axis=-1).astype(np.uint8))
    return path


def side_by_side(pictures: list[np.ndarray], gap: int = 8) -> np.ndarray:
    height = max(p.shape[0] for p in pictures)
    padded = [np.pad(p, ((0, height - p.shape[0]), (0, gap), (0, 0)), constant_values=255) for p in pictures]
    return np.concatenate(padded, axis=1)[:, :-gap]


def plain_colour(renderer: Renderer) -> np.ndarray:
    """The base colour lit (intensity plus highlight), from the G-buffer by the lighting twin."""
    surface = lit_surface(renderer.gbuffer_arrays(), HatchingStyle(surface="base"), renderer.lighting)
    out = np.ones((renderer.height, renderer.width, 3))
    out[surface.covered] = np.clip(surface.tone * surface.intensity[:, None] + surface.highlight[:, None], 0, 1)
    return np.round(out * 255).astype(np.uint8)


def crop_to(pictures: list[np.ndarray], covered: np.ndarray, pad: int = 6) -> list[np.ndarray]:
    """The pictures cut to the box around the mesh (plus `pad` pixels)."""
    ys, xs = np.nonzero(covered)
    y0, x0 = max(ys.min() - pad, 0), max(xs.min() - pad, 0)
    return [p[y0 : ys.max() + pad + 1, x0 : xs.max() + pad + 1] for p in pictures]


def brush_scaled(style: HatchingStyle, factor: float) -> HatchingStyle:
    return dataclasses.replace(style, brush=dataclasses.replace(style.brush, scale=style.brush.scale * factor))


def brush_pictures() -> None:
    """The seed's Figures 7 and 8 with a textured object of our own: the painted teapot
    (vkhatch/data/painted.py) plain, with a word brush, and in pointillism at two scales;
    then mosaic, oil, dots over hatching, dots by tone; screen-space colours of vertex
    colours; the offset textures."""
    pointillism = PRESETS["pointillism"]
    with Renderer((560, 400), style=pointillism) as renderer:
        renderer.set_mesh(painted_teapot())
        renderer.set_lights([Light((-0.6, 0.8, 0.7))])
        word = renderer.render(style=with_brush_text(pointillism, "vkhatch"))
        coarse = renderer.render(style=brush_scaled(pointillism, 0.5))
        fine = renderer.render(style=pointillism)
        plain = plain_colour(renderer)
        covered = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
        mosaic = renderer.render(style=brush_scaled(PRESETS["mosaic"], 0.7))
        oil = renderer.render(style=brush_scaled(PRESETS["oil"], 0.7))
        over_hatching = dataclasses.replace(
            PRESETS["hatch"], brush=dataclasses.replace(pointillism.brush, hatching=True, light=0.0, coverage=0.85)
        )
        hatched = renderer.render(style=over_hatching)
        toned = renderer.render(style=brush_scaled(dataclasses.replace(pointillism, brush=dataclasses.replace(
            pointillism.brush, tone=True, light=0.3, coverage=0.9, overlap=0.5)), 0.7))  # fmt: skip
        assert renderer.stats["raster_passes"] == 1  # every brush on the same G-buffer
    save("pointillism.png", label_free_grid(crop_to([plain, word, coarse, fine], covered), columns=2), palette=True)
    save("paintings.png", label_free_grid(crop_to([mosaic, oil, hatched, toned], covered), columns=2), palette=True)
    with Renderer((300, 300), style=brush_scaled(pointillism, 0.5)) as renderer:
        sphere = trimesh.creation.icosphere(subdivisions=4)  # vertex colours, no UVs: screen-space colours
        v = sphere.vertices
        rgb = np.stack([0.5 + 0.5 * v[:, 0], 0.45 + 0.3 * v[:, 1], 0.55 - 0.45 * v[:, 0]], axis=1)
        sphere.visual.vertex_colors = np.c_[np.round(rgb * 255), np.full(len(v), 255)].astype(np.uint8)
        renderer.set_mesh(sphere)
        screen = renderer.render(light=(0.6, 0.7, 0.5))
        screen_covered = renderer.gbuffer_arrays()["normal"][..., 3] > 0.5
        (screen,) = crop_to([screen], screen_covered)
    save("screen_colours.png", screen, palette=True)
    # Figure 7: the offset textures' R channel (offset along u), black to white across each
    # stroke; a smaller stroke spans a smaller interval. A 192-texel corner of level 0 each.
    tiles = []
    for style in (pointillism, PRESETS["mosaic"], with_brush_text(pointillism, "vkhatch")):
        level = brush_texture_for(style).levels[0]
        tiles.append(np.repeat(np.round(level[:192, :192, :1] * 255).astype(np.uint8), 3, axis=2)[::-1])
    save("brush_offsets.png", side_by_side(tiles))


def normals_picture(normals: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """A normal map as colours (rgb = (n + 1) / 2), paper-white where the billboard is not."""
    rgb = np.round((normals[..., :3] + 1.0) * 127.5).clip(0, 255).astype(np.uint8)
    rgb[~covered] = 255
    return rgb


def billboard_pictures() -> None:
    """The Figure 6 analogue (docs/scenes.md, Billboards): (a) the vase drawing (vkhatch/data/vase.py),
    (b) its primitives' normals from the GPU pass beside shape = "auto"'s, (c) docs/figure6.toml
    rendered, then the vase cropped from it under two lights and shaped "auto"."""
    from vkhatch.data.vase import PAPER, PRIMITIVES, vase_drawing
    from vkhatch.gpu.context import GpuContext
    from vkhatch.io.scene_file import load_scene
    from vkhatch.model.billboard import Billboard
    from vkhatch.model.scene import SceneObject
    from vkhatch.rendering.billboards import normal_map

    drawing = vase_drawing(320)
    shaped = Billboard(drawing, paper=PAPER, shape=PRIMITIVES)
    with GpuContext() as ctx:
        primitive_normals = normal_map(shaped, ctx)
    auto_normals = normal_map(Billboard(drawing, paper=PAPER, shape="auto"))
    save("billboard_drawing.png", drawing)
    covered = shaped.coverage
    save("billboard_normals.png", side_by_side([normals_picture(primitive_normals, covered),
                                                normals_picture(auto_normals, covered)]))  # fmt: skip
    scene = load_scene(DOCS / "figure6.toml")
    index = next(i for i, o in enumerate(scene.objects) if o.billboard is not None)
    board = scene.objects[index]
    auto = SceneObject.from_billboard(dataclasses.replace(board.billboard, shape="auto"), style=board.style)
    with Renderer((800, 500)) as renderer:
        renderer.set_scene(scene)
        save("figure6.png", renderer.render(), palette=True)
        crops = []
        for obj, light in ((board, (-0.8, 0.5, 0.9)), (board, (0.9, 0.3, 0.7)), (auto, (-0.8, 0.5, 0.9))):
            objects = scene.objects[:index] + (obj,) + scene.objects[index + 1 :]
            renderer.set_scene(dataclasses.replace(scene, objects=objects, lights=(Light(light),)))
            crops.append(renderer.render()[90:390, 290:520])
    save("billboard_lights.png", side_by_side(crops), palette=True)


def scene_picture() -> None:
    """docs/example_scene.toml: four objects in four styles in one frame (docs/scenes.md, Scene files)."""
    with Renderer((960, 540)) as renderer:
        from vkhatch.io.scene_file import load_scene

        renderer.set_scene(load_scene(DOCS / "example_scene.toml"))
        save("example_scene.png", renderer.render(), palette=True)


def stretched_views() -> list[np.ndarray]:
    """The torus knot (u along it: stretched about 20:1) and the teapot's bottom (patch UVs
    pinched toward its centre), ink style: what the across-stroke level of detail is for.
    Only public API that older checkouts have too (they render the `before` row)."""
    views = []
    with Renderer((420, 300), style="ink") as renderer:
        renderer.set_mesh(torus_knot())
        views.append(renderer.render(light=(0.5, 1.0, 1.0)))
        mesh = load_mesh(None)
        renderer.set_mesh(mesh)
        camera = fit_camera(mesh, 420 / 300)
        center = mesh.center
        eye = center + np.array([0.3, -1.0, 0.45]) * np.linalg.norm(np.asarray(camera.eye) - center) * 0.8
        renderer.set_camera(type(camera)(eye=tuple(eye), target=tuple(center), near=camera.near, far=camera.far))
        views.append(renderer.render(light=(0.2, -1.0, 0.6)))
    return views


def stretched_uv(before: Path | None) -> None:
    """docs/stretched_uv.png: top row `before` (another checkout's views, from --views), bottom this one's."""
    after = stretched_views()
    rows = list(np.load(before)["views"]) + after if before is not None else after
    save("stretched_uv.png", label_free_grid(rows, columns=2))


def closeup_views() -> list[np.ndarray]:
    """Magnified strokes (a texel over several pixels, below level 0): a 420x300 crop of the
    torus knot at 1920x1080 (its tube's v stretched: about 0.3 texels per pixel across the
    tube's strokes), hatch, and the teapot seen from close by, ink. Public API only (older
    checkouts render the `before` row)."""
    views = []
    with Renderer((1920, 1080), style="hatch") as renderer:
        renderer.set_mesh(torus_knot())
        views.append(renderer.render(light=(0.5, 1.0, 1.0))[390:690, 750:1170])
    with Renderer((420, 300), style="ink") as renderer:
        mesh = load_mesh(None)
        renderer.set_mesh(mesh)
        camera = fit_camera(mesh, 420 / 300)
        center = mesh.center
        eye = center + (np.asarray(camera.eye) - center) * 0.45
        renderer.set_camera(type(camera)(eye=tuple(eye), target=tuple(center), near=camera.near * 0.1, far=camera.far))
        views.append(renderer.render(light=(-0.6, 0.5, 0.6)))
    return views


def closeup(before: Path | None) -> None:
    """docs/closeup.png: top row `before` (another checkout's views, from --closeup-views), bottom this one's."""
    after = closeup_views()
    rows = list(np.load(before)["views"]) + after if before is not None else after
    save("closeup.png", label_free_grid(rows, columns=2))


def knot_picture() -> None:
    """docs/knot.png: the torus knot in the default style and in ink, mesh UVs."""
    with Renderer((420, 300)) as renderer:
        renderer.set_mesh(torus_knot())
        pictures = [renderer.render(light=(0.5, 1.0, 1.0), style=name) for name in ("hatch", "ink")]
        save("knot.png", side_by_side(pictures))


def uv_modes() -> None:
    """docs/uv_modes.png: the teapot and the torus knot with mesh UVs, box projection and
    triplanar (left to right)."""
    pictures = []
    for mesh in (load_mesh(None), load_mesh(torus_knot())):
        with Renderer((300, 220)) as renderer:
            renderer.set_mesh(mesh)
            for mode in ("mesh", "box", "triplanar"):
                pictures.append(renderer.render(light=(0.5, 0.8, 0.8), style=HatchingStyle(uv=mode)))
    save("uv_modes.png", label_free_grid(pictures, columns=3))


SHARED_MESHES = ROOT.parent / "shared" / "meshes"  # public research meshes, beside the checkout (not in it)


def field_uv_picture() -> None:
    """docs/field_uv.png: the shared research meshes (Spot, the bunny, the fandisk, Homer), each
    with its mesh UVs (Spot's chart atlas; the per-face box fallback for the others), the box
    projection and uv = "field" (left to right). Skipped where ../shared/meshes is absent."""
    names = ("spot", "stanford-bunny", "fandisk", "homer")
    paths = [SHARED_MESHES / f"{name}.obj" for name in names]
    if not all(path.is_file() for path in paths):
        print(f"docs/field_uv.png kept: it needs the shared meshes in {SHARED_MESHES}")
        return
    pictures = []
    for path in paths:
        with Renderer((320, 260)) as renderer:
            renderer.set_mesh(load_mesh(path))
            for mode in ("mesh", "box", "field"):
                pictures.append(renderer.render(light=(0.5, 0.8, 0.8), style=HatchingStyle(uv=mode)))
    save("field_uv.png", label_free_grid(pictures, columns=3))


def shadow_pictures() -> None:
    """docs/example_scene.toml without and with its key light's shadows (docs/styles.md, Cast
    shadows), and a light orbit: the shadows move, the strokes stay on the surfaces."""
    from vkhatch.io.scene_file import load_scene

    scene = load_scene(DOCS / "example_scene.toml")
    plain = dataclasses.replace(
        scene, lights=tuple(dataclasses.replace(light, shadows=False) for light in scene.lights)
    )
    with Renderer((480, 270)) as renderer:
        pictures = []
        for each in (plain, scene):
            renderer.set_scene(each)
            pictures.append(renderer.render())
    save("shadows.png", side_by_side(pictures), palette=True)

    # A light orbit: the teapot on a table, the key light circling: the shadow turns round the
    # pot; the camera and the G-buffer stay, so the strokes stay where they are on the surfaces.
    from vkhatch import Camera, Scene, SceneObject
    from vkhatch.app.animation import orbit, orbit_frames
    from vkhatch.plan.scene import scene_framing

    table = trimesh.creation.box(extents=(7.0, 0.3, 5.0))
    table.unmerge_vertices()  # flat faces
    under = np.eye(4)
    under[1, 3] = -0.15
    objects = (SceneObject(load_mesh(None), style="hatch", name="teapot"),
               SceneObject(load_mesh(table), under, dataclasses.replace(PRESETS["hatch"], uv_scale=1.5), name="table"))  # fmt: skip
    camera = Camera(eye=(0.0, 4.5, 7.5), target=(0.0, 0.6, 0.0), fov_y_deg=38.0, near=1.0, far=30.0)
    scene = Scene(objects, lights=(Light((-0.7, 0.8, 0.5), shadows=True),), camera=camera)
    with Renderer((288, 180)) as renderer:
        renderer.set_scene(scene)
        frames = orbit(scene_framing(scene), (288, 180), 12, "light", scene.lights)
        pictures = [picture[..., 0] for picture in orbit_frames(renderer, frames)]
    iio.imwrite(DOCS / "shadows_orbit.gif", np.stack(pictures), duration=250, loop=0)
    print(f"docs/shadows_orbit.gif: 12 frames, {(DOCS / 'shadows_orbit.gif').stat().st_size // 1024} KiB")


ENTRIES = {"knot": knot_picture, "uv_modes": uv_modes, "field_uv": field_uv_picture, "stretched_uv": None,
           "closeup": None, "billboards": billboard_pictures, "scene": scene_picture,
           "shadows": shadow_pictures}  # fmt: skip  # run alone by name


def main() -> int:
    args = sys.argv[1:]
    if args[:1] == ["--views"]:  # the stretched-UV views of whichever vkhatch is imported, for `stretched_uv`
        np.savez_compressed(args[1], views=np.stack(stretched_views()))
        return 0
    if args[:1] == ["--closeup-views"]:  # the close-up views of whichever vkhatch is imported, for `closeup`
        np.savez_compressed(args[1], views=np.stack(closeup_views()))
        return 0
    before = None
    if "--before" in args:
        at = args.index("--before")
        before, args = Path(args[at + 1]), args[:at] + args[at + 2 :]
    DOCS.mkdir(exist_ok=True)
    if args:
        unknown = set(args) - ENTRIES.keys()
        if unknown:
            raise SystemExit(f"unknown entries {sorted(unknown)}: known are {sorted(ENTRIES)}")
        if "stretched_uv" in args and before is None:
            raise SystemExit("stretched_uv needs --before (the other checkout's views): see the docstring")
        for name in args:
            if name in ("stretched_uv", "closeup"):
                (stretched_uv if name == "stretched_uv" else closeup)(before)
            else:
                ENTRIES[name]()
        return 0
    scene_picture()
    knot_picture()
    uv_modes()
    field_uv_picture()
    if before is not None:
        stretched_uv(before)
    else:  # without the other checkout's row the comparison would lose its "before" half
        print("docs/stretched_uv.png and docs/closeup.png kept: they need --before (see the docstring)")
    with Renderer((960, 540)) as renderer:
        renderer.set_mesh(None)
        save("teapot.png", renderer.render())

    # The same G-buffer relit three times: the density of strokes follows the light.
    with Renderer((420, 300)) as renderer:
        renderer.set_mesh(None)
        lights = [Light((-1.0, 0.6, 0.6)), Light((0.0, 0.4, 1.0)), Light((1.0, 0.6, -0.2))]
        save("relight.png", side_by_side([renderer.render(light=light) for light in lights]))

    # Near and far: strokes keep roughly the same width on screen as the mip level changes.
    with Renderer((420, 300)) as renderer:
        mesh = load_mesh(None)
        renderer.set_mesh(mesh)
        near = renderer.render()
        camera = fit_camera(mesh, 420 / 300)
        eye = np.asarray(camera.target) + 2.5 * (np.asarray(camera.eye) - np.asarray(camera.target))
        renderer.set_camera(type(camera)(eye=tuple(eye), target=camera.target, near=camera.near, far=camera.far * 3))
        far = renderer.render()
        save("distance.png", side_by_side([near, far]))

    # A mesh without UVs gets the box-projection fallback.
    with Renderer((300, 300)) as renderer:
        renderer.set_mesh(trimesh.creation.icosphere(subdivisions=4))
        save("fallback_uv.png", renderer.render(light=(0.6, 0.7, 0.5)))

    # Stroke styles switched at run time on one G-buffer (the paper's Figure 5 analogue):
    # plain shading, then every preset, then a user's own stroke image from a style file.
    example_stroke()
    (DOCS / "example_style.toml").write_text(
        "# vkhatch render --style docs/example_style.toml\n"
        'base = "ink"\nstrokes = ["example_stroke.png"]\nink = [0.15, 0.1, 0.35]\nstroke_width = 4\n'
    )
    with Renderer((360, 240)) as renderer:
        renderer.set_mesh(None)
        pictures = [renderer.render()]
        pictures.insert(0, plain_shading(renderer))
        for name in HATCHING_PRESETS:
            if name != "hatch":
                pictures.append(renderer.render(style=PRESETS[name]))
        pictures.append(renderer.render(style=load_style_file(DOCS / "example_style.toml")))
        assert renderer.stats["raster_passes"] == 1  # every style ran on the same G-buffer
        save("styles.png", label_free_grid(pictures, columns=4), palette=True)

    # Hatching with specular highlights (the paper's Figure 5): plain shading, then three
    # styles drawing dark strokes for shadow and light strokes for highlights on toned paper.
    toned = (0.6, 0.59, 0.56)
    with Renderer((360, 240)) as renderer:
        renderer.set_material(Material(specular=0.9, shininess=28.0))
        renderer.set_mesh(None)
        renderer.set_lights([Light((-0.5, 0.7, 0.6), 0.9)])
        styles = [
            HatchingStyle(paper=toned, light_strokes=True),
            dataclasses.replace(PRESETS["ink"], paper=toned, light_strokes=True),
            dataclasses.replace(PRESETS["pencil"], paper=toned, light_strokes=True, ink=(0.1, 0.1, 0.12)),
        ]
        pictures = [renderer.render(style=style) for style in styles]
        renderer.set_style(dataclasses.replace(styles[0], paper=(1.0, 1.0, 1.0)))
        pictures.insert(0, plain_shading(renderer))
        assert renderer.stats["raster_passes"] == 1
        save("highlights.png", label_free_grid(pictures, columns=4), palette=True)

    # Stroke colours from the base colour: dark strokes a darker shade, light strokes a lighter
    # one, of a material colour (teapot) and of vertex colours (sphere).
    shades = HatchingStyle(surface="base", stroke_colors="shades", light_strokes=True)
    with Renderer((360, 240), style=shades) as renderer:
        renderer.set_material(Material(color=(0.85, 0.35, 0.2), specular=0.7, shininess=24.0))
        renderer.set_mesh(None)
        teapot = renderer.render()
    with Renderer((240, 240), style=shades) as renderer:
        sphere = trimesh.creation.icosphere(subdivisions=4)
        v = sphere.vertices
        rgb = np.stack([0.5 + 0.5 * v[:, 0], 0.45 + 0.3 * v[:, 1], 0.55 - 0.45 * v[:, 0]], axis=1)
        sphere.visual.vertex_colors = np.c_[np.round(rgb * 255), np.full(len(v), 255)].astype(np.uint8)
        renderer.set_material(Material(specular=0.5))
        renderer.set_mesh(sphere)
        save("colour.png", side_by_side([teapot, renderer.render(light=(0.6, 0.7, 0.5))]))

    # Outlines: every preset with them (top) and without (bottom), on one G-buffer; then the
    # teapot and a torus knot (someone else's UVs: u along the knot, v around it) in ink.
    with Renderer((240, 160)) as renderer:
        renderer.set_mesh(None)
        rows = [[renderer.render(style=dataclasses.replace(PRESETS[name], outline=on)) for name in HATCHING_PRESETS]
                for on in (True, False)]  # fmt: skip
        assert renderer.stats["raster_passes"] == 1
        save("outlines.png", label_free_grid(rows[0] + rows[1], columns=len(HATCHING_PRESETS)), palette=True)
    with Renderer((420, 300), style="ink") as renderer:
        renderer.set_mesh(None)
        teapot = renderer.render(light=(-0.6, 0.7, 0.6))
        renderer.set_mesh(torus_knot())
        knot = renderer.render(light=(0.5, 1.0, 1.0))
        save("outlined.png", side_by_side([teapot, knot]))

    brush_pictures()
    billboard_pictures()

    # The stroke texture's mip levels, each generated with 2-texel strokes, shown at texel size.
    texture = stroke_texture_for(HatchingStyle(texture_size=256, texture_levels=5))
    tiles = [np.repeat(level[..., :3], 1, axis=0) for level in texture.levels[:4]]
    save("stroke_levels.png", side_by_side(tiles))
    return 0


if __name__ == "__main__":
    sys.exit(main())
