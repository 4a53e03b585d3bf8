"""The G-buffer pass: rasterize the mesh once into the channels the compute passes read."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import vulkan as vk

from vkhatch.gbuffer import GBuffer
from vkhatch.gpu.commands import upload_buffer, upload_image
from vkhatch.gpu.graphics import GraphicsPipeline, RenderTarget, VertexAttribute
from vkhatch.gpu.memory import DEPTH_FORMAT, Buffer, Image, Sampler
from vkhatch.gpu.pipelines import SAMPLED_IMAGE, UNIFORM_BUFFER, Binding
from vkhatch.gpu.std140 import layout_of, pack, uniform
from vkhatch.scene import VERTEX_FLOATS, Camera, MeshData, box_frame

CAMERA_BINDING, BASE_TEXTURE_BINDING = 0, 1
IDENTITY = tuple(tuple(row) for row in np.eye(4))


@dataclass(frozen=True)
class CameraParams:
    """The raster pass's uniform block (glsl/generated/gbuffer_camera.glsl)."""

    model_view: np.ndarray = uniform("mat4", IDENTITY)
    projection: np.ndarray = uniform("mat4", IDENTITY)
    normal_matrix: np.ndarray = uniform("mat4", IDENTITY, doc="inverse transpose of model_view (upper 3x3 used)")
    material_color: tuple = uniform("vec4", (1.0, 1.0, 1.0, 1.0))
    box_frame: tuple = uniform(
        "vec4", (0.0, 0.0, 0.0, 1.0), doc="box units: (position - xyz) * w (vkhatch.scene.box_frame)"
    )


WHITE = np.full((1, 1, 4), 255, np.uint8)


class GBufferRaster:
    """Owns the depth buffer, render pass, pipelines, camera uniforms and vertex buffer.

    Two pipeline variants, each made the first time a mesh calls for it: back faces
    culled for closed meshes (MeshData.closed), nothing culled for open ones."""

    def __init__(self, gbuffer: GBuffer) -> None:
        ctx = gbuffer.ctx
        self.ctx, self.gbuffer = ctx, gbuffer
        self.vertex_buffer: Buffer | None = None
        self.vertex_count = 0
        self.depth = Image(
            ctx, gbuffer.width, gbuffer.height, DEPTH_FORMAT,
            vk.VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, aspect=vk.VK_IMAGE_ASPECT_DEPTH_BIT,
        )  # fmt: skip
        self.target = RenderTarget(ctx, gbuffer.by_location(), self.depth)
        self.camera_params = CameraParams()
        self.origin = np.zeros(3)
        self._view = np.eye(4)
        self.camera_buffer = Buffer(ctx, layout_of(CameraParams).size, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True)
        self.sampler = Sampler(ctx, linear=True)
        self.texture: Image | None = None
        self.pipelines: dict[bool, GraphicsPipeline] = {}  # by cull_back
        self.pipeline = self._pipeline(cull_back=False)
        self._set_texture(WHITE)
        self.set_material_color((1.0, 1.0, 1.0))

    def _pipeline(self, cull_back: bool) -> GraphicsPipeline:
        """The pipeline variant, made (with its descriptors written) the first time it is asked for."""
        if cull_back not in self.pipelines:
            pipeline = GraphicsPipeline(
                self.ctx,
                self.target,
                "gbuffer.vert.spv",
                "gbuffer.frag.spv",
                vertex_stride=4 * VERTEX_FLOATS,
                attributes=[
                    VertexAttribute(0, vk.VK_FORMAT_R32G32B32_SFLOAT, 0),
                    VertexAttribute(1, vk.VK_FORMAT_R32G32B32_SFLOAT, 12),
                    VertexAttribute(2, vk.VK_FORMAT_R32G32_SFLOAT, 24),
                    VertexAttribute(3, vk.VK_FORMAT_R32G32B32A32_SFLOAT, 32),
                ],
                bindings=[Binding(CAMERA_BINDING, UNIFORM_BUFFER), Binding(BASE_TEXTURE_BINDING, SAMPLED_IMAGE)],
                cull_back=cull_back,
            )
            self.pipelines[cull_back] = pipeline
            if self.texture is not None:
                pipeline.descriptors.write(
                    {CAMERA_BINDING: self.camera_buffer, BASE_TEXTURE_BINDING: (self.texture, self.sampler)}
                )
        return self.pipelines[cull_back]

    @property
    def cull_mode(self) -> int:
        """The cull mode of the pipeline the raster pass records (VK_CULL_MODE_*)."""
        return self.pipeline.cull_mode

    def _set_texture(self, rgba: np.ndarray) -> bool:
        """Upload the base-colour texture; True if its image was replaced (descriptors rewritten)."""
        height, width = rgba.shape[:2]
        replace = self.texture is None or (self.texture.width, self.texture.height) != (width, height)
        if replace:
            if self.texture is not None:
                self.texture.close()
            usage = vk.VK_IMAGE_USAGE_SAMPLED_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT
            self.texture = Image(self.ctx, width, height, vk.VK_FORMAT_R8G8B8A8_UNORM, usage)
            for pipeline in self.pipelines.values():
                pipeline.descriptors.write(
                    {CAMERA_BINDING: self.camera_buffer, BASE_TEXTURE_BINDING: (self.texture, self.sampler)}
                )
        upload_image(self.ctx, self.texture, [rgba], vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
        return replace

    def _write_camera(self, **changes) -> None:
        self.camera_params = dataclasses.replace(self.camera_params, **changes)
        self.camera_buffer.write(pack(self.camera_params))

    def set_material_color(self, color) -> None:
        self._write_camera(material_color=(*color, 1.0))

    def set_mesh(self, mesh: MeshData) -> bool:
        """Upload the mesh and its texture; True when a buffer or image was replaced (re-record needed)."""
        data = mesh.vertices
        replaced = self._set_texture(mesh.texture if mesh.texture is not None else WHITE)
        pipeline = self._pipeline(cull_back=mesh.closed)  # back faces of a closed mesh are hidden
        replaced |= pipeline is not self.pipeline
        self.pipeline = pipeline
        replaced |= self.vertex_buffer is None or self.vertex_buffer.size != data.nbytes
        if self.vertex_buffer is None or self.vertex_buffer.size != data.nbytes:
            if self.vertex_buffer is not None:
                self.vertex_buffer.close()
            self.vertex_buffer = Buffer(
                self.ctx, data.nbytes, vk.VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT
            )
        upload_buffer(self.ctx, self.vertex_buffer, data)
        self.vertex_count = len(data)
        corner, scale = box_frame(mesh.bounds)
        frame = (*(float(v) for v in corner - mesh.origin), float(scale))
        if frame != self.camera_params.box_frame:
            self._write_camera(box_frame=frame)
        if not np.array_equal(mesh.origin, self.origin):
            self.origin = np.asarray(mesh.origin, dtype=np.float64)
            self._write_camera(model_view=self._model_view())
        return replaced

    def set_camera(self, camera: Camera) -> np.ndarray:
        """Write the camera uniforms; returns the view matrix (lights go to view space with it)."""
        view = camera.view_matrix()
        projection = camera.projection_matrix(self.gbuffer.width / self.gbuffer.height)
        self._view = view
        normal_matrix = np.eye(4)
        normal_matrix[:3, :3] = np.linalg.inv(view[:3, :3]).T
        self._write_camera(model_view=self._model_view(), projection=projection, normal_matrix=normal_matrix)
        return view

    def _model_view(self) -> np.ndarray:
        """The view matrix times the mesh's re-centring translation, in float64 (the mesh's
        float32 positions are measured from its origin)."""
        translate = np.eye(4)
        translate[:3, 3] = self.origin
        return self._view @ translate

    def record(self, cmd) -> None:
        self.target.begin(cmd)
        vk.vkCmdBindPipeline(cmd, vk.VK_PIPELINE_BIND_POINT_GRAPHICS, self.pipeline.handle)
        vk.vkCmdBindDescriptorSets(
            cmd,
            vk.VK_PIPELINE_BIND_POINT_GRAPHICS,
            self.pipeline.layout,
            0,
            1,
            [self.pipeline.descriptors.handle],
            0,
            None,
        )
        vk.vkCmdBindVertexBuffers(cmd, 0, 1, [self.vertex_buffer.handle], [0])
        vk.vkCmdDraw(cmd, self.vertex_count, 1, 0, 0)
        self.target.end(cmd)

    def close(self) -> None:
        resources = (
            self.vertex_buffer,
            self.camera_buffer,
            self.texture,
            self.sampler,
            *self.pipelines.values(),
            self.target,
        )
        for resource in (*resources, self.depth):
            if resource is not None:
                resource.close()
