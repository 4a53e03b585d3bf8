"""Command buffers recorded once and resubmitted, fences that time out, barriers,
timestamp queries, and one-shot transfers (used only while setting things up).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from vkhatch.errors import DeviceError
from vkhatch.gpu import vk
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Buffer, Image
from vkhatch.gpu.resource import GpuResource

NS_PER_S = 1e9


class Fence(GpuResource):
    kind = "fence"

    def __init__(self, ctx: GpuContext) -> None:
        self.handle = vk.vkCreateFence(ctx.device, vk.VkFenceCreateInfo(), None)
        super().__init__(ctx)

    def wait(self) -> None:
        """Wait for the fence, raising DeviceError instead of hanging past the context's timeout."""
        timeout_ns = int(self.ctx.fence_timeout_s * NS_PER_S)
        try:
            vk.vkWaitForFences(self.ctx.device, 1, [self.handle], vk.VK_TRUE, timeout_ns)
        except vk.VkTimeout as exc:
            self.ctx.stalled = True  # close() must not wait for this work without a limit
            raise DeviceError(f"GPU work did not finish within {self.ctx.fence_timeout_s:g} s") from exc
        except vk.VulkanCallError as exc:
            if exc.result == "VK_ERROR_DEVICE_LOST":
                self.ctx.stalled = True
                raise DeviceError("the Vulkan device was lost while rendering") from exc
            raise
        self.ctx.stalled = False

    def reset(self) -> None:
        vk.vkResetFences(self.ctx.device, 1, [self.handle])

    def _release(self, device) -> None:
        vk.vkDestroyFence(device, self.handle, None)


class CommandBuffer(GpuResource):
    """A primary command buffer meant to be recorded once and submitted many times."""

    kind = "command_buffer"

    def __init__(self, ctx: GpuContext) -> None:
        self.handle = vk.vkAllocateCommandBuffers(
            ctx.device,
            vk.VkCommandBufferAllocateInfo(
                commandPool=ctx.command_pool, level=vk.VK_COMMAND_BUFFER_LEVEL_PRIMARY, commandBufferCount=1
            ),
        )[0]
        self.recorded = False
        super().__init__(ctx)

    @contextmanager
    def record(self) -> Iterator[object]:
        """Begin recording (discarding what was recorded before); yields the native handle."""
        vk.vkResetCommandBuffer(self.handle, 0)
        vk.vkBeginCommandBuffer(self.handle, vk.VkCommandBufferBeginInfo())
        yield self.handle
        vk.vkEndCommandBuffer(self.handle)
        self.recorded = True

    def _release(self, device) -> None:
        vk.vkFreeCommandBuffers(device, self.ctx.command_pool, 1, [self.handle])


def submit_and_wait(ctx: GpuContext, commands: Sequence[CommandBuffer], fence: Fence) -> None:
    """Submit recorded command buffers in order on the context's queue and wait for them."""
    for command in commands:
        if command.closed:
            raise DeviceError("internal error: submitting a command buffer that was released")
        if not command.recorded:
            raise DeviceError("internal error: submitting a command buffer that was never recorded")
    fence.reset()
    vk.vkQueueSubmit(ctx.queue, 1, [vk.VkSubmitInfo(pCommandBuffers=[c.handle for c in commands])], fence.handle)
    fence.wait()


class TimestampQueries(GpuResource):
    """A pool of timestamp queries; `read_ns()` gives them in nanoseconds."""

    kind = "query_pool"

    def __init__(self, ctx: GpuContext, count: int) -> None:
        self.count = count
        self.handle = vk.vkCreateQueryPool(
            ctx.device, vk.VkQueryPoolCreateInfo(queryType=vk.VK_QUERY_TYPE_TIMESTAMP, queryCount=count), None
        )
        self._data = vk.ffi.new("uint64_t[]", count)
        super().__init__(ctx)

    def reset(self, cmd, first: int, count: int) -> None:
        vk.vkCmdResetQueryPool(cmd, self.handle, first, count)

    def write(self, cmd, index: int, stage: int = vk.VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT) -> None:
        vk.vkCmdWriteTimestamp(cmd, stage, self.handle, index)

    def read_ns(self, first: int, count: int) -> np.ndarray:
        flags = vk.VK_QUERY_RESULT_64_BIT | vk.VK_QUERY_RESULT_WAIT_BIT
        vk.vkGetQueryPoolResults(self.ctx.device, self.handle, first, count, 8 * count, self._data + first, 8, flags)
        ticks = np.frombuffer(vk.ffi.buffer(self._data + first, 8 * count), dtype=np.uint64).copy()
        bits = self.ctx.timestamp_valid_bits
        if bits == 0:  # the queue has no timestamps: timings are unknown, not zero
            return np.full(count, np.nan)
        if bits < 64:
            ticks &= np.uint64((1 << bits) - 1)
        return ticks.astype(np.float64) * self.ctx.timestamp_period_ns

    def _release(self, device) -> None:
        vk.vkDestroyQueryPool(device, self.handle, None)


# -- barriers -------------------------------------------------------------------------------


def image_barrier(
    cmd,
    image: Image,
    old_layout: int,
    new_layout: int,
    src_stage: int,
    dst_stage: int,
    src_access: int,
    dst_access: int,
) -> None:
    barrier = vk.VkImageMemoryBarrier(
        srcAccessMask=src_access,
        dstAccessMask=dst_access,
        oldLayout=old_layout,
        newLayout=new_layout,
        srcQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED,
        dstQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED,
        image=image.handle,
        subresourceRange=image.subresource_range(),
    )
    vk.vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, None, 0, None, 1, [barrier])


def memory_barrier(cmd, src_stage: int, dst_stage: int, src_access: int, dst_access: int) -> None:
    barrier = vk.VkMemoryBarrier(srcAccessMask=src_access, dstAccessMask=dst_access)
    vk.vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, [barrier], 0, None, 0, None)


def copy_image_to_buffer(
    cmd,
    image: Image,
    buffer: Buffer,
    layout: int = vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
    level: int = 0,
    extent: tuple[int, int] | None = None,
) -> None:
    """Copy one level of an image in `layout` (or its top-left `extent` pixels) into the start
    of a buffer, tightly packed."""
    width, height = image.level_extent(level) if extent is None else extent
    region = vk.VkBufferImageCopy(
        bufferOffset=0,
        imageSubresource=vk.VkImageSubresourceLayers(
            aspectMask=image.aspect, mipLevel=level, baseArrayLayer=0, layerCount=1
        ),
        imageExtent=vk.VkExtent3D(width=width, height=height, depth=1),
    )
    vk.vkCmdCopyImageToBuffer(cmd, image.handle, layout, buffer.handle, 1, [region])


# -- one-shot transfers: set-up time only, never per frame ------------------------------------


@contextmanager
def one_shot(ctx: GpuContext) -> Iterator[object]:
    """Record commands, then submit them and wait, on the context's kept command buffer and
    fence (`Transfers`; a one_shot inside another makes its own)."""
    kit = transfers(ctx)
    if kit.recording:
        with CommandBuffer(ctx) as command, Fence(ctx) as fence:
            with command.record() as cmd:
                yield cmd
            submit_and_wait(ctx, [command], fence)
        return
    kit.recording = True
    try:
        with kit.command.record() as cmd:
            yield cmd
        submit_and_wait(ctx, [kit.command], kit.fence)
    finally:
        kit.recording = False


STAGING_KEPT = 16 << 20  # bytes: a staging buffer up to this size is kept for the next transfer
STAGING_USAGE = vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT


class Transfers:
    """What a context's one-shot uploads and downloads reuse: one command buffer, one fence
    and a host-visible staging buffer (grown as needed, up to STAGING_KEPT bytes), so that a
    restyle that uploads textures makes no Vulkan object once warm. The context closes them."""

    def __init__(self, ctx: GpuContext) -> None:
        self.command = CommandBuffer(ctx)
        self.fence = Fence(ctx)
        self.staging: Buffer | None = None
        self.recording = False
        self.staging_in_use = False


def transfers(ctx: GpuContext) -> Transfers:
    """The context's Transfers, made with its first one-shot transfer."""
    if ctx.transfers is None:
        ctx.transfers = Transfers(ctx)
    return ctx.transfers


@contextmanager
def staging_buffer(ctx: GpuContext, nbytes: int) -> Iterator[Buffer]:
    """A host-visible buffer of at least `nbytes`: the kept one where it is free and small
    enough, else one of its own, freed after."""
    kit = transfers(ctx)
    if nbytes > STAGING_KEPT or kit.staging_in_use:
        with Buffer(ctx, nbytes, STAGING_USAGE, host=True) as own:
            yield own
        return
    if kit.staging is None or kit.staging.size < nbytes:
        if kit.staging is not None:
            kit.staging.close()
        kit.staging = Buffer(ctx, max(nbytes, 1 << 20), STAGING_USAGE, host=True)
    kit.staging_in_use = True
    try:
        yield kit.staging
    finally:
        kit.staging_in_use = False


def upload_buffer(ctx: GpuContext, buffer: Buffer, data: np.ndarray) -> None:
    """Fill a device buffer through a host-visible staging buffer."""
    raw = np.ascontiguousarray(data)
    with staging_buffer(ctx, raw.nbytes) as staging:
        staging.write(raw)
        with one_shot(ctx) as cmd:
            vk.vkCmdCopyBuffer(cmd, staging.handle, buffer.handle, 1, [vk.VkBufferCopy(size=raw.nbytes)])


def upload_storage_buffer(ctx: GpuContext, buffer: Buffer | None, data: np.ndarray) -> Buffer:
    """Upload `data` into a device storage buffer: into `buffer` where it has data's size,
    else into a new one (`buffer`, if any, closed). Returns the buffer holding it."""
    raw = np.ascontiguousarray(data)
    if buffer is None or buffer.size != raw.nbytes:
        if buffer is not None:
            buffer.close()
        buffer = Buffer(ctx, raw.nbytes, vk.VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT)
    upload_buffer(ctx, buffer, raw)
    return buffer


def upload_image(ctx: GpuContext, image: Image, levels: Sequence[np.ndarray], final_layout: int) -> None:
    """Upload every mip level of `image` (level 0 first) and leave it in `final_layout`.

    Level arrays are (height, width[, channels]), or (layers, height, width[, channels])
    for an array image."""
    if len(levels) != image.mip_levels:
        raise ValueError(f"image has {image.mip_levels} levels, got {len(levels)} arrays")
    raws = [np.ascontiguousarray(level) for level in levels]
    offsets = np.cumsum([0] + [r.nbytes for r in raws])
    with staging_buffer(ctx, int(offsets[-1])) as staging:
        regions = []
        for level, (raw, offset) in enumerate(zip(raws, offsets[:-1], strict=True)):
            width, height = image.level_extent(level)
            shape = (image.layers, height, width) if image.layers > 1 else (height, width)
            if raw.shape[: len(shape)] != shape:
                raise ValueError(f"level {level} must start with shape {shape}, got {raw.shape}")
            staging.write(raw, int(offset))
            regions.append(
                vk.VkBufferImageCopy(
                    bufferOffset=int(offset),
                    imageSubresource=vk.VkImageSubresourceLayers(
                        aspectMask=image.aspect, mipLevel=level, baseArrayLayer=0, layerCount=image.layers
                    ),
                    imageExtent=vk.VkExtent3D(width=width, height=height, depth=1),
                )
            )
        with one_shot(ctx) as cmd:
            image_barrier(
                cmd, image, vk.VK_IMAGE_LAYOUT_UNDEFINED, vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                vk.VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, vk.VK_PIPELINE_STAGE_TRANSFER_BIT,
                0, vk.VK_ACCESS_TRANSFER_WRITE_BIT,
            )  # fmt: skip
            vk.vkCmdCopyBufferToImage(
                cmd, staging.handle, image.handle, vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, len(regions), regions
            )
            image_barrier(
                cmd, image, vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, final_layout,
                vk.VK_PIPELINE_STAGE_TRANSFER_BIT, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                vk.VK_ACCESS_TRANSFER_WRITE_BIT, vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_SHADER_WRITE_BIT,
            )  # fmt: skip


def download_image(ctx: GpuContext, image: Image, layout: int, dtype, channels: int) -> np.ndarray:
    """Read level 0 of an image that is in `layout`, returning (height, width, channels)."""
    nbytes = image.width * image.height * channels * np.dtype(dtype).itemsize
    with staging_buffer(ctx, nbytes) as staging:
        with one_shot(ctx) as cmd:
            image_barrier(
                cmd, image, layout, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, vk.VK_PIPELINE_STAGE_TRANSFER_BIT,
                vk.VK_ACCESS_MEMORY_WRITE_BIT, vk.VK_ACCESS_TRANSFER_READ_BIT,
            )  # fmt: skip
            copy_image_to_buffer(cmd, image, staging)
            memory_barrier(
                cmd, vk.VK_PIPELINE_STAGE_TRANSFER_BIT, vk.VK_PIPELINE_STAGE_HOST_BIT,
                vk.VK_ACCESS_TRANSFER_WRITE_BIT, vk.VK_ACCESS_HOST_READ_BIT,
            )  # fmt: skip
            image_barrier(
                cmd, image, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, layout,
                vk.VK_PIPELINE_STAGE_TRANSFER_BIT, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                vk.VK_ACCESS_TRANSFER_READ_BIT, vk.VK_ACCESS_MEMORY_READ_BIT | vk.VK_ACCESS_MEMORY_WRITE_BIT,
            )  # fmt: skip
        count = image.width * image.height * channels
        return staging.read(dtype, count=count).reshape(image.height, image.width, channels)
