"""The shadow-map pass: depth rendered from each light that casts shadows, into the layers of
one D32 array image the lighting shaders sample (glsl/include/shadows.glsl).

It reuses the raster pass's machinery: its vertex shader (glsl/gbuffer.vert, with the
light's view and projection in the camera block), its uniform block and descriptor layout,
the Vulkan render targets and pipelines of vkhatch/gpu/graphics.py. Meshes are drawn depth
only, with no fragment shader; billboards through glsl/shadow.frag, which cuts them out by
their drawing's coverage (vkhatch/model/shadows.py says what a layer holds). Every object of the scene casts (those outside the view too); what a layer holds
depends on its tile's frustum (vkhatch/plan/shadows.py) and the casters' geometry, and a
layer is rendered again only when one of them changed (`stale`).

Made only when a light casts: a renderer without one binds a 1x1 placeholder instead.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import vulkan as vk

from vkhatch.gpu.commands import CommandBuffer, TimestampQueries
from vkhatch.gpu.graphics import GraphicsPipeline, ImageLayer, RenderTarget
from vkhatch.gpu.memory import DEPTH_FORMAT, Image
from vkhatch.gpu.std140 import pack
from vkhatch.model.mesh import VERTEX_FLOATS
from vkhatch.plan.shadows import ShadowTile
from vkhatch.rendering.raster import (
    BASE_TEXTURE_BINDING,
    BINDINGS,
    CAMERA_BINDING,
    NORMAL_TEXTURE_BINDING,
    CameraParams,
    DrawItem,
    MeshSlot,
    ObjectSlot,
    vertex_attributes,
)

FRAGMENT_SHADERS = {False: None, True: "shadow.frag.spv"}  # by billboard: meshes need no fragment stage


def geometry_key(items: Sequence[DrawItem]) -> tuple:
    """What the casters look like to a light: meshes, transforms, billboards' drawings."""
    return tuple(
        (id(i.mesh), i.transform.tobytes(), None if i.billboard is None else i.billboard.texture_transform)
        for i in items
    )


class ShadowMaps:
    """Owns the shadow-map array image (one depth layer per tile), the pipelines, the casters'
    vertex buffers and one uniform block per (layer, object)."""

    def __init__(self, ctx, size: int, white: Image, sampler) -> None:
        self.ctx, self.size, self.white, self.sampler = ctx, size, white, sampler
        self.image: Image | None = None
        self.layers: list[ImageLayer] = []
        self.targets: list[RenderTarget] = []
        self.pipelines: dict[bool, GraphicsPipeline] = {}
        self.meshes: dict[int, MeshSlot] = {}
        self.slots: dict[tuple[int, int], ObjectSlot] = {}
        self.keys: list[object] = []  # what each layer was last rendered from
        self.command = CommandBuffer(ctx)
        self.queries = TimestampQueries(ctx, 2)
        self.rendered_ms = 0.0

    def ensure_layers(self, count: int) -> bool:
        """An array image of `count` layers (made again when the count changes); True when
        the image was replaced (the passes' descriptors must be rewritten)."""
        if self.image is not None and self.image.layers == count:
            return False
        self.ctx.wait_idle()
        self._close_image()
        usage = vk.VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | vk.VK_IMAGE_USAGE_SAMPLED_BIT
        self.image = Image(self.ctx, self.size, self.size, DEPTH_FORMAT, usage, aspect=vk.VK_IMAGE_ASPECT_DEPTH_BIT,
                           layers=count, array=True)  # fmt: skip
        self.layers = [ImageLayer(self.ctx, self.image, k) for k in range(count)]
        read_only = vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL
        self.targets = [RenderTarget(self.ctx, [], layer, depth_final_layout=read_only) for layer in self.layers]
        self.keys = [None] * count
        return True

    def _pipeline(self, billboard: bool) -> GraphicsPipeline:
        if billboard not in self.pipelines:
            self.pipelines[billboard] = GraphicsPipeline(
                self.ctx, self.targets[0], "gbuffer.vert.spv", FRAGMENT_SHADERS[billboard],
                vertex_stride=4 * VERTEX_FLOATS, attributes=vertex_attributes(), bindings=list(BINDINGS),
            )  # fmt: skip
        return self.pipelines[billboard]

    def stale(self, tiles: Sequence[ShadowTile], items: Sequence[DrawItem]) -> list[int]:
        """The layers whose tile frustum or casters changed since they were rendered."""
        geometry = geometry_key(items)
        return [t.layer for t in tiles if self.keys[t.layer] != (t.key, geometry)]

    def record(self, tiles: Sequence[ShadowTile], items: Sequence[DrawItem], layers: Sequence[int]) -> CommandBuffer:
        """Write the casters' uniforms for `layers` and record their renders (not per frame:
        only when some layer is stale)."""
        wanted = {id(item.mesh): item for item in items}
        for key in [k for k in self.meshes if k not in wanted]:
            self.meshes.pop(key).close()
        for key, item in wanted.items():
            if key not in self.meshes:
                self.meshes[key] = MeshSlot(self.ctx, item.mesh, cutout=item.billboard is not None)
        by_layer = {t.layer: t for t in tiles}
        for key in [k for k in self.slots if k[0] not in by_layer or k[1] >= len(items)]:
            self.slots.pop(key).close()
        for layer in layers:
            for index, item in enumerate(items):
                self._write_slot(by_layer[layer], index, item)
        with self.command.record() as cmd:
            self.queries.reset(cmd, 0, 2)
            self.queries.write(cmd, 0)
            for layer in layers:
                self.targets[layer].begin(cmd)
                for index, item in enumerate(items):
                    pipeline = self._pipeline(item.billboard is not None)
                    slot = self.slots[(layer, index)]
                    vk.vkCmdBindPipeline(cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline.handle)
                    vk.vkCmdBindDescriptorSets(cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline.layout, 0, 1,
                                               [slot.descriptors.handle], 0, None)  # fmt: skip
                    mesh = self.meshes[id(item.mesh)]
                    mesh.draw(cmd)
                self.targets[layer].end(cmd)
            self.queries.write(cmd, 1)
        geometry = geometry_key(items)
        for layer in layers:
            self.keys[layer] = (by_layer[layer].key, geometry)
        return self.command

    def _write_slot(self, tile: ShadowTile, index: int, item: DrawItem) -> None:
        key = (tile.layer, index)
        if key not in self.slots:
            self.slots[key] = ObjectSlot(self.ctx)
        slot = self.slots[key]
        mesh = self.meshes[id(item.mesh)]
        if slot.mesh is not mesh:
            texture = mesh.texture if mesh.texture is not None and item.billboard is not None else self.white
            slot.descriptors.write({
                CAMERA_BINDING: slot.buffer,
                BASE_TEXTURE_BINDING: (texture, self.sampler),
                NORMAL_TEXTURE_BINDING: (self.white, self.sampler),
            })  # fmt: skip
            slot.mesh = mesh
        translate = np.eye(4)
        translate[:3, 3] = item.mesh.origin
        board = item.billboard
        params = CameraParams(
            model_view=tile.view @ item.transform @ translate,
            projection=tile.projection,
            billboard=(0.0 if board is None else 1.0, 0.0 if board is None else board.height, 0.0, 0.0),
            **({} if board is None else {"texture_transform": board.texture_transform}),
        )
        slot.buffer.write(pack(params))

    def read_ms(self) -> float:
        start, end = self.queries.read_ns(0, 2)
        return float(end - start) / 1e6

    def _close_image(self) -> None:
        for resource in (*self.pipelines.values(), *self.targets, *self.layers, self.image):
            if resource is not None:
                resource.close()
        self.pipelines.clear()
        self.targets, self.layers, self.image = [], [], None

    def close(self) -> None:
        for slot in self.slots.values():
            slot.close()
        for mesh in self.meshes.values():
            mesh.close()
        self.slots.clear()
        self.meshes.clear()
        self._close_image()
        for resource in (self.command, self.queries):
            resource.close()
