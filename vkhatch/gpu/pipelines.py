"""Shader modules from spirv/, descriptor sets, and compute pipelines.

A compute pipeline here is what Kompute calls an Algorithm: one shader, its
bindings, its specialization constants and one descriptor set, dispatched over
an image in 8x8 workgroups (WORKGROUP in vkhatch/model/effects.py, TILE_SIZE in the shaders).
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from importlib.resources.abc import Traversable
from pathlib import Path

from vkhatch.errors import DeviceError
from vkhatch.gpu import vk
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Buffer, Image, Sampler
from vkhatch.gpu.resource import GpuResource
from vkhatch.model.effects import WORKGROUP

STORAGE_IMAGE = vk.VK_DESCRIPTOR_TYPE_STORAGE_IMAGE
SAMPLED_IMAGE = vk.VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER
UNIFORM_BUFFER = vk.VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
STORAGE_BUFFER = vk.VK_DESCRIPTOR_TYPE_STORAGE_BUFFER


def spirv_dir() -> Traversable:
    """spirv/ beside the package in a checkout, else the copy installed as vkhatch._spirv."""
    checkout = Path(__file__).resolve().parents[2] / "spirv"
    if (checkout / "GLSLANG_VERSION").is_file():
        return checkout
    # vkhatch._spirv has no __init__.py: a namespace package, for which files() gives a
    # MultiplexedPath whose str() is no path. Use it only as a Traversable.
    return files("vkhatch._spirv")


@cache
def load_spirv(name: str) -> bytes:
    path = spirv_dir().joinpath(name)
    try:
        code = path.read_bytes()
    except FileNotFoundError as exc:
        raise DeviceError(f"compiled shader {path} is missing (run tools/build_shaders.py)") from exc
    if len(code) % 4 or code[:4] != b"\x03\x02\x23\x07":
        raise DeviceError(f"{path} is not SPIR-V")
    return code


class ShaderModule(GpuResource):
    kind = "shader_module"

    def __init__(self, ctx: GpuContext, name: str) -> None:
        code = load_spirv(name)
        self.name = name
        self.handle = vk.vkCreateShaderModule(
            ctx.device, vk.VkShaderModuleCreateInfo(codeSize=len(code), pCode=code), None
        )
        super().__init__(ctx)

    def _release(self, device) -> None:
        vk.vkDestroyShaderModule(device, self.handle, None)


@dataclass(frozen=True)
class BufferRange:
    """A part of a buffer bound as a storage or uniform buffer (offset and size in bytes)."""

    buffer: Buffer
    offset: int
    size: int

    @property
    def handle(self):
        return self.buffer.handle


@dataclass(frozen=True)
class Binding:
    binding: int
    descriptor_type: int


class DescriptorSet(GpuResource):
    """A descriptor set layout, a pool sized for one set, and that set."""

    kind = "descriptor_set"

    def __init__(self, ctx: GpuContext, bindings: Sequence[Binding], stages: int) -> None:
        self.bindings = {b.binding: b for b in bindings}
        self.layout = vk.vkCreateDescriptorSetLayout(
            ctx.device,
            vk.VkDescriptorSetLayoutCreateInfo(
                pBindings=[
                    vk.VkDescriptorSetLayoutBinding(
                        binding=b.binding, descriptorType=b.descriptor_type, descriptorCount=1, stageFlags=stages
                    )
                    for b in bindings
                ]
            ),
            None,
        )
        counts: dict[int, int] = {}
        for b in bindings:
            counts[b.descriptor_type] = counts.get(b.descriptor_type, 0) + 1
        self.pool = vk.vkCreateDescriptorPool(
            ctx.device,
            vk.VkDescriptorPoolCreateInfo(
                maxSets=1,
                pPoolSizes=[vk.VkDescriptorPoolSize(type=t, descriptorCount=n) for t, n in counts.items()],
            ),
            None,
        )
        self.handle = vk.vkAllocateDescriptorSets(
            ctx.device, vk.VkDescriptorSetAllocateInfo(descriptorPool=self.pool, pSetLayouts=[self.layout])
        )[0]
        super().__init__(ctx)

    def write(self, resources: Mapping[int, Image | Buffer | BufferRange | tuple[Image, Sampler]]) -> None:
        """Point bindings at resources: a storage image, an (image, sampler) pair (or (image,
        sampler, layout)), or a buffer (or part of one)."""
        writes = []
        for binding, resource in resources.items():
            kind = self.bindings[binding].descriptor_type
            info = dict(dstSet=self.handle, dstBinding=binding, descriptorCount=1, descriptorType=kind)
            if kind == STORAGE_IMAGE:
                info["pImageInfo"] = [
                    vk.VkDescriptorImageInfo(imageView=resource.view, imageLayout=vk.VK_IMAGE_LAYOUT_GENERAL)
                ]
            elif kind == SAMPLED_IMAGE:
                # (image, sampler), or (image, sampler, layout) for one sampled in another
                # layout than SHADER_READ_ONLY_OPTIMAL (the G-buffer's depth: GENERAL)
                image, sampler, layout = (*resource, vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)[:3]
                info["pImageInfo"] = [
                    vk.VkDescriptorImageInfo(sampler=sampler.handle, imageView=image.view, imageLayout=layout)
                ]
            else:
                offset = resource.offset if isinstance(resource, BufferRange) else 0
                info["pBufferInfo"] = [
                    vk.VkDescriptorBufferInfo(buffer=resource.handle, offset=offset, range=resource.size)
                ]
            writes.append(vk.VkWriteDescriptorSet(**info))
        vk.vkUpdateDescriptorSets(self.ctx.device, len(writes), writes, 0, None)

    def _release(self, device) -> None:
        vk.vkDestroyDescriptorPool(device, self.pool, None)
        vk.vkDestroyDescriptorSetLayout(device, self.layout, None)


def specialization_info(constants: Mapping[int, bool | int | float]):
    """Specialization constants as 32-bit values: bools and ints as uint32, floats as float32."""
    if not constants:
        return None
    data = b""
    entries = []
    for i, (constant_id, value) in enumerate(sorted(constants.items())):
        entries.append(vk.VkSpecializationMapEntry(constantID=constant_id, offset=4 * i, size=4))
        data += struct.pack("<f", value) if isinstance(value, float) else struct.pack("<I", int(value))
    return vk.VkSpecializationInfo(pMapEntries=entries, dataSize=len(data), pData=vk.ffi.from_buffer(data)), data


class Pipeline(GpuResource):
    """A pipeline with its layout and its own descriptor set (set up by subclasses)."""

    kind = "pipeline"
    descriptors: DescriptorSet

    def close(self) -> None:
        if not self._closed:
            super().close()
            self.descriptors.close()

    def _release(self, device) -> None:
        vk.vkDestroyPipeline(device, self.handle, None)
        vk.vkDestroyPipelineLayout(device, self.layout, None)


class ComputePipeline(Pipeline):
    """One compute shader with its descriptor set; `dispatch` covers a width x height image."""

    def __init__(
        self,
        ctx: GpuContext,
        shader: str,
        bindings: Sequence[Binding],
        constants: Mapping[int, bool | int | float] | None = None,
    ) -> None:
        self.shader = shader
        self.descriptors = DescriptorSet(ctx, bindings, vk.VK_SHADER_STAGE_COMPUTE_BIT)
        self.layout = vk.vkCreatePipelineLayout(
            ctx.device, vk.VkPipelineLayoutCreateInfo(pSetLayouts=[self.descriptors.layout]), None
        )
        spec = specialization_info(constants or {})
        with ShaderModule(ctx, shader) as module:
            stage = vk.VkPipelineShaderStageCreateInfo(
                stage=vk.VK_SHADER_STAGE_COMPUTE_BIT,
                module=module.handle,
                pName="main",
                pSpecializationInfo=spec[0] if spec else None,
            )
            self.handle = vk.vkCreateComputePipelines(
                ctx.device,
                ctx.pipeline_cache.handle,
                1,
                [vk.VkComputePipelineCreateInfo(stage=stage, layout=self.layout)],
                None,
            )[0]
        super().__init__(ctx)

    def bind(self, cmd) -> None:
        vk.vkCmdBindPipeline(cmd, vk.VK_PIPELINE_BIND_POINT_COMPUTE, self.handle)
        vk.vkCmdBindDescriptorSets(
            cmd, vk.VK_PIPELINE_BIND_POINT_COMPUTE, self.layout, 0, 1, [self.descriptors.handle], 0, None
        )

    def dispatch(self, cmd, width: int, height: int) -> None:
        """One workgroup per WORKGROUP x WORKGROUP tile of a width x height image."""
        self.bind(cmd)
        vk.vkCmdDispatch(cmd, -(-width // WORKGROUP), -(-height // WORKGROUP), 1)

    def dispatch_indirect(self, cmd, args: Buffer, offset: int = 0) -> None:
        """As many workgroups as the VkDispatchIndirectCommand at `offset` in `args` says."""
        self.bind(cmd)
        vk.vkCmdDispatchIndirect(cmd, args.handle, offset)
