"""The renderer: set up once, then many frames with no Vulkan object created per frame.

A frame is at most two recorded command buffers submitted together: the raster
pass (only when the mesh or camera changed since the last frame) and the compute
passes with the readback copy (always). Changing lights or style re-runs only the
compute passes on the G-buffer the renderer already has.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import trimesh
import vulkan as vk

from vkhatch.errors import DeviceError, InputError
from vkhatch.gbuffer import GBuffer
from vkhatch.gpu.commands import (
    CommandBuffer,
    Fence,
    TimestampQueries,
    copy_image_to_buffer,
    image_barrier,
    memory_barrier,
    submit_and_wait,
)
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Buffer, Image
from vkhatch.passes.base import OUTPUT_FORMAT
from vkhatch.passes.lookup import single_strokes_for
from vkhatch.passes.params import Lighting
from vkhatch.plan import Plan, plan_frame
from vkhatch.raster import GBufferRaster
from vkhatch.scene import Camera, Light, Material, MeshData, fit_camera, load_mesh
from vkhatch.style import HatchingStyle

MeshSource = str | Path | trimesh.Trimesh | MeshData | None
LightSpec = Light | Sequence[float] | Iterable[Light | Sequence[float]]

MAX_PASSES = 4  # timestamp queries are allocated for this many compute passes
RASTER_QUERY = 0  # queries 0 and 1 time the raster pass; compute passes and readback follow


def parse_size(size: Sequence[int], max_size: int | None = None) -> tuple[int, int]:
    """(width, height) as positive ints no larger than the device allows."""
    try:
        width, height = (int(v) for v in size)
        if (width, height) != tuple(size):
            raise ValueError
    except (TypeError, ValueError):
        raise InputError(f"size must be two whole numbers (width, height), got {size!r}") from None
    if width <= 0 or height <= 0:
        raise InputError(f"image size must be positive, got {width}x{height}")
    if max_size is not None and max(width, height) > max_size:
        raise InputError(f"image size {width}x{height} exceeds the device limit of {max_size} pixels per side")
    return width, height


def as_lights(spec: LightSpec | None) -> tuple[Light, ...]:
    """A Light, a direction (x, y, z), or a list of either."""
    if spec is None:
        return (Light(),)
    if isinstance(spec, Light):
        return (spec,)
    items = list(spec)
    if len(items) in (3, 4) and all(isinstance(v, (int, float, np.number)) for v in items):
        return (_light_from_numbers(items),)
    return tuple(item if isinstance(item, Light) else _light_from_numbers(list(item)) for item in items)


def _light_from_numbers(values: list) -> Light:
    """(x, y, z) or (x, y, z, intensity)."""
    if len(values) not in (3, 4):
        raise InputError(f"a light is (x, y, z) or (x, y, z, intensity), got {values!r}")
    direction = tuple(float(v) for v in values[:3])
    return Light(direction=direction, intensity=float(values[3])) if len(values) == 4 else Light(direction=direction)


class Renderer:
    """Renders one image size. Reuse it for many frames; close it (or use `with`) when done."""

    def __init__(
        self,
        size: Sequence[int] = (1024, 768),
        style: HatchingStyle | None = None,
        device: str | int | None = None,
        validation: bool | None = None,
        context: GpuContext | None = None,
        extra_channels: Iterable[str] = (),
    ) -> None:
        self._owns_context = context is None
        self.ctx = context if context is not None else GpuContext(device=device, validation=validation)
        self._resources: list = []
        try:
            self.width, self.height = parse_size(size, self.ctx.max_image_size)
            self.style = style or HatchingStyle()
            self.plan: Plan = plan_frame(self.style, extra_channels)
            self.material = Material()
            self.camera: Camera | None = None
            self.lighting = Lighting()
            self._setup()
        except BaseException:
            self.close()
            raise
        self.mesh: MeshData | None = None
        self._auto_camera = True
        self._view = np.eye(4)
        self.lights: tuple[Light, ...] = (Light(),)
        self._gbuffer_valid = False
        self.stats: Counter[str] = Counter()
        self.timings_ms: dict[str, float] = {}
        self._upload_lights()

    # -- set-up: every Vulkan object of the renderer is made here ------------------------------

    def _setup(self) -> None:
        ctx, w, h = self.ctx, self.width, self.height
        self.gbuffer = GBuffer(ctx, w, h, self.plan.channels)
        self._resources.append(self.gbuffer)
        self.raster = GBufferRaster(self.gbuffer)
        self._resources.append(self.raster)
        usage = vk.VK_IMAGE_USAGE_STORAGE_BIT | vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT
        self.output = self._keep(Image(ctx, w, h, OUTPUT_FORMAT, usage))
        self.readback = self._keep(Buffer(ctx, w * h * 4, vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT, host=True))
        self._pass_instances: dict[type, object] = {}
        self.passes = self._passes_for(self.plan)
        self.queries = self._keep(TimestampQueries(ctx, 2 + 2 * MAX_PASSES + 2))
        self.fence = self._keep(Fence(ctx))
        self.raster_cmd = self._keep(CommandBuffer(ctx))
        self.compute_cmd = self._keep(CommandBuffer(ctx))
        self._record_compute()

    def _passes_for(self, plan: Plan) -> list:
        """The plan's pass objects, each made the first time a style calls for it."""
        if len(plan.passes) > MAX_PASSES:
            raise InputError(f"at most {MAX_PASSES} compute passes per frame, the plan has {len(plan.passes)}")
        passes = []
        for cls in plan.passes:
            if cls not in self._pass_instances:
                compute_pass = self._keep(cls(self.ctx, self.gbuffer, self.output, self.style))
                compute_pass.set_lighting(self.lighting)
                self._pass_instances[cls] = compute_pass
            passes.append(self._pass_instances[cls])
        return passes

    def _keep(self, resource):
        self._resources.append(resource)
        return resource

    def _record_raster(self) -> None:
        with self.raster_cmd.record() as cmd:
            self.queries.reset(cmd, RASTER_QUERY, 2)
            self.queries.write(cmd, RASTER_QUERY)
            self.raster.record(cmd)
            self.queries.write(cmd, RASTER_QUERY + 1)

    def _record_compute(self) -> None:
        compute = vk.VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT
        transfer = vk.VK_PIPELINE_STAGE_TRANSFER_BIT
        with self.compute_cmd.record() as cmd:
            self.queries.reset(cmd, 2, self.queries.count - 2)
            # The previous frame's readback copy is done reading the output image.
            memory_barrier(cmd, transfer, compute, vk.VK_ACCESS_TRANSFER_READ_BIT, vk.VK_ACCESS_SHADER_WRITE_BIT)
            image_barrier(
                cmd, self.output, vk.VK_IMAGE_LAYOUT_UNDEFINED, vk.VK_IMAGE_LAYOUT_GENERAL,
                transfer, compute, 0, vk.VK_ACCESS_SHADER_WRITE_BIT,
            )  # fmt: skip
            for i, compute_pass in enumerate(self.passes):
                self.queries.write(cmd, 2 + 2 * i)
                compute_pass.record(cmd)
                self.queries.write(cmd, 3 + 2 * i)
                memory_barrier(cmd, compute, compute | transfer, vk.VK_ACCESS_SHADER_WRITE_BIT,
                               vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_TRANSFER_READ_BIT)  # fmt: skip
            first = 2 + 2 * len(self.passes)
            self.queries.write(cmd, first)
            image_barrier(
                cmd, self.output, vk.VK_IMAGE_LAYOUT_GENERAL, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                compute, transfer, vk.VK_ACCESS_SHADER_WRITE_BIT, vk.VK_ACCESS_TRANSFER_READ_BIT,
            )  # fmt: skip
            copy_image_to_buffer(cmd, self.output, self.readback)
            self.queries.write(cmd, first + 1)
            memory_barrier(
                cmd,
                transfer,
                vk.VK_PIPELINE_STAGE_HOST_BIT,
                vk.VK_ACCESS_TRANSFER_WRITE_BIT,
                vk.VK_ACCESS_HOST_READ_BIT,
            )

    # -- scene changes ----------------------------------------------------------------------

    def set_mesh(self, mesh: MeshSource) -> None:
        """Load a mesh (path, trimesh, MeshData, or None for the teapot); re-rasterizes next frame."""
        self.mesh = load_mesh(mesh)
        if self.raster.set_mesh(self.mesh) or not self.raster_cmd.recorded:
            self._record_raster()
        if self._auto_camera:
            self._apply_camera(fit_camera(self.mesh, self.width / self.height))
        self._gbuffer_valid = False

    def set_camera(self, camera: Camera | None) -> None:
        """A fixed camera, or None to frame the mesh automatically."""
        self._auto_camera = camera is None
        if camera is None and self.mesh is not None:
            camera = fit_camera(self.mesh, self.width / self.height)
        if camera is not None:
            self._apply_camera(camera)
        self._gbuffer_valid = False

    def _apply_camera(self, camera: Camera) -> None:
        self.camera = camera
        self._view = self.raster.set_camera(camera)
        self._upload_lights()

    def set_lights(self, lights: LightSpec) -> None:
        """Relight: only the compute passes run again."""
        self.lights = as_lights(lights)
        self._upload_lights()

    def set_material(self, material: Material) -> None:
        """Specular strength and shininess re-run only the compute passes; a new base colour
        is part of the G-buffer, so it re-rasterizes when the style draws with base colours."""
        if material.color != self.material.color:
            self.raster.set_material_color(material.color)
            if "base_color" in self.gbuffer.images:
                self._gbuffer_valid = False
        self.material = material
        self._upload_lights()

    def _upload_lights(self) -> None:
        lights = np.array([light.view_space(self._view) for light in self.lights]).reshape(-1, 8)
        self.set_view_lighting(lights, self._view_tan())

    def _view_tan(self) -> tuple[float, float]:
        if self.camera is None:
            return (1.0, 1.0)
        tan_y = math.tan(math.radians(self.camera.fov_y_deg) / 2)
        return (tan_y * self.width / self.height, tan_y)

    def set_view_lighting(self, lights: np.ndarray, view_tan: Sequence[float] | None = None) -> None:
        """Lights given directly in view space, (L, 8) as `Light.view_space` makes them, and
        tan(fov/2) in x and y: how stored G-buffers carry their lighting."""
        tan = tuple(view_tan) if view_tan is not None else self.lighting.view_tan
        self.lighting = Lighting(lights=lights, material=self.material, view_tan=tan)
        for compute_pass in self.passes:
            compute_pass.set_lighting(self.lighting)

    def set_style(self, style: HatchingStyle) -> None:
        """Restyle: only the compute passes run again. Data changes (stroke looks, colours,
        intervals, seeds) reuse every Vulkan object; a scheme the renderer has not used yet
        makes its pass once; a new stroke-texture size or filter variant re-records; a style
        that needs a G-buffer channel the renderer lacks rebuilds the G-buffer once."""
        if style.scheme == "lookup":
            single_strokes_for(style)  # a missing or unreadable stroke image fails here, before any change
        plan = plan_frame(style, self.plan.extra_channels)
        if set(plan.channels) - set(self.gbuffer.channels):
            self._rebuild(style, plan)  # e.g. the first style that draws with base colours
            return
        passes = self._passes_for(plan)  # may make a pass; nothing is changed yet if that fails
        rerecord = plan.passes != self.plan.passes
        self.style, self.plan, self.passes = style, plan, passes
        for compute_pass in self.passes:
            rerecord |= compute_pass.set_style(style)
        if rerecord:
            self._record_compute()

    def _rebuild(self, style: HatchingStyle, plan: Plan) -> None:
        """Re-create the G-buffer and everything over it for a plan that needs more channels
        (once per new channel set, not per frame); the next frame rasterizes again."""
        self.ctx.wait_idle()
        for resource in reversed(self._resources):
            resource.close()
        self._resources.clear()
        self.style, self.plan = style, plan
        try:
            self._setup()
        except BaseException:
            for resource in reversed(self._resources):  # leave a closed renderer, not a broken one
                resource.close()
            self._resources.clear()
            raise
        self.raster.set_material_color(self.material.color)
        if self.mesh is not None:
            self.raster.set_mesh(self.mesh)
            self._record_raster()
        if self.camera is not None:
            self._apply_camera(self.camera)
        self._upload_lights()
        self._gbuffer_valid = False

    def load_gbuffer(self, arrays: dict[str, np.ndarray]) -> None:
        """Use stored G-buffer channels (e.g. a snapshot) instead of rasterizing a mesh."""
        self.gbuffer.upload(arrays)
        self._gbuffer_valid = True

    # -- frames -----------------------------------------------------------------------------

    @property
    def view_lights(self) -> np.ndarray:
        """The lights as the compute passes get them: (L, 8), see `Light.view_space`."""
        return self.lighting.lights.copy()

    def render(self, light: LightSpec | None = None, style: HatchingStyle | None = None) -> np.ndarray:
        """One frame as an (height, width, 3) uint8 RGB array."""
        if not self._resources:
            raise DeviceError("this renderer is closed")
        if style is not None:
            self.set_style(style)
        if light is not None:
            self.set_lights(light)
        commands = [self.compute_cmd]
        if not self._gbuffer_valid:
            if self.mesh is None:
                raise InputError("nothing to render: call set_mesh() or load_gbuffer() first")
            commands.insert(0, self.raster_cmd)
        submit_and_wait(self.ctx, commands, self.fence)
        self._record_timings(rasterized=len(commands) == 2)
        self._gbuffer_valid = True
        self.stats["frames"] += 1
        return self.readback.read_rgb(self.width, self.height)  # a fresh array: callers keep frames

    def _record_timings(self, rasterized: bool) -> None:
        if rasterized:
            self.stats["raster_passes"] += 1
        stamps = self.queries.read_ns(2, 2 * len(self.passes) + 2)  # only the slots this frame wrote
        timings = {p.name: float(stamps[2 * i + 1] - stamps[2 * i]) / 1e6 for i, p in enumerate(self.passes)}
        timings["readback"] = float(stamps[-1] - stamps[-2]) / 1e6
        if rasterized:
            start, end = self.queries.read_ns(RASTER_QUERY, 2)
            timings["raster"] = float(end - start) / 1e6
        self.timings_ms = timings

    def gbuffer_arrays(self) -> dict[str, np.ndarray]:
        """Copies of the G-buffer channels of the last frame."""
        return self.gbuffer.download()

    # -- teardown ---------------------------------------------------------------------------

    def close(self) -> None:
        """Release every Vulkan object of this renderer (and its context if it made one)."""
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
    style: HatchingStyle | None = None,
    camera: Camera | None = None,
    device: str | int | None = None,
    material: Material | None = None,
) -> np.ndarray:
    """Render one picture: (height, width, 3) uint8 RGB. For many frames use a Renderer."""
    mesh_data = load_mesh(mesh)  # bad input fails before any device work
    with Renderer(size, style=style, device=device) as renderer:
        if material is not None:
            renderer.set_material(material)
        renderer.set_mesh(mesh_data)
        if camera is not None:
            renderer.set_camera(camera)
        return renderer.render(light=light)
