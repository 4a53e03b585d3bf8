"""Buffers, images and samplers, with host-visible staging for uploads and readback.

Host-visible buffers stay mapped for their lifetime; data crosses the mapping only
by copying (`write` copies in, `read` returns a fresh numpy array), so no numpy view
ever outlives a mapping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vkhatch.gpu import vk
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.resource import GpuResource


@dataclass(frozen=True)
class Format:
    vk_format: int
    dtype: type
    channels: int
    glsl: str  # the storage-image layout qualifier

    @property
    def texel_bytes(self) -> int:
        return np.dtype(self.dtype).itemsize * self.channels


FORMATS = {
    "rgba8": Format(vk.VK_FORMAT_R8G8B8A8_UNORM, np.uint8, 4, "rgba8"),
    "rgba16f": Format(vk.VK_FORMAT_R16G16B16A16_SFLOAT, np.float16, 4, "rgba16f"),
    "rgba32f": Format(vk.VK_FORMAT_R32G32B32A32_SFLOAT, np.float32, 4, "rgba32f"),
    "rg32f": Format(vk.VK_FORMAT_R32G32_SFLOAT, np.float32, 2, "rg32f"),
    "r32f": Format(vk.VK_FORMAT_R32_SFLOAT, np.float32, 1, "r32f"),
    "rg16snorm": Format(vk.VK_FORMAT_R16G16_SNORM, np.int16, 2, "rg16_snorm"),
    # A depth attachment, sampled (no storage-image support on lavapipe): no layout qualifier.
    "d32": Format(vk.VK_FORMAT_D32_SFLOAT, np.float32, 1, ""),
}
DEPTH_FORMAT = vk.VK_FORMAT_D32_SFLOAT

HOST = vk.VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | vk.VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
DEVICE = vk.VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT


def _allocate(ctx: GpuContext, requirements, flags: int):
    info = vk.VkMemoryAllocateInfo(
        allocationSize=requirements.size,
        memoryTypeIndex=ctx.memory_type(requirements.memoryTypeBits, flags),
    )
    return vk.vkAllocateMemory(ctx.device, info, None)


class Buffer(GpuResource):
    """A buffer; `host=True` makes it host-visible and persistently mapped."""

    kind = "buffer"

    def __init__(self, ctx: GpuContext, size: int, usage: int, host: bool = False) -> None:
        if size <= 0:
            raise ValueError(f"buffer size must be positive, got {size}")
        self.size = int(size)
        self.host = host
        self.handle = vk.vkCreateBuffer(
            ctx.device,
            vk.VkBufferCreateInfo(size=self.size, usage=usage, sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE),
            None,
        )
        try:
            self.memory = _allocate(
                ctx, vk.vkGetBufferMemoryRequirements(ctx.device, self.handle), HOST if host else DEVICE
            )
        except Exception:
            vk.vkDestroyBuffer(ctx.device, self.handle, None)
            raise
        vk.vkBindBufferMemory(ctx.device, self.handle, self.memory, 0)
        self._mapped = vk.vkMapMemory(ctx.device, self.memory, 0, self.size, 0) if host else None
        super().__init__(ctx)

    def write(self, data: bytes | np.ndarray, offset: int = 0) -> None:
        """Copy `data` into the mapped buffer at `offset` (bytes)."""
        raw = memoryview(np.ascontiguousarray(data)).cast("B") if isinstance(data, np.ndarray) else memoryview(data)
        if self._mapped is None:
            raise TypeError("write() needs a host-visible buffer")
        if offset < 0 or offset + raw.nbytes > self.size:
            raise ValueError(f"write of {raw.nbytes} bytes at {offset} overruns a {self.size}-byte buffer")
        self._mapped[offset : offset + raw.nbytes] = raw

    def read(self, dtype=np.uint8, count: int | None = None, offset: int = 0) -> np.ndarray:
        """A numpy copy of the mapped contents (never a view of the mapping)."""
        if self._mapped is None:
            raise TypeError("read() needs a host-visible buffer")
        itemsize = np.dtype(dtype).itemsize
        count = (self.size - offset) // itemsize if count is None else count
        return np.frombuffer(self._mapped, dtype=dtype, count=count, offset=offset).copy()

    def read_rgb(self, width: int, height: int) -> np.ndarray:
        """The first width x height tightly packed RGBA8 pixels as a fresh (height, width, 3)
        uint8 array. Copied one channel at a time straight from the mapping: a copy through
        the strided view rgba[..., :3] costs about 4x as much (1920x1080: 2 ms vs 8-11 ms)."""
        if self._mapped is None:
            raise TypeError("read_rgb() needs a host-visible buffer")
        nbytes = width * height * 4
        if nbytes > self.size:
            raise ValueError(f"read of {nbytes} bytes overruns a {self.size}-byte buffer")
        rgba = np.frombuffer(self._mapped, dtype=np.uint8, count=nbytes).reshape(height, width, 4)
        rgb = np.empty((height, width, 3), np.uint8)
        for channel in range(3):
            rgb[..., channel] = rgba[..., channel]
        return rgb

    def _release(self, device) -> None:
        if self._mapped is not None:
            self._mapped = None
            vk.vkUnmapMemory(device, self.memory)
        vk.vkDestroyBuffer(device, self.handle, None)
        vk.vkFreeMemory(device, self.memory, None)


class Image(GpuResource):
    """A 2D device-local image (an array of `layers` if more than one) with one view over
    all its levels and layers."""

    kind = "image"

    def __init__(
        self,
        ctx: GpuContext,
        width: int,
        height: int,
        vk_format: int,
        usage: int,
        mip_levels: int = 1,
        aspect: int = vk.VK_IMAGE_ASPECT_COLOR_BIT,
        layers: int = 1,
        array: bool = False,
    ) -> None:
        """`array`: an array view even of one layer (what a sampler2DArray binding needs)."""
        self.width, self.height, self.vk_format = width, height, vk_format
        self.mip_levels, self.aspect, self.layers = mip_levels, aspect, layers
        self.handle = vk.vkCreateImage(
            ctx.device,
            vk.VkImageCreateInfo(
                imageType=vk.VK_IMAGE_TYPE_2D,
                format=vk_format,
                extent=vk.VkExtent3D(width=width, height=height, depth=1),
                mipLevels=mip_levels,
                arrayLayers=layers,
                samples=vk.VK_SAMPLE_COUNT_1_BIT,
                tiling=vk.VK_IMAGE_TILING_OPTIMAL,
                usage=usage,
                sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE,
                initialLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED,
            ),
            None,
        )
        try:
            self.memory = _allocate(ctx, vk.vkGetImageMemoryRequirements(ctx.device, self.handle), DEVICE)
        except Exception:
            vk.vkDestroyImage(ctx.device, self.handle, None)
            raise
        vk.vkBindImageMemory(ctx.device, self.handle, self.memory, 0)
        self.view = vk.vkCreateImageView(
            ctx.device,
            vk.VkImageViewCreateInfo(
                image=self.handle,
                viewType=vk.VK_IMAGE_VIEW_TYPE_2D_ARRAY if layers > 1 or array else vk.VK_IMAGE_VIEW_TYPE_2D,
                format=vk_format,
                subresourceRange=self.subresource_range(),
            ),
            None,
        )
        super().__init__(ctx)

    def subresource_range(self, base_level: int = 0, levels: int | None = None):
        return vk.VkImageSubresourceRange(
            aspectMask=self.aspect,
            baseMipLevel=base_level,
            levelCount=self.mip_levels - base_level if levels is None else levels,
            baseArrayLayer=0,
            layerCount=self.layers,
        )

    def level_extent(self, level: int) -> tuple[int, int]:
        return max(1, self.width >> level), max(1, self.height >> level)

    def _release(self, device) -> None:
        vk.vkDestroyImageView(device, self.view, None)
        vk.vkDestroyImage(device, self.handle, None)
        vk.vkFreeMemory(device, self.memory, None)


class Sampler(GpuResource):
    """A sampler: nearest for the compute passes' own filtering by texelFetch; `linear` with
    `max_lod` (the highest level it may sample) for the raster pass's mip-mapped textures and
    the stroke textures' hardware filter."""

    kind = "sampler"

    def __init__(self, ctx: GpuContext, linear: bool = False, max_lod: float = 0.0) -> None:
        flt = vk.VK_FILTER_LINEAR if linear else vk.VK_FILTER_NEAREST
        mip = vk.VK_SAMPLER_MIPMAP_MODE_LINEAR if linear else vk.VK_SAMPLER_MIPMAP_MODE_NEAREST
        self.handle = vk.vkCreateSampler(
            ctx.device,
            vk.VkSamplerCreateInfo(
                magFilter=flt,
                minFilter=flt,
                mipmapMode=mip,
                addressModeU=vk.VK_SAMPLER_ADDRESS_MODE_REPEAT,
                addressModeV=vk.VK_SAMPLER_ADDRESS_MODE_REPEAT,
                addressModeW=vk.VK_SAMPLER_ADDRESS_MODE_REPEAT,
                maxLod=max_lod,
            ),
            None,
        )
        super().__init__(ctx)

    def _release(self, device) -> None:
        vk.vkDestroySampler(device, self.handle, None)
