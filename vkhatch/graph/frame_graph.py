"""The frame graph: the compute passes a frame needs, ordered by what they read and write.

Given pass instances (vkhatch/passes/), the graph
- drops passes whose images nobody reads (e.g. lighting when a hatching pass is fused with it),
- orders the rest: a pass that reads an image runs after the passes that write it (passes
  that modify an image in place run after its plain writers, by their `order`),
- allocates the intermediate images some later pass reads, in the formats their writers
  declare, plus the picture ("color"); binds a 1x1 placeholder to every binding the
  current variant does not use,
- makes one pipeline per pass variant (specialization constants) and binds its resources:
  its own textures and buffers, G-buffer channels and transients, and scene textures the
  renderer provides by name (`set_scene_texture`: the mesh's texture), rebound when replaced,
- records one command buffer per frame shape, once: barriers where a pass touches what an
  earlier one wrote or read, each pass dispatched over its own tiles (indirectly, from the
  tile lists the classification pass writes after rasterization), a timestamp before and
  after every pass, the readback copy. Resubmitting it creates no Vulkan object.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import vulkan as vk

from vkhatch.errors import DeviceError
from vkhatch.gpu.commands import (
    CommandBuffer,
    TimestampQueries,
    copy_image_to_buffer,
    image_barrier,
    memory_barrier,
    upload_image,
)
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import FORMATS, Buffer, Image, Sampler
from vkhatch.gpu.pipelines import (
    SAMPLED_IMAGE,
    STORAGE_BUFFER,
    STORAGE_IMAGE,
    UNIFORM_BUFFER,
    Binding,
    ComputePipeline,
)
from vkhatch.gpu.std140 import layout_of, pack
from vkhatch.graph.classify import ClassifyPass
from vkhatch.graph.edges import EDGE_TILES, EdgeTilesParams, EdgeTilesPass, NearEdgeTilesPass
from vkhatch.graph.gbuffer import CHANNELS, GBuffer, channel_image, compute_spirv
from vkhatch.graph.pass_interface import (
    GBUFFER,
    GROUP,
    OUTPUT,
    SCENE,
    SHADOW_RADIUS,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    TILED_CONSTANT_ID,
    ComputePass,
    FrameInputs,
)
from vkhatch.graph.tiles import TileLists

COMPUTE = vk.VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT
TRANSFER = vk.VK_PIPELINE_STAGE_TRANSFER_BIT
INDIRECT = vk.VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT
SHADER_RW = vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_SHADER_WRITE_BIT
WRITES = vk.VK_ACCESS_SHADER_WRITE_BIT | vk.VK_ACCESS_TRANSFER_WRITE_BIT  # compute passes and clears
IMAGE_USAGE = vk.VK_IMAGE_USAGE_STORAGE_BIT | vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT


@dataclass
class Node:
    """One pass in the graph, with what the graph made for it."""

    compute_pass: ComputePass
    params: Buffer | None
    pipeline: ComputePipeline | None = None

    @property
    def name(self) -> str:
        return self.compute_pass.label


def order_passes(passes: Sequence[ComputePass]) -> list[ComputePass]:
    """The passes that contribute to the picture, each after the passes it reads from."""
    passes = list(passes)
    needed, kept_ids = {OUTPUT, *(name for p in passes if p.result for name in p.writes())}, set()
    changed = True
    while changed:  # keep a pass only if the readback, or a kept pass, reads what it writes
        changed = False
        for p in passes:
            if id(p) not in kept_ids and needed & set(p.writes()):
                kept_ids.add(id(p))
                needed |= set(p.reads())
                changed = True
    kept = [p for p in passes if id(p) in kept_ids]
    rank = {id(p): (p.order, i) for i, p in enumerate(kept)}

    def before(a: ComputePass, b: ComputePass) -> bool:
        for name in set(a.writes()) & set(b.reads()):
            in_place = name in a.reads() and name in b.writes()
            if not in_place or rank[id(a)] < rank[id(b)]:
                return True
        return False

    ordered: list[ComputePass] = []
    remaining = kept[:]
    while remaining:
        ready = [b for b in remaining if not any(before(a, b) for a in remaining if a is not b)]
        if not ready:
            names = ", ".join(p.name for p in remaining)
            raise DeviceError(f"internal error: the passes {names} read each other's images in a cycle")
        first = min(ready, key=lambda p: rank[id(p)])
        ordered.append(first)
        remaining.remove(first)
    return ordered


class FrameGraph:
    """Owns the transient images, the picture, the pipelines and the recorded compute frame."""

    def __init__(
        self, ctx: GpuContext, gbuffer: GBuffer, tiles: TileLists, picture_size: tuple[int, int] | None = None
    ) -> None:
        self.ctx, self.gbuffer, self.tiles = ctx, gbuffer, tiles
        self.width, self.height = gbuffer.width, gbuffer.height
        # What the frame reads back: the picture, or a result pass's image (the resolve pass
        # of a supersampled frame), its top-left picture_size pixels.
        self.picture_size = picture_size if picture_size is not None else (self.width, self.height)
        self.nodes: list[Node] = []
        self.images: dict[str, Image] = {}  # transients and the picture, by name
        self._placeholders: dict[str, Image] = {}
        self._params: dict[int, Buffer] = {}  # by id(pass)
        self._pipelines: dict[tuple, ComputePipeline] = {}
        self.scene_textures: dict[str, tuple[Image, Sampler]] = {}  # provided by the renderer, by name
        self._passes: list[ComputePass] = []
        self._built: list[tuple] = []  # what each pass of the recorded frame was built from
        self.queries: TimestampQueries | None = None
        self.readback = Buffer(ctx, self.width * self.height * 4, vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT, host=True)
        self.command = CommandBuffer(ctx)
        self.images[OUTPUT] = Image(ctx, self.width, self.height, FORMATS["rgba8"].vk_format, IMAGE_USAGE)
        self.classify = ClassifyPass(ctx, None)
        self.classify_pipeline = self._make_pipeline(self.classify, {})
        self.classify_command = CommandBuffer(ctx)
        self.classify_queries = TimestampQueries(ctx, 2)
        # The edge tiles (vkhatch/graph/edges.py) are found after the classification while a
        # pass of the frame binds them; `classify_needed`: the classification command changed
        # since it last ran (a frame that newly binds them must run it before its passes).
        self.edges_wanted = False
        self.classify_needed = False
        # (edges, object ids, near-edge radius and cosine) of the recorded classification
        self._edges_recorded: tuple | None = None
        self.near_edge: tuple[int, float] | None = None  # the near-edge list's (radius, crease cosine); None: no list
        self._edge_pipelines: dict[bool, ComputePipeline] = {}
        self._edge_passes: dict[bool, EdgeTilesPass] = {}  # kept: their params are found by id
        self._edge_params = Buffer(
            ctx, layout_of(EdgeTilesParams).size, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True
        )
        self._write_edge_params()
        # The G-buffer channels passes sample (the depth): nearest, read with texelFetch.
        self._channel_sampler = Sampler(ctx)
        self._near_edge_pipelines: dict[tuple[int, float], ComputePipeline] = {}
        self._record_classify()

    # -- building -----------------------------------------------------------------------------

    def update(self, passes: Sequence[ComputePass]) -> bool:
        """Build the frame for `passes` if anything it was built from changed: the passes
        themselves, or any pass's variant, reads, writes, textures, buffers or clear colour
        (after a style, material or plan change); True when it was rebuilt."""
        if [self._build_key(p) for p in passes] == self._built:
            return False
        self.build(passes)
        return True

    def _build_key(self, p: ComputePass) -> tuple:
        """What the recorded frame takes from a pass: rebuilt when it differs."""
        textures = tuple(
            (name, image.serial, sampler.serial) for name, (image, sampler) in p.texture_resources().items()
        )
        buffers = tuple((name, buffer.serial) for name, buffer in p.buffer_resources().items())
        clear = p.clear_color() if p.kind == "clear" else None
        return (id(p), self._constants(p), p.reads(), p.writes(), textures, buffers, clear)

    def build(self, passes: Sequence[ComputePass]) -> None:
        """Order the passes, allocate what they need and record the frame (not per frame:
        `update` calls it when the set of passes, a variant or a texture image changes)."""
        self._built = [self._build_key(p) for p in passes]
        ordered = order_passes(passes)
        self._check_reads(ordered)
        self._passes = list(passes)
        self._allocate_transients(ordered)
        edges = any(EDGE_TILES in p.buffers for p in ordered)
        # The classification changes with the edge tiles wanted or the object ids (the G-buffer
        # grew them): record and run it again. (The near-edge list's reach: write_params.)
        near = self.near_edge if any(p.tiles == "near_edge" and p.group is None for p in ordered) else None
        if (edges, "object_id" in self.gbuffer.images, near) != self._edges_recorded:
            self.edges_wanted, self.near_edge = edges, near
            self._record_classify()
            self.classify_needed = self.edges_wanted
        self.nodes = []
        for p in ordered:
            if id(p) not in self._params and p.Params is not None:
                self._params[id(p)] = Buffer(
                    self.ctx, p.params_size(), vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True
                )
            node = Node(p, self._params.get(id(p)))
            node.pipeline = self._pipeline_for(node) if p.kind == "compute" else None
            self.nodes.append(node)
        count = 2 * len(self.nodes) + 2
        if self.queries is None or self.queries.count < count:
            if self.queries is not None:
                self.queries.close()
            self.queries = TimestampQueries(self.ctx, count)
        self._record_frame()

    def set_group_count(self, count: int) -> None:
        """Classify into `count` group lists (0: the covered and background lists only);
        re-makes the classification pipeline and rebinds the passes when it changes."""
        if count == self.classify.group_count and count <= self.tiles.group_capacity:
            return
        replaced = self.tiles.ensure_groups(count)
        self.classify_pipeline.close()
        self.classify = ClassifyPass(self.ctx, None, group_count=count)
        ids = self.classify.constant_ids()
        self.classify_pipeline = self._make_pipeline(
            self.classify, {ids[k]: v for k, v in self.classify.variant().items()}
        )
        self._record_classify()
        if replaced and self._passes:
            self.build(self._passes)

    def set_scene_texture(self, name: str, image: Image, sampler: Sampler, group: int | None = None) -> bool:
        """Provide (or replace) a scene texture passes may bind by name (TextureSlot owner
        SCENE); with `group`, only for that scene group's passes (others get the plain name's).
        If a pass of the frame binds it and it changed, its descriptors are rewritten and the
        frame re-recorded; True then."""
        key = name if group is None else (name, group)
        if self.scene_textures.get(key) == (image, sampler):
            return False
        self.scene_textures[key] = (image, sampler)
        bound = any(
            s.owner == SCENE and s.name == name and (group is None or n.compute_pass.group == group)
            for n in self.nodes
            for s in n.compute_pass.textures
        )
        if bound:
            self.build(self._passes)
        return bound

    def _check_reads(self, ordered: list[ComputePass]) -> None:
        written: set[str] = set()
        for p in ordered:
            for name in p.reads():
                if name not in written and name not in self.gbuffer.images:
                    source = (
                        "a G-buffer channel that was not allocated" if name in CHANNELS else "an image no pass writes"
                    )
                    raise DeviceError(f"pass {p.name!r} reads {name!r}, {source}")
            written |= set(p.writes())

    def _allocate_transients(self, ordered: list[ComputePass]) -> None:
        formats: dict[str, str] = {}
        for p in ordered:
            for slot in p.images:
                if slot.name in p.writes() and slot.name not in CHANNELS:
                    formats[slot.name] = slot.format
        for name, fmt in formats.items():
            image = self.images.get(name)
            if image is not None and image.vk_format == FORMATS[fmt].vk_format:
                continue
            if image is not None:
                image.close()
            self.images[name] = Image(self.ctx, self.width, self.height, FORMATS[fmt].vk_format, IMAGE_USAGE)

    def _placeholder(self, fmt: str) -> Image:
        if fmt not in self._placeholders:
            info = FORMATS[fmt]
            image = Image(self.ctx, 1, 1, info.vk_format, IMAGE_USAGE)
            upload_image(self.ctx, image, [np.zeros((1, 1, info.channels), info.dtype)], vk.VK_IMAGE_LAYOUT_GENERAL)
            self._placeholders[fmt] = image
        return self._placeholders[fmt]

    def _channel_placeholder(self, name: str) -> Image:
        """A 1x1 image of a sampled channel's format (0: background), for a pass variant that
        does not read it."""
        key = f"channel:{name}"
        if key not in self._placeholders:
            image = channel_image(self.ctx, name, 1, 1)
            upload_image(self.ctx, image, [np.zeros((1, 1, 1), np.float32)], vk.VK_IMAGE_LAYOUT_GENERAL)
            self._placeholders[key] = image
        return self._placeholders[key]

    def _write_edge_params(self) -> None:
        """The edge-tiles pass's parameters: the G-buffer's depth terms."""
        self._edge_params.write(pack(EdgeTilesParams(depth_terms=self.gbuffer.depth_terms)))

    def image(self, name: str) -> Image:
        """A transient, the picture, or a G-buffer channel, by name."""
        return self.images.get(name) or self.gbuffer.images[name]

    def _make_pipeline(self, p: ComputePass, constants: dict) -> ComputePipeline:
        numbers = p.bindings()
        kinds = {TILE_LIST.name: STORAGE_BUFFER, "params": UNIFORM_BUFFER}
        kinds |= {s.name: STORAGE_IMAGE for s in p.images}
        kinds |= {s.name: SAMPLED_IMAGE for s in p.textures}
        kinds |= {s.name: STORAGE_BUFFER for s in p.buffers}
        bindings = [Binding(number, kinds[name]) for name, number in numbers.items()]
        pipeline = ComputePipeline(self.ctx, compute_spirv(p.shader), bindings, constants)
        self._write_descriptors(p, pipeline)
        return pipeline

    def _write_descriptors(self, p: ComputePass, pipeline: ComputePipeline) -> None:
        numbers = p.bindings()
        used = set(p.reads()) | set(p.writes())
        resources: dict[int, object] = {}
        for slot in p.images:
            resources[numbers[slot.name]] = (
                self.image(slot.name) if slot.name in used else self._placeholder(slot.format)
            )
        textures = p.texture_resources()
        for slot in p.textures:
            if slot.owner == SCENE:
                key = (slot.name, p.group) if (slot.name, p.group) in self.scene_textures else slot.name
                if key not in self.scene_textures:
                    raise DeviceError(f"pass {p.name!r} binds the scene texture {slot.name!r}, which nobody provides")
                resources[numbers[slot.name]] = self.scene_textures[key]
            elif slot.owner == GBUFFER:  # a channel sampled in GENERAL layout (the depth)
                image = self.gbuffer.images.get(slot.channel)
                if image is None or slot.channel not in used:
                    image = self._channel_placeholder(slot.channel)
                resources[numbers[slot.name]] = (image, self._channel_sampler, vk.VK_IMAGE_LAYOUT_GENERAL)
            else:
                resources[numbers[slot.name]] = textures[slot.name]
        if "params" in numbers:
            resources[numbers["params"]] = self._params[id(p)]
        if TILE_LIST.name in numbers:
            kind = "covered" if p.tiles == "all" else p.tiles
            resources[numbers[TILE_LIST.name]] = self.tiles.list_for(kind, p.group)
        owned = p.buffer_resources()
        for slot in p.buffers:
            if slot is TILE_LIST:
                continue
            if slot.name in owned:
                resources[numbers[slot.name]] = owned[slot.name]
            else:  # the classification pass's tile lists and the object -> group table
                resources[numbers[slot.name]] = self.tiles.buffer(slot.name)
        pipeline.descriptors.write(resources)

    @staticmethod
    def _constants(p: ComputePass) -> tuple[tuple[int, bool | int | float], ...]:
        """The pass's specialization constants by id: its variant, TILED, GROUP, SPECULAR and SHADOWS."""
        ids = p.constant_ids()
        constants = {ids[name]: value for name, value in p.variant().items()}
        constants[TILED_CONSTANT_ID] = p.tiles != "all"
        if p.group is not None:
            constants[ids[GROUP.name]] = p.group
        if SPECULAR in p.constants:
            constants[ids[SPECULAR.name]] = p.specular
        if SHADOWS in p.constants:
            constants[ids[SHADOWS.name]] = p.shadows
        if SHADOW_RADIUS in p.constants:
            constants[ids[SHADOW_RADIUS.name]] = p.shadow_radius if p.shadows else SHADOW_RADIUS.default
        return tuple(sorted(constants.items()))

    def _pipeline_for(self, node: Node) -> ComputePipeline:
        p = node.compute_pass
        constants = dict(self._constants(p))
        key = (id(p), tuple(sorted(constants.items())), tuple(sorted(p.reads())))
        pipeline = self._pipelines.get(key)
        if pipeline is None:
            pipeline = self._make_pipeline(p, constants)
            self._pipelines[key] = pipeline
        else:
            self._write_descriptors(p, pipeline)  # textures may have been replaced
        return pipeline

    # -- recording ----------------------------------------------------------------------------

    def _dispatch(self, cmd, p: ComputePass, pipeline: ComputePipeline | None) -> None:
        if p.kind == "clear":
            (name,) = p.writes()
            image = self.image(name)
            color = vk.VkClearColorValue(float32=list(p.clear_color()))
            vk.vkCmdClearColorImage(
                cmd, image.handle, vk.VK_IMAGE_LAYOUT_GENERAL, color, 1, [image.subresource_range()]
            )
        elif p.tiles == "all":
            pipeline.dispatch(cmd, *p.grid(self.width, self.height))
        else:
            buffer, offset = self.tiles.located(p.tiles, p.group)
            pipeline.dispatch_indirect(cmd, buffer, offset)

    def _record_classify(self) -> None:
        """Reset the tile lists and classify the G-buffer's tiles (after each rasterization)."""
        args = vk.ffi.new("uint32_t[]", [0, 1, 1, 0])  # x = 0 tiles, y = z = 1; copied at record time
        with self.classify_command.record() as cmd:
            self.classify_queries.reset(cmd, 0, 2)
            # The previous frame's dispatches are done reading the lists.
            memory_barrier(cmd, COMPUTE | INDIRECT, TRANSFER,
                           vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_INDIRECT_COMMAND_READ_BIT,
                           vk.VK_ACCESS_TRANSFER_WRITE_BIT)  # fmt: skip
            for buffer in (self.tiles.covered, self.tiles.background, self.tiles.near_edge):
                vk.vkCmdUpdateBuffer(cmd, buffer.handle, 0, vk.ffi.sizeof(args), args)
            for group in range(self.classify.group_count):
                offset = group * self.tiles.group_stride
                vk.vkCmdUpdateBuffer(cmd, self.tiles.group.handle, offset, vk.ffi.sizeof(args), args)
            if self.edges_wanted:  # no boundary (0), no crease (the largest code) until found
                half = 4 * self.tiles.cells
                vk.vkCmdFillBuffer(cmd, self.tiles.edges.handle, 0, half, 0)
                vk.vkCmdFillBuffer(cmd, self.tiles.edges.handle, half, half, 0xFFFFFFFF)
            memory_barrier(cmd, TRANSFER, COMPUTE, vk.VK_ACCESS_TRANSFER_WRITE_BIT, SHADER_RW)
            self.classify_queries.write(cmd, 0)
            # One invocation per tile: a grid of tiles over the tile grid.
            self.classify_pipeline.dispatch(cmd, self.tiles.columns, self.tiles.rows)
            memory_barrier(cmd, COMPUTE, COMPUTE | INDIRECT, vk.VK_ACCESS_SHADER_WRITE_BIT,
                           vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_INDIRECT_COMMAND_READ_BIT)  # fmt: skip
            if self.edges_wanted:  # over the covered tiles the classification just listed
                self._edge_pipeline().dispatch_indirect(cmd, self.tiles.covered, 0)
                memory_barrier(cmd, COMPUTE, COMPUTE, vk.VK_ACCESS_SHADER_WRITE_BIT, SHADER_RW)
            if self.near_edge is not None:  # then the covered tiles near what it found
                self._near_edge_pipeline(*self.near_edge).dispatch(cmd, self.tiles.columns, self.tiles.rows)
                memory_barrier(cmd, COMPUTE, COMPUTE | INDIRECT, vk.VK_ACCESS_SHADER_WRITE_BIT,
                               vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_INDIRECT_COMMAND_READ_BIT)  # fmt: skip
            self.classify_queries.write(cmd, 1)
        self._edges_recorded = (self.edges_wanted, "object_id" in self.gbuffer.images, self.near_edge)

    def _edge_pipeline(self) -> ComputePipeline:
        """The edge-tiles pipeline for this G-buffer (reading object ids where it has them)."""
        has_ids = "object_id" in self.gbuffer.images
        pipeline = self._edge_pipelines.get(has_ids)
        if pipeline is None:
            edges = EdgeTilesPass(self.ctx, None, has_ids=has_ids)
            self._edge_passes[has_ids] = edges
            self._params[id(edges)] = self._edge_params
            constants = {edges.constant_ids()[k]: v for k, v in edges.variant().items()}
            constants[TILED_CONSTANT_ID] = True
            pipeline = self._make_pipeline(edges, constants)
            self._edge_pipelines[has_ids] = pipeline
        return pipeline

    def _near_edge_pipeline(self, radius: int, cos_crease: float) -> ComputePipeline:
        """The near-edge list's pipeline for a radius in tiles and a crease cosine."""
        pipeline = self._near_edge_pipelines.get((radius, cos_crease))
        if pipeline is None:
            near = NearEdgeTilesPass(self.ctx, None, radius=radius, cos_crease=cos_crease)
            constants = {near.constant_ids()[k]: v for k, v in near.variant().items()}
            pipeline = self._make_pipeline(near, constants)
            self._near_edge_pipelines[(radius, cos_crease)] = pipeline
        return pipeline

    def _record_frame(self) -> None:
        result = next((name for n in self.nodes if n.compute_pass.result for name in n.compute_pass.writes()), OUTPUT)
        output = self.images[result]
        with self.command.record() as cmd:
            self.queries.reset(cmd, 0, self.queries.count)
            # The previous frame's readback copy is done reading the picture; transients and the
            # picture are written whole each frame, so their old contents are discarded.
            memory_barrier(cmd, TRANSFER | COMPUTE, COMPUTE | TRANSFER, vk.VK_ACCESS_TRANSFER_READ_BIT | SHADER_RW,
                           SHADER_RW | WRITES)  # fmt: skip
            for image in self.images.values():
                image_barrier(cmd, image, vk.VK_IMAGE_LAYOUT_UNDEFINED, vk.VK_IMAGE_LAYOUT_GENERAL,
                              TRANSFER | COMPUTE, COMPUTE | TRANSFER, 0, SHADER_RW | WRITES)  # fmt: skip
            written: set[str] = set()
            read: set[str] = set()
            for i, node in enumerate(self.nodes):
                p = node.compute_pass
                touches = set(p.reads()) | set(p.writes())
                if touches & written or set(p.writes()) & read:
                    memory_barrier(cmd, COMPUTE | TRANSFER, COMPUTE | TRANSFER, WRITES, SHADER_RW | WRITES)
                self.queries.write(cmd, 2 * i)
                self._dispatch(cmd, p, node.pipeline)
                self.queries.write(cmd, 2 * i + 1)
                written |= set(p.writes())
                read |= set(p.reads())
            last = 2 * len(self.nodes)
            image_barrier(cmd, output, vk.VK_IMAGE_LAYOUT_GENERAL, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                          COMPUTE | TRANSFER, TRANSFER, WRITES, vk.VK_ACCESS_TRANSFER_READ_BIT)  # fmt: skip
            self.queries.write(cmd, last)
            copy_image_to_buffer(cmd, output, self.readback, extent=self.picture_size)
            self.queries.write(cmd, last + 1)
            memory_barrier(cmd, TRANSFER, vk.VK_PIPELINE_STAGE_HOST_BIT,
                           vk.VK_ACCESS_TRANSFER_WRITE_BIT, vk.VK_ACCESS_HOST_READ_BIT)  # fmt: skip
            # Transients go back to GENERAL for readers outside the frame (tests, downloads).
            image_barrier(cmd, output, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, vk.VK_IMAGE_LAYOUT_GENERAL,
                          TRANSFER, TRANSFER, vk.VK_ACCESS_TRANSFER_READ_BIT, 0)  # fmt: skip

    # -- frames -------------------------------------------------------------------------------

    def write_params(self, frame: FrameInputs | Callable[[ComputePass], FrameInputs]) -> None:
        """Pack every pass's parameters for a frame (after a light, style or camera change);
        `frame` may be a function giving each pass its inputs (a scene's groups)."""
        self._write_edge_params()
        wanted = []
        for node in self.nodes:
            inputs = frame(node.compute_pass) if callable(frame) else frame
            if node.params is not None:
                node.params.write(pack(node.compute_pass.params(inputs)))
            if node.compute_pass.tiles == "near_edge" and node.compute_pass.group is None:  # groups: their own tiles
                wanted.append(node.compute_pass.near_edge(inputs))
        # The near-edge list serves every pass over it: the widest reach, the smallest crease
        # angle. A wider outline or a new crease angle lists the tiles again (the classification).
        near = (max(r for r, _ in wanted), max(c for _, c in wanted)) if wanted else None
        if near != self.near_edge:
            self.near_edge = near
            self._record_classify()
            self.classify_needed = True

    def timings_ms(self) -> dict[str, float]:
        """GPU time of every pass of the last frame, and of the readback copy."""
        stamps = self.queries.read_ns(0, 2 * len(self.nodes) + 2)
        timings = {n.name: float(stamps[2 * i + 1] - stamps[2 * i]) / 1e6 for i, n in enumerate(self.nodes)}
        timings["readback"] = float(stamps[-1] - stamps[-2]) / 1e6
        return timings

    def classify_ms(self) -> float:
        start, end = self.classify_queries.read_ns(0, 2)
        return float(end - start) / 1e6

    def dispatched(self) -> dict[str, int]:
        """Workgroups (tiles) each pass of the frame runs."""
        return {
            n.name: self.tiles.count(n.compute_pass.tiles, n.compute_pass.group) if n.pipeline else 0
            for n in self.nodes
        }

    def picture(self) -> np.ndarray:
        """The last frame's picture as a fresh (height, width, 3) uint8 array (callers keep frames)."""
        return self.readback.read_rgb(*self.picture_size)

    def close(self) -> None:
        for pipeline in (
            *self._pipelines.values(),
            *self._edge_pipelines.values(),
            *self._near_edge_pipelines.values(),
        ):
            pipeline.close()
        self._pipelines.clear()
        self._edge_pipelines.clear()
        self._near_edge_pipelines.clear()
        resources = [
            *(b for b in self._params.values() if b is not self._edge_params),
            *self.images.values(), *self._placeholders.values(),
            self.classify_pipeline, self.classify_command, self.classify_queries,
            self.queries, self.command, self.readback,
        ]  # fmt: skip
        for resource in resources:
            if resource is not None:
                resource.close()
        self._params.clear()
        self._edge_params.close()
        self._channel_sampler.close()
        self.images.clear()
        self._placeholders.clear()
