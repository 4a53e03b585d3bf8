"""The G-buffer pass: rasterize every object of the scene once into the channels the
compute passes read.

Each distinct MeshData is uploaded once (instances share its vertex buffer and texture);
each object is drawn with its own uniform block (model-view and normal matrices composed in
float64 from its transform and the mesh's re-centring origin, material colour, object id)
and its own descriptor set (its uniforms and its mesh's base-colour texture).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import vulkan as vk

from vkhatch.gpu.commands import upload_buffer, upload_image
from vkhatch.gpu.graphics import GraphicsPipeline, RenderTarget, VertexAttribute
from vkhatch.gpu.memory import DEPTH_FORMAT, Buffer, Image, Sampler
from vkhatch.gpu.pipelines import SAMPLED_IMAGE, UNIFORM_BUFFER, Binding, DescriptorSet
from vkhatch.gpu.std140 import layout_of, pack, uniform
from vkhatch.graph.gbuffer import ATTACHED, DEPTH, GBuffer
from vkhatch.model.camera import Camera
from vkhatch.model.depth import depth_terms
from vkhatch.model.mesh import VERTEX_ATTRIBUTES, VERTEX_FLOATS, MeshData, box_frame
from vkhatch.textures.resample import cutout_mip_chain, mip_chain

CAMERA_BINDING, BASE_TEXTURE_BINDING, NORMAL_TEXTURE_BINDING = 0, 1, 2
IDENTITY = tuple(tuple(row) for row in np.eye(4))
BINDINGS = (
    Binding(CAMERA_BINDING, UNIFORM_BUFFER),
    Binding(BASE_TEXTURE_BINDING, SAMPLED_IMAGE),
    Binding(NORMAL_TEXTURE_BINDING, SAMPLED_IMAGE),
)
STAGES = vk.VK_SHADER_STAGE_VERTEX_BIT | vk.VK_SHADER_STAGE_FRAGMENT_BIT


FLOAT_FORMATS = {2: vk.VK_FORMAT_R32G32_SFLOAT, 3: vk.VK_FORMAT_R32G32B32_SFLOAT, 4: vk.VK_FORMAT_R32G32B32A32_SFLOAT}


def vertex_attributes() -> list[VertexAttribute]:
    """The vertex layout (vkhatch/model/mesh.py VERTEX_ATTRIBUTES) as the pipeline reads it."""
    attributes, offset = [], 0
    for location, (_, _, floats) in enumerate(VERTEX_ATTRIBUTES):
        attributes.append(VertexAttribute(location, FLOAT_FORMATS[floats], offset))
        offset += 4 * floats
    return attributes


@dataclass(frozen=True)
class CameraParams:
    """The raster pass's uniform block, one per object (glsl/generated/gbuffer_camera.glsl)."""

    model_view: np.ndarray = uniform("mat4", IDENTITY)
    projection: np.ndarray = uniform("mat4", IDENTITY)
    normal_matrix: np.ndarray = uniform("mat4", IDENTITY, doc="inverse transpose of model_view (upper 3x3 used)")
    material_color: tuple = uniform("vec4", (1.0, 1.0, 1.0, 1.0))
    object_id: float = uniform("float", 1.0, doc="written to the object_id channel: object index + 1")
    texture_transform: tuple = uniform("vec4", (1.0, 1.0, 0.0, 0.0), doc="texture coordinate = uv * xy + zw")
    billboard: tuple = uniform("vec4", (0.0, 0.0, 0.0, 0.0), doc="x: 1 for a billboard; y: its height (world units)")
    box_frame: tuple = uniform(
        "vec4", (0.0, 0.0, 0.0, 1.0), doc="box units: (position - xyz) * w (vkhatch.model.mesh.box_frame)"
    )


@dataclass(frozen=True, eq=False)
class DrawItem:
    """One object as the raster pass draws it."""

    mesh: MeshData
    transform: np.ndarray  # object -> world, 4x4 float64
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    object_id: int = 1  # object index + 1
    billboard: BillboardDraw | None = None


@dataclass(frozen=True, eq=False)
class BillboardDraw:
    """What the raster pass needs of a billboard beyond its quad (vkhatch/model/billboard.py)."""

    normal_map: np.ndarray  # (H, W, 4) float32, drawing frame, row 0 at the top
    texture_transform: tuple[float, float, float, float]
    height: float  # world units per unit of the drawing's frame
    coverage: np.ndarray  # (H, W) bool, row 0 at the top: where the drawing is


WHITE = np.full((1, 1, 4), 255, np.uint8)


class MeshSlot:
    """A mesh's vertex buffer and texture on the device (the shadow-map pass makes its own too)."""

    def __init__(self, ctx, mesh: MeshData, cutout: bool = False) -> None:
        """`cutout`: the texture's alpha cuts the surface out (a billboard's drawing)."""
        self.mesh = mesh  # held so that id(mesh) stays this mesh's
        vertices, indices = mesh.indexed  # each shared corner once: drawn indexed
        self.index_count = len(indices)
        self.vertex_buffer = Buffer(
            ctx, vertices.nbytes, vk.VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT
        )
        upload_buffer(ctx, self.vertex_buffer, vertices)
        self.index_buffer = Buffer(
            ctx, indices.nbytes, vk.VK_BUFFER_USAGE_INDEX_BUFFER_BIT | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT
        )
        upload_buffer(ctx, self.index_buffer, indices)
        self.texture: Image | None = None
        if mesh.texture is not None:
            chain = cutout_mip_chain if cutout else mip_chain
            self.texture = _texture(ctx, chain(mesh.texture))

    def draw(self, cmd) -> None:
        """Record the mesh's draw (its pipeline and descriptors bound)."""
        vk.vkCmdBindVertexBuffers(cmd, 0, 1, [self.vertex_buffer.handle], [0])
        vk.vkCmdBindIndexBuffer(cmd, self.index_buffer.handle, 0, vk.VK_INDEX_TYPE_UINT32)
        vk.vkCmdDrawIndexed(cmd, self.index_count, 1, 0, 0, 0)

    def close(self) -> None:
        self.vertex_buffer.close()
        self.index_buffer.close()
        if self.texture is not None:
            self.texture.close()


def _texture(ctx, levels: list[np.ndarray], vk_format: int = vk.VK_FORMAT_R8G8B8A8_UNORM) -> Image:
    """A sampled texture with its whole mip chain (vkhatch/textures/resample.py: area-averaged
    on the host), so that a texture seen smaller than it is (a far billboard, a finely
    textured mesh) is filtered over its footprint instead of aliasing; the brush pass reads
    level 0 only."""
    height, width = levels[0].shape[:2]
    usage = vk.VK_IMAGE_USAGE_SAMPLED_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT
    image = Image(ctx, width, height, vk_format, usage, mip_levels=len(levels))
    upload_image(ctx, image, levels, vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
    return image


def _normal_texture(ctx, normal_map: np.ndarray, coverage: np.ndarray) -> Image:
    """A billboard's normal map as an rgba16f texture, bottom row first (as the drawing's);
    its coarser levels average the normals (the shader normalizes) and the heights over the
    drawing's coverage."""
    flipped = np.ascontiguousarray(normal_map[::-1]).astype(np.float16)
    return _texture(ctx, mip_chain(flipped, coverage[::-1].astype(np.float32)), vk.VK_FORMAT_R16G16B16A16_SFLOAT)


class ObjectSlot:
    """One drawn object's uniform buffer and descriptor set (per shadow-map layer too)."""

    def __init__(self, ctx) -> None:
        self.buffer = Buffer(ctx, layout_of(CameraParams).size, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True)
        self.descriptors = DescriptorSet(ctx, BINDINGS, STAGES)
        self.texture: Image | None = None
        self.item: DrawItem | None = None
        self.mesh: MeshSlot | None = None
        self.normals: Image | None = None  # the normal texture bound (the white placeholder for meshes)

    def close(self) -> None:
        self.descriptors.close()
        self.buffer.close()


def _comfortably_scaled(matrix: np.ndarray) -> np.ndarray:
    """The normal matrix scaled by a power of two (exactly) to entries near 1 when they are far
    from it: the shader normalizes what it gives, and an object scaled by 1e-20 would give
    entries of 1e20, whose squares overflow float32 (by 1e20 ones that underflow)."""
    largest = float(np.abs(matrix).max())
    if largest == 0.0 or 2.0**-20 <= largest <= 2.0**20:
        return matrix
    return np.ldexp(matrix, -math.frexp(largest)[1])


class GBufferRaster:
    """Owns the render pass, pipelines, the uploaded meshes, one uniform block and descriptor
    set per object, and a depth buffer of its own where the G-buffer has no depth channel
    (else the channel is the depth attachment: reversed-Z, test GREATER, cleared to 0).

    Pipeline variants, each made the first time an object calls for it: back faces culled
    for closed meshes (MeshData.closed) under a transform that keeps their winding, nothing
    culled for open or mirrored ones; and billboards' own fragment shader
    (gbuffer_billboard.frag.spv: the drawing's cut-out and its depth), since a shader that
    writes gl_FragDepth turns off the early depth test for everything it draws."""

    def __init__(self, gbuffer: GBuffer) -> None:
        ctx = gbuffer.ctx
        self.ctx, self.gbuffer = ctx, gbuffer
        # The depth test's attachment: the G-buffer's depth channel where it has one (kept,
        # reversed-Z), else one of the raster's own (not kept).
        self.own_depth: Image | None = None
        self.target = self._target()
        self.camera_params = CameraParams()
        self._view = np.eye(4)
        self._projection = np.eye(4)
        self.sampler = Sampler(ctx, linear=True, max_lod=vk.VK_LOD_CLAMP_NONE)  # trilinear over the mip chains
        self.white = _texture(ctx, [WHITE])
        # The fragment shader of meshes (False) and of billboards (True); tools/raster_floor.py
        # swaps in its own.
        self.fragment_shaders = {False: "gbuffer.frag.spv", True: "gbuffer_billboard.frag.spv"}
        self.pipelines: dict[tuple[bool, bool], GraphicsPipeline] = {}  # by (cull_back, billboard)
        self.pipeline = self._pipeline((False, False))
        self.meshes: dict[int, MeshSlot] = {}  # by id(MeshData)
        self.normal_textures: dict[int, tuple[np.ndarray, Image]] = {}  # billboards', by id(normal map)
        self.slots: list[ObjectSlot] = []
        self.items: list[DrawItem] = []
        self.stats = {"mesh_uploads": 0}

    def _target(self) -> RenderTarget:
        """A render target over the G-buffer's channels as they are now."""
        depth = self.gbuffer.images.get(DEPTH)
        kept = vk.VK_IMAGE_LAYOUT_GENERAL if depth is not None else None
        if depth is None:
            if self.own_depth is None:
                self.own_depth = Image(
                    self.ctx, self.gbuffer.width, self.gbuffer.height, DEPTH_FORMAT,
                    vk.VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, aspect=vk.VK_IMAGE_ASPECT_DEPTH_BIT,
                )  # fmt: skip
            depth = self.own_depth
        return RenderTarget(
            self.ctx, self.gbuffer.by_location(), depth, depth_final_layout=kept,
            clear_colors=self.gbuffer.clear_colors(), clear_depth=0.0,
        )  # fmt: skip

    def _pipeline(self, variant: tuple[bool, bool]) -> GraphicsPipeline:
        """The pipeline variant (cull_back, billboard), made the first time it is asked for."""
        if variant not in self.pipelines:
            self.pipelines[variant] = self._make_pipeline(self.target, variant)
        return self.pipelines[variant]

    def _make_pipeline(self, target: RenderTarget, variant: tuple[bool, bool]) -> GraphicsPipeline:
        cull_back, billboard = variant
        return GraphicsPipeline(
            self.ctx,
            target,
            "gbuffer.vert.spv",
            self.fragment_shaders[billboard],
            vertex_stride=4 * VERTEX_FLOATS,
            attributes=vertex_attributes(),
            bindings=list(BINDINGS),
            cull_back=cull_back,
            # WRITES_<CHANNEL>: the shader computes only the channels this target attaches.
            fragment_constants={c.location: c.name in self.gbuffer.channels for c in ATTACHED},
            depth_compare=vk.VK_COMPARE_OP_GREATER,  # reversed-Z: nearer is greater
        )

    def retarget(self) -> None:
        """Draw into the G-buffer's channels as they are now (after `GBuffer.grow`): a new
        render target and pipeline variants; the meshes, textures and object slots are kept
        (the raster's own depth buffer only while the G-buffer has no depth channel). All or
        nothing. The caller re-records the draws (`record`)."""
        target = self._target()
        pipelines: dict[tuple[bool, bool], GraphicsPipeline] = {}
        try:
            for variant in self.pipelines:
                pipelines[variant] = self._make_pipeline(target, variant)
        except BaseException:
            for resource in (*pipelines.values(), target):
                resource.close()
            raise
        current = next(cull for cull, pipeline in self.pipelines.items() if pipeline is self.pipeline)
        old = (*self.pipelines.values(), self.target)
        self.target, self.pipelines, self.pipeline = target, pipelines, pipelines[current]
        if DEPTH in self.gbuffer.images and self.own_depth is not None:  # the channel is the depth buffer now
            old = (*old, self.own_depth)
            self.own_depth = None
        for resource in old:
            resource.close()

    @property
    def cull_mode(self) -> int:
        """The cull mode of the first object's pipeline (VK_CULL_MODE_*)."""
        return self.pipeline.cull_mode

    @property
    def texture(self) -> Image:
        """The first object's base-colour texture (1x1 white without one): the scene texture
        "mesh_texture" the brush pass samples."""
        if self.slots and self.slots[0].mesh.texture is not None:
            return self.slots[0].mesh.texture
        return self.white

    def texture_of(self, mesh: MeshData) -> Image:
        """The uploaded base-colour texture of a drawn mesh (1x1 white without one)."""
        slot = self.meshes[id(mesh)]
        return slot.texture if slot.texture is not None else self.white

    def set_objects(self, items: Sequence[DrawItem]) -> bool:
        """Upload what is new (meshes by identity) and write every object's uniforms; True
        when the recorded draws changed (re-record needed)."""
        items = list(items)
        changed = len(items) != len(self.items)
        wanted = {id(item.mesh): item.mesh for item in items}
        cutouts = {id(item.mesh) for item in items if item.billboard is not None}
        for key in [k for k in self.meshes if k not in wanted]:
            self.meshes.pop(key).close()
            changed = True
        for key, mesh in wanted.items():
            if key not in self.meshes:
                self.meshes[key] = MeshSlot(self.ctx, mesh, cutout=key in cutouts)
                self.stats["mesh_uploads"] += 1
                changed = True
        wanted_maps = {id(i.billboard.normal_map): i.billboard for i in items if i.billboard is not None}
        for key in [k for k in self.normal_textures if k not in wanted_maps]:
            self.normal_textures.pop(key)[1].close()
        for key, board in wanted_maps.items():
            if key not in self.normal_textures:
                texture = _normal_texture(self.ctx, board.normal_map, board.coverage)
                self.normal_textures[key] = (board.normal_map, texture)
        while len(self.slots) < len(items):
            self.slots.append(ObjectSlot(self.ctx))
        while len(self.slots) > len(items):
            self.slots.pop().close()
        old = self.items
        self.items = items
        for i, item in enumerate(items):
            slot = self.slots[i]
            mesh = self.meshes[id(item.mesh)]
            normals = self.white if item.billboard is None else self.normal_textures[id(item.billboard.normal_map)][1]
            if slot.mesh is not mesh or slot.normals is not normals:
                texture = mesh.texture if mesh.texture is not None else self.white
                slot.descriptors.write({
                    CAMERA_BINDING: slot.buffer,
                    BASE_TEXTURE_BINDING: (texture, self.sampler),
                    NORMAL_TEXTURE_BINDING: (normals, self.sampler),
                })  # fmt: skip
                slot.mesh, slot.normals = mesh, normals
                changed = True
            if i >= len(old) or self._variant(old[i]) != self._variant(item):
                changed = True
            self._write_object(i)
        if items:
            self.pipeline = self._pipeline(self._variant(items[0]))
        return changed

    @staticmethod
    def _variant(item: DrawItem) -> tuple[bool, bool]:
        """(cull back faces, a billboard) for an object. A mirroring transform turns the winding
        around: such an object is drawn from both sides."""
        cull_back = bool(item.mesh.closed and np.linalg.det(item.transform[:3, :3]) > 0)
        return cull_back, item.billboard is not None

    def set_camera(self, camera: Camera) -> np.ndarray:
        """Write every object's uniforms for a camera; returns the view matrix (lights go to
        view space with it)."""
        self._view = camera.view_matrix()
        self._projection = camera.projection_matrix(self.gbuffer.width / self.gbuffer.height, reversed_z=True)
        self.gbuffer.depth_terms = depth_terms(camera.near, camera.far)
        for i in range(len(self.items)):
            self._write_object(i)
        return self._view

    def _write_object(self, index: int) -> None:
        item = self.items[index]
        model_view = self._view @ item.transform
        normal_matrix = np.eye(4)
        normal_matrix[:3, :3] = _comfortably_scaled(np.linalg.inv(model_view[:3, :3]).T)
        # The mesh's float32 positions are measured from its origin: put it back in float64.
        translate = np.eye(4)
        translate[:3, 3] = item.mesh.origin
        corner, scale = box_frame(item.mesh.bounds)
        params = CameraParams(
            model_view=model_view @ translate,
            box_frame=(*(float(v) for v in corner - item.mesh.origin), float(scale)),
            projection=self._projection,
            normal_matrix=normal_matrix,
            material_color=(*item.color, 1.0),
            object_id=float(item.object_id),
            **(
                {}
                if item.billboard is None
                else {
                    "texture_transform": item.billboard.texture_transform,
                    "billboard": (1.0, item.billboard.height, 0, 0),
                }
            ),
        )
        if index == 0:
            self.camera_params = params
        self.slots[index].buffer.write(pack(params))

    def record(self, cmd) -> None:
        self.target.begin(cmd)
        for item, slot in zip(self.items, self.slots, strict=True):
            pipeline = self._pipeline(self._variant(item))
            vk.vkCmdBindPipeline(cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline.handle)
            vk.vkCmdBindDescriptorSets(
                cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline.layout, 0, 1, [slot.descriptors.handle], 0, None
            )
            slot.mesh.draw(cmd)
        self.target.end(cmd)

    def close(self) -> None:
        for slot in self.slots:
            slot.close()
        for mesh in self.meshes.values():
            mesh.close()
        for _, image in self.normal_textures.values():
            image.close()
        self.normal_textures.clear()
        self.slots.clear()
        self.meshes.clear()
        for resource in (self.white, self.sampler, *self.pipelines.values(), self.target):
            resource.close()
        if self.own_depth is not None:
            self.own_depth.close()
