"""The renderer: set up once, then many frames with no Vulkan object created per frame.

There is one render path: a scene (`set_scene`), of which one mesh (`set_mesh`) is the
one-object case. A frame is at most three recorded command buffers submitted together:
the raster pass drawing every object and the tile classification into one tile list per
group of objects (those sharing a style and specular terms; only when the geometry or the
camera changed since the last frame), and the frame graph's compute passes, each group's
own pass instances over its own tiles, with the readback copy (always). Changing lights
or style re-runs only the compute passes on the G-buffer and tile lists the renderer has
(vkhatch/plan/scene.py decides the groups).
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import vulkan as vk

import vkhatch.passes  # noqa: F401 - registers every built-in pass
from vkhatch.errors import DeviceError, InputError
from vkhatch.geometry.field_mesh import field_mesh
from vkhatch.gpu.commands import (
    CommandBuffer,
    Fence,
    TimestampQueries,
    download_image,
    submit_and_wait,
    upload_image,
)
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import FORMATS, Image, Sampler
from vkhatch.graph.frame_graph import FrameGraph
from vkhatch.graph.gbuffer import GBuffer
from vkhatch.graph.pass_interface import (
    FIRST,
    LAST,
    MESH_TEXTURE,
    OBJECT_ID,
    PER_GROUP,
    SHADOW_MAP,
    SHADOWS,
    ComputePass,
    FrameInputs,
)
from vkhatch.graph.registry import pass_class
from vkhatch.graph.tiles import TileLists
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.style_file import as_style
from vkhatch.model.camera import Camera
from vkhatch.model.light import Light, Lighting, Material, as_material
from vkhatch.model.mesh import MeshData
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.model.shadows import POINT_NEAR, tiles_of
from vkhatch.model.style import HatchingStyle
from vkhatch.plan.frame import Plan, plan_frame
from vkhatch.plan.scene import ScenePlan, fit_scene_camera, plan_scene
from vkhatch.plan.settings import LightSpec, MeshSource, as_lights, frame_settings, parse_size
from vkhatch.plan.shadows import ShadowTile, casting_lights, plan_shadow_tiles, tile_count
from vkhatch.rendering.billboards import cached_normal_map
from vkhatch.rendering.raster import BillboardDraw, DrawItem, GBufferRaster
from vkhatch.rendering.shadows import ShadowMaps


class Renderer:
    """Renders one image size. Reuse it for many frames; close it (or use `with`) when done.

    `effects` adds registered passes (vkhatch.graph.registry.register_pass) by name to every frame;
    `fuse_lighting` chooses lighting fused into the hatching pass (the default) or a pass of
    its own whose "light" image other passes can read.

    `quality` ("draft", "default", "high", "reference"; vkhatch/model/quality.py; by default the
    style's own `quality`, if any) sets the stroke filter, the threshold antialiasing and the
    supersampling; `supersample` (1, 2 or 4 per side) overrides the latter: the G-buffer and
    every pass run at that many times the size and the resolve pass box-filters the picture
    down. A renderer keeps its supersampling for its life."""

    def __init__(
        self,
        size: Sequence[int] = (1024, 768),
        style: HatchingStyle | None = None,
        device: str | int | None = None,
        validation: bool | None = None,
        context: GpuContext | None = None,
        extra_channels: Iterable[str] = (),
        effects: Iterable[str] = (),
        fuse_lighting: bool | None = None,
        quality: str | None = None,
        supersample: int | None = None,
    ) -> None:
        self.stats: Counter[str] = Counter()
        self._owns_context = context is None
        self.ctx = context if context is not None else GpuContext(device=device, validation=validation)
        self._resources: list = []
        try:
            self.width, self.height = parse_size(size, self.ctx.max_image_size)
            settings = frame_settings(as_style(style), quality, supersample)
            self.style, self.supersample = settings.style, settings.supersample
            self.shadow_size, self.shadow_radius = settings.shadow_map, settings.shadow_kernel
            self.render_size = parse_size((self.width * self.supersample, self.height * self.supersample))
            if max(self.render_size) > self.ctx.max_image_size:
                raise InputError(
                    f"image size {self.width}x{self.height} at {self.supersample}x{self.supersample} supersampling "
                    f"exceeds the device limit of {self.ctx.max_image_size} pixels per side"
                )
            self.plan: Plan = plan_frame(self.style, extra_channels, effects, fuse_lighting, self.supersample)
            self.material = Material()
            self.camera: Camera | None = None
            self.lighting = Lighting()
            self._fitted: tuple | None = None  # (geometry, camera) of the last scene without a camera
            self.scene: Scene | None = None  # the scene set_scene was given; None after set_mesh
            self._drawn: Scene | None = None  # what frames draw: `scene`, or set_mesh's one-object scene
            self.scene_plan: ScenePlan | None = None
            self._setup()
        except BaseException:
            self.close()
            raise
        self._auto_camera = True
        self._view = np.eye(4)
        self.lights: tuple[Light, ...] = (Light(),)
        self._gbuffer_valid = False
        self._tiles_valid = False
        self.timings_ms: dict[str, float] = {}
        self.dispatched: dict[str, int] = {}  # workgroups each pass of the last frame ran
        self._shadow_tiles: tuple[ShadowTile, ...] = ()
        self._caster_items: list[DrawItem] = []
        self._upload_lights()

    # -- set-up: the Vulkan objects of the renderer are made here (and in _grow_gbuffer) -------

    def _setup(self) -> None:
        ctx, (w, h) = self.ctx, self.render_size
        self.gbuffer = self._keep(GBuffer(ctx, w, h, self.plan.channels))
        self.raster = self._keep(GBufferRaster(self.gbuffer))
        self.tiles = self._keep(TileLists(ctx, w, h))
        self.graph = self._keep(FrameGraph(ctx, self.gbuffer, self.tiles, (self.width, self.height)))
        self.graph.set_scene_texture(MESH_TEXTURE, self.raster.texture, self.raster.sampler)
        # No light casts shadows: the passes bind a 1x1 placeholder (their SHADOWS code is left out).
        self.shadow_sampler = self._keep(Sampler(ctx))
        self.shadow_placeholder = self._keep(Image(ctx, 1, 1, FORMATS["r32f"].vk_format,
                                                   vk.VK_IMAGE_USAGE_SAMPLED_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                                   array=True))  # fmt: skip
        upload_image(ctx, self.shadow_placeholder, [np.ones((1, 1), np.float32)],
                     vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)  # fmt: skip
        self.graph.set_scene_texture(SHADOW_MAP, self.shadow_placeholder, self.shadow_sampler)
        self.shadow_maps: ShadowMaps | None = None  # made when a light first casts shadows
        self._shadows_on = False
        self._pass_instances: dict[tuple, ComputePass] = {}
        self._classified_groups: tuple | None = None
        self.passes = self._frame_passes(self.plan, self.style, None)
        self._configure_passes(self.passes)
        self.graph.build(self.passes)
        self.raster_queries = self._keep(TimestampQueries(ctx, 2))
        self.fence = self._keep(Fence(ctx))
        self.raster_cmd = self._keep(CommandBuffer(ctx))

    def _passes_for(
        self, plan: Plan, style: HatchingStyle | None = None, group: int | None = None
    ) -> list[ComputePass]:
        """The plan's pass objects, each made (for `style`, by default the renderer's) the
        first time a plan calls for it (per scene group: `group`)."""
        style = self.style if style is None else style
        passes = []
        for name in plan.passes:
            options = plan.options(name)
            group_here = group if pass_class(name).grouped() else None  # one instance draws every group
            key = (name, tuple(sorted(options.items())), group_here)
            if key not in self._pass_instances:
                instance = pass_class(name)(self.ctx, style, group=group_here, **options)
                self._pass_instances[key] = self._keep(instance)
                self.stats["passes_made"] += 1
            passes.append(self._pass_instances[key])
        return passes

    def _configure_passes(self, passes: Sequence[ComputePass]) -> None:
        """Tell every pass what its objects call for (`ComputePass.configure`): whether a
        material has specular (else the highlight code is left out), whether the object ids
        are rasterized."""
        plan = self.scene_plan
        for p in passes:
            if plan is not None and plan.groups:
                material = plan.groups[p.group or 0].material
            else:
                material = self.material
            p.configure(specular=material.specular > 0, object_ids=plan is not None and OBJECT_ID in plan.channels)
            if SHADOWS in p.constants:
                p.shadows, p.shadow_radius = self._shadows_on, self.shadow_radius

    def _keep(self, resource):
        self._resources.append(resource)
        return resource

    @property
    def stroke_pass(self) -> ComputePass | None:
        """The pass that draws the style's strokes (hatching or stroke lookup); None when a
        brush style paints without hatching."""
        return next((p for p in self.passes if p.draws_strokes and p.wanted(self.style, self.plan.request)), None)

    def _record_raster(self) -> None:
        with self.raster_cmd.record() as cmd:
            self.raster_queries.reset(cmd, 0, 2)
            self.raster_queries.write(cmd, 0)
            self.raster.record(cmd)
            self.raster_queries.write(cmd, 1)

    @property
    def mesh(self) -> MeshData | None:
        """The mesh drawn (a scene's first object's); None before any."""
        return self._drawn.objects[0].mesh if self._drawn is not None else None

    def _inputs(self, compute_pass: ComputePass) -> FrameInputs:
        """A pass's inputs: its group's style and material terms, or (a pass run once per frame,
        or frames of a stored G-buffer) the renderer's own."""
        plan = self.scene_plan
        group = plan.groups[compute_pass.group or 0] if plan is not None and plan.groups else None
        if group is None or compute_pass.runs != PER_GROUP:
            style, material = self.style, self.lighting.material
        else:
            style, material = group.style, group.material
        textured = group is not None and any(plan.scene.objects[i].mesh.texture is not None for i in group.objects)
        lighting = dataclasses.replace(self.lighting, material=material)
        width, height = self.render_size
        return FrameInputs(style=style, lighting=lighting, width=width, height=height, mesh_textured=textured,
                           supersample=self.supersample)  # fmt: skip

    # -- scene changes ----------------------------------------------------------------------

    def _check_open(self) -> None:
        if not self._resources:
            raise DeviceError("this renderer is closed")

    def _check_texture(self, mesh_data: MeshData) -> None:
        texture = mesh_data.texture
        if texture is not None and (texture.ndim != 3 or texture.shape[2] != 4 or texture.dtype != np.uint8):
            raise InputError(
                f"the mesh's texture must be an (H, W, 4) uint8 RGBA array, got {texture.dtype} {texture.shape}"
            )
        if mesh_data.texture is not None and max(mesh_data.texture.shape[:2]) > self.ctx.max_image_size:
            height, width = mesh_data.texture.shape[:2]
            raise InputError(
                f"the mesh's texture is {width}x{height} pixels, over the device limit of "
                f"{self.ctx.max_image_size} pixels per side"
            )

    def set_mesh(self, mesh: MeshSource) -> None:
        """Load a mesh (path, trimesh, MeshData, or None for the teapot) and draw it as a
        one-object scene in the renderer's style, material, lights and camera; re-rasterizes
        next frame."""
        self._check_open()
        mesh_data = load_mesh(mesh)
        obj = SceneObject(mesh_data, style=self.style, material=self.material, name=mesh_data.name or "mesh")
        camera = None if self._auto_camera else self.camera
        self._draw(Scene((obj,), lights=self.lights, camera=camera), given=False)

    def set_camera(self, camera: Camera | None) -> None:
        """A fixed camera, or None to frame the mesh automatically."""
        self._check_open()
        if camera is not None and not isinstance(camera, Camera):
            raise InputError(f"camera must be a vkhatch.Camera or None, got {type(camera).__name__} {camera!r}")
        if self._drawn is not None:
            self._redraw(dataclasses.replace(self._drawn, camera=camera))
            self._gbuffer_valid = False  # rasterized again, the same camera too (benchmarks and soaks rely on it)
            return
        self._auto_camera = camera is None  # a stored G-buffer's frames: the camera gives the lights' view
        if camera is not None:
            self._apply_camera(camera)
        self._gbuffer_valid = False

    def _apply_camera(self, camera: Camera) -> None:
        self.camera = camera
        self._view = self.raster.set_camera(camera)
        self._upload_lights()

    def set_lights(self, lights: LightSpec) -> None:
        """Relight: only the compute passes run again."""
        self._check_open()
        lights = as_lights(lights)
        tile_count(lights)  # refused (too many shadow-map layers) before anything is stored
        lighting = self._lighting_for(lights)  # refused (e.g. too many lights) before anything is stored
        self.lights, self.lighting = lights, lighting
        if self._drawn is not None:
            self._drawn = dataclasses.replace(self._drawn, lights=lights)
            self.scene = self._drawn if self.scene is not None else None
        self._update_shadows()

    def set_material(self, material: Material) -> None:
        """Specular strength and shininess re-run only the compute passes; a new base colour
        is part of the G-buffer, so it re-rasterizes when the style draws with base colours."""
        self._check_open()
        material = as_material(material)
        if self._drawn is not None:  # every object of the scene
            old, self.material = self.material, material
            try:
                self._redraw(self._drawn.with_every_object(material=material))
            except BaseException:
                self.material = old
                raise
            return
        self.material = material
        self._configure_passes(self.passes)  # specular turned on or off: another variant
        self.graph.update(self.passes)
        self._upload_lights()

    def _lighting_for(self, lights: Sequence[Light]) -> Lighting:
        view_lights = np.array([light.view_space(self._view) for light in lights]).reshape(-1, 8)
        layer = 0
        for row, light in zip(view_lights, lights, strict=True):  # each casting light's shadow-map layers
            count = tiles_of(light)
            if count:
                row[6], row[7] = layer + 1, count
            layer += count
        tiles = self._shadow_tiles if self._shadows_on else ()
        return Lighting(lights=view_lights, material=self.material, view_tan=self._view_tan(),
                        shadow_tiles=self._shadow_rows(tiles), shadow_size=self.shadow_size,
                        depth_terms=self.gbuffer.depth_terms)  # fmt: skip

    def _shadow_rows(self, tiles: Sequence[ShadowTile]) -> np.ndarray:
        """Lighting.shadow_tiles for the camera: view -> each layer's light view, its frame and
        its texel's depth (vkhatch/model/shadows.py)."""
        if not tiles:
            return np.zeros((0, 24))
        to_world = np.linalg.inv(self._view)
        rows = []
        for tile in tiles:
            to_light = tile.view @ to_world
            if tile.perspective:
                unit = 2.0 / self.shadow_size  # times d / far in the shader
            else:
                unit = 2.0 / min(tile.scale) / self.shadow_size / tile.far
            frame = (*tile.scale, 1.0 / tile.far, 1.0 if tile.perspective else 0.0)
            near = POINT_NEAR if tile.perspective else 0.0
            rows.append([*to_light.reshape(-1), *frame, unit, near, 0.0, 0.0])
        return np.array(rows)

    def _update_shadows(self) -> None:
        """Plan the shadow-map layers of what is drawn under the current lights (after a scene,
        camera or light change): the passes' SHADOWS variant, the map they bind, the casters;
        then write every pass's parameters. Layers are rendered by `render`, only where stale."""
        tiles: tuple[ShadowTile, ...] = ()
        if self._drawn is not None and self.scene_plan is not None and casting_lights(self.lights):
            plan = self.scene_plan
            tiles = plan_shadow_tiles(self._drawn, plan.drawn, plan.camera, self.width / self.height)
        on = bool(tiles)
        if on:
            if self.shadow_maps is None:
                self.shadow_maps = ShadowMaps(self.ctx, self.shadow_size, self.raster.white, self.raster.sampler)
            self.shadow_maps.ensure_layers(len(tiles))
            view = self.scene_plan.camera.view_matrix()
            self._caster_items = [self._draw_item(o, i + 1, view) for i, o in enumerate(self._drawn.objects)]
        else:
            self._caster_items = []
        self._shadow_tiles = tiles
        if on != self._shadows_on:
            self._shadows_on = on
            self._configure_passes(self.passes)
        image = self.shadow_maps.image if on else self.shadow_placeholder
        self.graph.set_scene_texture(SHADOW_MAP, image, self.shadow_sampler)
        self.graph.update(self.passes)
        if not on and self.shadow_maps is not None:  # no light casts any more: the maps go
            self.ctx.wait_idle()
            self.shadow_maps.close()
            self.shadow_maps = None
        self._upload_lights()

    def _upload_lights(self) -> None:
        self.lighting = self._lighting_for(self.lights)
        self.graph.write_params(self._inputs)

    def _view_tan(self) -> tuple[float, float]:
        if self.camera is None:
            return (1.0, 1.0)
        tan_y = math.tan(math.radians(self.camera.fov_y_deg) / 2)
        return (tan_y * self.width / self.height, tan_y)

    def set_view_lighting(self, lights: np.ndarray, view_tan: Sequence[float] | None = None) -> None:
        """Lights given directly in view space, (L, 8) as `Light.view_space` makes them, and
        tan(fov/2) in x and y: how stored G-buffers carry their lighting."""
        self._check_open()
        tan = tuple(view_tan) if view_tan is not None else self.lighting.view_tan
        self.lighting = Lighting(
            lights=lights, material=self.material, view_tan=tan, depth_terms=self.gbuffer.depth_terms
        )
        self.graph.write_params(self._inputs)

    def set_style(self, style: HatchingStyle | str | Path) -> None:
        """Restyle: only the compute passes run again. Data changes (stroke looks, colours,
        intervals, seeds) reuse every Vulkan object; a scheme the renderer has not used yet
        makes its pass once; a new stroke-texture size or filter variant re-records; a style
        that needs a G-buffer channel the renderer lacks adds it to the G-buffer once."""
        self._check_open()
        style = as_style(style)
        if self._drawn is not None:  # every object of the scene
            self._redraw(self._drawn.with_every_object(style=style))
            return
        plan = plan_frame(style, self.plan.extra_channels, self.plan.effects, self.plan.fuse_lighting, self.supersample)
        self._check_styles([style])
        if set(plan.channels) - set(self.gbuffer.channels):
            self._grow_gbuffer(plan.channels)  # e.g. the first style that draws with base colours
        passes = self._frame_passes(plan, style, None)  # may make a pass; nothing is changed yet if that fails
        self.style, self.plan = style, plan
        self._use_passes(passes, None)
        self.graph.write_params(self._inputs)

    # -- scenes -----------------------------------------------------------------------------

    def set_scene(self, scene: Scene) -> None:
        """Draw a scene: several objects, each in its own style, in one frame.

        What runs again follows from what changed since the last scene (docs/scenes.md):
        styles or specular terms only: the compute passes (and the classification when the
        objects' groups changed), no rasterization; objects' meshes, transforms, colours or
        the camera: rasterization too. A style no group had before makes only its passes."""
        self._check_open()
        if not isinstance(scene, Scene):
            raise InputError(f"scene must be a vkhatch.Scene, got {type(scene).__name__} {scene!r}")
        self._draw(scene, given=True)

    def _check_styles(self, styles: Iterable[HatchingStyle]) -> None:
        """Refuse, before anything changes, a style that a pass its frame plans cannot draw
        (`ComputePass.check_style`: a stroke image that cannot be read, a bad brush)."""
        for style in dict.fromkeys(styles):
            plan = plan_frame(style, (), self.plan.effects, self.plan.fuse_lighting, self.supersample)
            for name in plan.passes:
                pass_class(name).check_style(style)

    def _redraw(self, scene: Scene) -> None:
        """Draw a changed version of what is drawn (restyled, moved, relit, ...)."""
        self._draw(scene, given=self.scene is not None)

    def _draw(self, scene: Scene, given: bool) -> None:
        """Make `scene` what frames draw (`given`: set_scene's, else set_mesh's one-object
        scene). Everything is checked before anything changes."""
        for obj in scene.objects:  # refused before anything changes
            self._check_texture(obj.mesh)
            if obj.style.uv == "field" and obj.mesh.texture is not None and obj.billboard is None:
                raise InputError(
                    f"uv = 'field' draws mesh {obj.mesh.name!r} with UVs of its own, but its base-colour texture "
                    "is mapped by the mesh's UVs: use uv = 'mesh' for a textured mesh"
                )
        self._check_styles(obj.style for obj in scene.objects)
        lights = as_lights(scene.lights)
        tile_count(lights)  # too many shadow-map layers: refused here
        plan = plan_scene(scene, (self.width, self.height), self.plan.extra_channels, self.plan.effects,
                          self.plan.fuse_lighting, self.supersample, self._fitted_camera(scene))  # fmt: skip
        self._lighting_for(lights)  # e.g. nine lights: refused here
        first = plan.groups[0] if plan.groups else None
        style = first.style if first is not None else scene.objects[0].style
        base = dataclasses.replace(first.plan if first is not None else self.plan, channels=plan.channels)
        old = self.scene_plan
        if set(plan.channels) - set(self.gbuffer.channels):
            self._grow_gbuffer(plan.channels)  # e.g. the first scene with several groups (object ids)
            old = None  # rasterized again
        self._drawn, self.scene_plan, self.style, self.plan = scene, plan, style, base
        self.scene = scene if given else None
        self.lights = lights
        # Geometry: what the raster pass draws.
        view = plan.camera.view_matrix()
        items = [self._draw_item(scene.objects[i], i + 1, view) for i in plan.drawn]
        self._record_raster_for(items)
        self._auto_camera = scene.camera is None
        geometry = self._geometry_key(scene, plan)
        if old is None or geometry != self._geometry_key(old.scene, old):
            self._gbuffer_valid = False
        # Groups: which pass instances draw which objects.
        grouped = plan.grouped
        self.graph.set_group_count(len(plan.groups) if grouped else 0)
        table = tuple(0xFFFFFFFF if plan.group_of(i) is None else plan.group_of(i) for i in range(len(scene.objects)))
        if (grouped, table) != self._classified_groups:
            self.tiles.set_object_groups(table)
            self._classified_groups = (grouped, table)
            self._tiles_valid = False
        self._use_passes(self._frame_passes(base, style, plan), plan)
        self.graph.set_scene_texture(MESH_TEXTURE, self.raster.texture, self.raster.sampler)
        for group in plan.groups if grouped else ():  # each group's brush samples its own mesh's texture
            texture = self.raster.texture_of(drawn_mesh(scene.objects[group.objects[0]]))
            self.graph.set_scene_texture(MESH_TEXTURE, texture, self.raster.sampler, group.index)
        self._apply_camera(plan.camera)  # writes every pass's parameters
        self._update_shadows()

    def _frame_passes(self, base: Plan, style: HatchingStyle, plan: ScenePlan | None) -> list[ComputePass]:
        """The frame's pass instances in order: the passes run once first (the paper), each
        group's passes over its tiles (a stored G-buffer's frames: `base`'s, in the renderer's
        style), the passes run once last (the resolve of a supersampled frame)."""
        once = {runs: tuple(n for n in base.passes if pass_class(n).runs == runs) for runs in (FIRST, LAST)}
        passes = self._passes_for(dataclasses.replace(base, passes=once[FIRST]), style)
        if plan is None:
            groups = [(base, style, None)]
        else:
            groups = [(g.plan, g.style, g.index if plan.grouped else None) for g in plan.groups]
        for group_plan, group_style, index in groups:
            own = tuple(n for n in group_plan.passes if pass_class(n).runs == PER_GROUP)
            passes += [p for p in self._passes_for(dataclasses.replace(group_plan, passes=own), group_style, index)
                       if p not in passes]  # fmt: skip
        return passes + self._passes_for(dataclasses.replace(base, passes=once[LAST]), style)

    def _use_passes(self, passes: list[ComputePass], plan: ScenePlan | None) -> None:
        """Give each pass its style and variant; rebuild the graph where anything changed."""
        for compute_pass in passes:
            once = compute_pass.runs != PER_GROUP or plan is None or not plan.groups
            compute_pass.set_style(self.style if once else plan.groups[compute_pass.group or 0].style)
        self._configure_passes(passes)
        self.passes = passes
        self.graph.update(self.passes)

    def _fitted_camera(self, scene: Scene) -> Camera | None:
        """The camera framing a scene without one, fitted over every vertex once per geometry
        (meshes and transforms) and kept: restyling or relighting the scene reuses it."""
        if scene.camera is not None:
            return None
        key = tuple((o.mesh, o.transform.tobytes()) for o in scene.objects)  # the meshes held: ids stay theirs
        if self._fitted is None or self._fitted[0] != key:
            self._fitted = (key, fit_scene_camera(scene, self.width / self.height))
        return self._fitted[1]

    def _draw_item(self, obj: SceneObject, object_id: int, view: np.ndarray) -> DrawItem:
        """An object as the raster pass draws it; a billboard turned for the camera, with its
        normal map (evaluated once per billboard: the primitives' pass runs on this device)."""
        if obj.billboard is None:
            return DrawItem(drawn_mesh(obj), obj.transform, obj.material.color, object_id)
        board = obj.billboard
        extra = BillboardDraw(
            cached_normal_map(board, self.ctx), board.texture_transform(), board.height, board.coverage
        )
        return DrawItem(obj.mesh, board.transform_for(view), obj.material.color, object_id, extra)

    @staticmethod
    def _geometry_key(scene: Scene, plan: ScenePlan) -> tuple:
        """What the G-buffer depends on: the drawn objects' meshes and transforms, their
        colours where the base colour is rasterized, and the camera."""
        coloured = "base_color" in plan.channels
        objects = tuple(
            (
                id(drawn_mesh(scene.objects[i])),
                scene.objects[i].transform.tobytes(),
                scene.objects[i].material.color if coloured else None,
            )
            for i in plan.drawn
        )
        camera = plan.camera
        return objects, (camera.eye, camera.target, camera.up, camera.fov_y_deg, camera.near, camera.far)

    def _record_raster_for(self, items: list[DrawItem]) -> None:
        if self.raster.set_objects(items) or not self.raster_cmd.recorded:
            self._record_raster()  # no object in view: a render pass that only clears

    def set_object_style(self, which: int | str, style: HatchingStyle | str | Path) -> None:
        """Restyle one object of the scene (by index or name): only compute passes run again."""
        self._redraw(self._replace_object(which, style=as_style(style)))

    def set_object_transform(self, which: int | str, transform) -> None:
        """Move one object of the scene: the next frame re-rasterizes. A billboard's transform
        follows the camera: move it with `move_billboard` (refused here, in one line)."""
        obj = self._scene_object(which)
        if obj.billboard is not None:
            raise InputError(
                f"object {obj.name!r} is a billboard, turned for the camera every frame: "
                "move it with move_billboard(which, position)"
            )
        self._redraw(self._replace_object(which, transform=transform))

    def move_billboard(self, which: int | str, position) -> None:
        """Move a billboard of the scene to `position` (world space; its drawing, shape,
        normal map and facing stay): the next frame re-rasterizes."""
        obj = self._scene_object(which)
        if obj.billboard is None:
            raise InputError(f"object {obj.name!r} is not a billboard: move it with set_object_transform")
        board = obj.billboard.moved_to(position)
        self._redraw(self._replace_object(which, billboard=board, transform=board.transform_for(None)))

    def add_object(self, obj: SceneObject) -> None:
        """Add an object to the scene: re-rasterizes; a style new to the scene makes only its passes."""
        if self.scene is None:
            raise InputError("add_object needs a scene: call set_scene() first")
        self._redraw(dataclasses.replace(self.scene, objects=(*self.scene.objects, obj)))

    def _object_index(self, which: int | str) -> int:
        """The index of a scene object given by name or index (negative counts from the end)."""
        if self.scene is None:
            raise InputError("this renderer has no scene: call set_scene() first")
        names = [o.name for o in self.scene.objects]
        if isinstance(which, str):
            if which not in names:
                raise InputError(f"the scene has no object named {which!r}; it has {', '.join(names)}")
            return names.index(which)
        if isinstance(which, int) and not isinstance(which, bool) and -len(names) <= which < len(names):
            return which % len(names)
        raise InputError(f"object must be a name or an index below {len(names)}, got {which!r}")

    def _scene_object(self, which: int | str) -> SceneObject:
        index = self._object_index(which)  # first: without a scene it says so (self.scene is None)
        return self.scene.objects[index]

    def _replace_object(self, which: int | str, **changes) -> Scene:
        index = self._object_index(which)
        objects = list(self.scene.objects)
        objects[index] = dataclasses.replace(objects[index], **changes)  # checked again by __post_init__
        return dataclasses.replace(self.scene, objects=tuple(objects))

    def _grow_gbuffer(self, channels: Iterable[str]) -> None:
        """Allocate the G-buffer channels a plan needs that the renderer lacks (once per new
        channel, not per frame). Only the new images, the raster pass's render target and its
        pipelines are made: the channels already allocated, the pass instances, the frame
        graph's pipelines and the tile lists are kept (a pass that now reads a new channel is
        rebound by FrameGraph.update). The G-buffer only grows, to the union of what the
        renderer's plans have asked for; the next frame rasterizes again."""
        self.ctx.wait_idle()  # the recorded raster pass names the render target replaced here
        added = self.gbuffer.grow(channels)
        try:
            self.raster.retarget()
        except BaseException:
            self.gbuffer.shrink(added)
            raise
        self._record_raster()
        self._gbuffer_valid = False

    def load_gbuffer(self, arrays: dict[str, np.ndarray]) -> None:
        """Use stored G-buffer channels (e.g. a snapshot) instead of rasterizing a mesh."""
        self._check_open()
        self.gbuffer.upload(arrays)
        self._gbuffer_valid = True
        self._tiles_valid = False

    # -- frames -----------------------------------------------------------------------------

    @property
    def view_lights(self) -> np.ndarray:
        """The lights as the compute passes get them: (L, 8), see `Light.view_space`."""
        return self.lighting.lights.copy()

    def render(self, light: LightSpec | None = None, style: HatchingStyle | str | Path | None = None) -> np.ndarray:
        """One frame as an (height, width, 3) uint8 RGB array."""
        self._check_open()
        if light is not None:
            light = as_lights(light)
            self._lighting_for(light)  # refused (e.g. nine lights) before the style changes anything
        if style is not None:
            self.set_style(style)
        if light is not None:
            self.set_lights(light)
        commands = [self.graph.command]
        rasterized = not self._gbuffer_valid
        if rasterized:
            if self._drawn is None:
                raise InputError("nothing to render: call set_mesh() or load_gbuffer() first")
            commands[:0] = [self.raster_cmd, self.graph.classify_command]
        elif not self._tiles_valid or self.graph.classify_needed:  # e.g. the first style with outlines
            commands.insert(0, self.graph.classify_command)
        shadowed = []
        if self._shadows_on:  # only the layers whose frustum or casters changed
            shadowed = self.shadow_maps.stale(self._shadow_tiles, self._caster_items)
            if shadowed:
                commands.insert(0, self.shadow_maps.record(self._shadow_tiles, self._caster_items, shadowed))
        submit_and_wait(self.ctx, commands, self.fence)
        self.graph.classify_needed = False
        self._record_timings(rasterized=rasterized, classified=len(commands) - bool(shadowed) > 1)
        if shadowed:
            self.stats["shadow_maps"] += len(shadowed)
            self.timings_ms["shadow_maps"] = self.shadow_maps.read_ms()
        self._gbuffer_valid = self._tiles_valid = True
        self.stats["frames"] += 1
        self.dispatched = self.graph.dispatched()
        return self.graph.picture()  # supersampled: the resolve pass's output-size corner

    def _record_timings(self, rasterized: bool, classified: bool) -> None:
        if rasterized:
            self.stats["raster_passes"] += 1
        timings = self.graph.timings_ms()
        if classified:
            timings["classify"] = self.graph.classify_ms()
        if rasterized:
            start, end = self.raster_queries.read_ns(0, 2)
            timings["raster"] = float(end - start) / 1e6
        self.timings_ms = timings

    def gbuffer_arrays(self) -> dict[str, np.ndarray]:
        """Copies of the G-buffer channels of the last frame."""
        self._check_open()
        return self.gbuffer.download()

    def image_arrays(self, name: str) -> np.ndarray:
        """A copy of an image of the last frame by name: a transient ("light") or the picture.
        A transient holds what the passes wrote: pixels of tiles no pass covered (no surface
        there) are left as the memory was, not cleared."""
        self._check_open()
        image = self.graph.images[name]
        fmt = next(f for f in FORMATS.values() if f.vk_format == image.vk_format)
        return download_image(self.ctx, image, vk.VK_IMAGE_LAYOUT_GENERAL, fmt.dtype, fmt.channels)

    # -- teardown ---------------------------------------------------------------------------

    def close(self) -> None:
        """Release every Vulkan object of this renderer (and its context if it made one).
        Work still in flight (a frame interrupted by a signal) is waited for first; a device
        whose work timed out is abandoned by the context instead."""
        if self._resources and not self.ctx.stalled:
            self.ctx.wait_idle()
        if self.__dict__.get("shadow_maps") is not None:
            self.shadow_maps.close()
            self.shadow_maps = None
        for resource in reversed(self._resources):
            resource.close()
        self._resources.clear()
        if self._owns_context:
            self.ctx.close()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def render(
    mesh: MeshSource = None,
    size: Sequence[int] = (1024, 768),
    light: LightSpec | None = None,
    style: HatchingStyle | str | Path | None = None,
    camera: Camera | None = None,
    device: str | int | None = None,
    material: Material | None = None,
    quality: str | None = None,
) -> np.ndarray:
    """Render one picture: (height, width, 3) uint8 RGB. For many frames use a Renderer.

    `style` is a HatchingStyle, a preset name ("pencil") or a style-file path; `quality` a
    quality preset ("draft", "default", "high", "reference")."""
    # Bad input fails here, before any device work.
    mesh_data = load_mesh(mesh)
    style = as_style(style)
    material = as_material(material)
    lights = as_lights(light) if light is not None else None
    if camera is not None and not isinstance(camera, Camera):
        raise InputError(f"camera must be a vkhatch.Camera, got {type(camera).__name__} {camera!r}")
    parse_size(size)
    frame_settings(style, quality)  # a bad quality fails here
    with Renderer(size, style=style, device=device, quality=quality) as renderer:
        renderer.set_material(material)
        renderer.set_mesh(mesh_data)
        if camera is not None:
            renderer.set_camera(camera)
        return renderer.render(light=lights)


def drawn_mesh(obj: SceneObject) -> MeshData:
    """The mesh the raster pass draws for an object: with `uv = "field"`, its soup with the
    field's UVs (made once per mesh, vkhatch/geometry/field_mesh.py); else the object's own."""
    if obj.style.uv == "field" and obj.billboard is None:
        return field_mesh(obj.mesh)
    return obj.mesh
