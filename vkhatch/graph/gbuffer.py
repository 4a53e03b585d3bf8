"""The G-buffer: one image per channel, allocated only for the channels called for.

Channel locations and formats must match glsl/include/gbuffer_layout.glsl.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import vulkan as vk

from vkhatch.errors import InputError
from vkhatch.gpu.commands import download_image, upload_image
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import FORMATS, Image
from vkhatch.model.depth import DEFAULT_DEPTH_TERMS
from vkhatch.reference.packing import pack_depth, pack_normal, unpack_depth, unpack_normal


@dataclass(frozen=True)
class Channel:
    name: str
    location: int | None  # fragment-shader output location; None: the raster's depth attachment
    format: str  # key of vkhatch.gpu.memory.FORMATS
    meaning: str
    clear: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # the raster pass's background value


CHANNELS = {
    c.name: c
    for c in (
        # Packed (vkhatch/reference/packing.py): the arrays of upload / download are the
        # decoded (H, W, 4) normal, xyz + coverage, as the passes' load_normal reads it.
        Channel(
            "normal",
            0,
            "rg16snorm",
            "view-space unit normal facing the camera, octahedral, halved; (1, 1) = background",
            clear=(1.0, 1.0, 0.0, 0.0),
        ),
        Channel("uv", 1, "rg32f", "surface UV (mesh UVs, or the box-projection fallback)"),
        Channel("uv_deriv", 2, "rgba16f", "dUV/dx in xy, dUV/dy in zw, per pixel"),
        # The raster's depth attachment, reversed-Z (vkhatch/reference/packing.py): the arrays
        # of upload / download are linear depth; the passes read it sampled (include/depth.glsl).
        Channel(
            "depth",
            None,
            "d32",
            "linear view depth in front of the camera, as the reversed-Z depth attachment; 0 = background",
        ),
        Channel("base_color", 3, "rgba8", "material colour x vertex colour x texture"),
        Channel("object_id", 4, "r32f", "scene object index + 1 (exact in float32); 0 = background"),
        # Box and triplanar parametrizations (style uv = "box" | "triplanar") only; two
        # channels, since lavapipe attaches at most 8: the unit object-space normal's x and y
        # ride in their w (weights need only squares: n_z^2 = 1 - n_x^2 - n_y^2).
        Channel("object_position", 5, "rgba32f", "object-space position in box units (xyz); w = normal x"),
        Channel("object_rate", 6, "rgba16f", "screen-space gradient lengths of object_position x, y, z; w = normal y"),
    )
}
DEPTH = "depth"  # the channel that is the raster's depth attachment
ATTACHED = tuple(c for c in CHANNELS.values() if c.location is not None)  # the colour attachments
LOCATIONS = max(c.location for c in ATTACHED) + 1
# Channels whose stored bits are a packing of the arrays upload takes and download gives:
# name -> (pack, unpack, channels of the unpacked array).
PACKED = {"normal": (pack_normal, unpack_normal, 4)}


def compute_spirv(shader: str) -> str:
    """The compiled compute shader's file name (tools/build_shaders.py writes it)."""
    return f"{shader}.comp.spv"


USAGE = (
    vk.VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT
    | vk.VK_IMAGE_USAGE_STORAGE_BIT
    | vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT
    | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT
)
DEPTH_USAGE = (
    vk.VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT
    | vk.VK_IMAGE_USAGE_SAMPLED_BIT
    | vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT
    | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT
)


def channel_image(ctx: GpuContext, name: str, width: int, height: int) -> Image:
    """A channel's image: a colour attachment and storage image, or the depth attachment."""
    fmt = FORMATS[CHANNELS[name].format]
    if name == DEPTH:
        return Image(ctx, width, height, fmt.vk_format, DEPTH_USAGE, aspect=vk.VK_IMAGE_ASPECT_DEPTH_BIT)
    return Image(ctx, width, height, fmt.vk_format, USAGE)


def ordered_channels(names: Iterable[str]) -> tuple[str, ...]:
    """The named channels in location order; unknown names are an error."""
    names = set(names)
    unknown = names - CHANNELS.keys()
    if unknown:
        raise InputError(f"unknown G-buffer channel(s): {', '.join(sorted(unknown))}")
    order = list(CHANNELS)
    return tuple(sorted(names, key=order.index))


class GBuffer:
    """Images for a set of channels at one size; they live in GENERAL layout between passes."""

    def __init__(self, ctx: GpuContext, width: int, height: int, channels: Iterable[str]) -> None:
        self.ctx, self.width, self.height = ctx, width, height
        self.channels = ordered_channels(channels)
        self.images: dict[str, Image] = {}
        # The depth channel's reversed-Z terms (vkhatch/model/depth.py): the raster pass
        # sets its camera's; upload and download convert linear depth with them.
        self.depth_terms: tuple[float, float] = DEFAULT_DEPTH_TERMS
        try:
            for name in self.channels:
                self.images[name] = channel_image(ctx, name, width, height)
        except BaseException:
            self.close()
            raise

    def grow(self, channels: Iterable[str]) -> tuple[str, ...]:
        """Allocate those of `channels` not allocated yet, keeping the images already here
        (and what is bound to them); returns the names added. All or nothing: an image that
        cannot be made leaves the G-buffer as it was."""
        added = tuple(name for name in ordered_channels(channels) if name not in self.images)
        made: dict[str, Image] = {}
        try:
            for name in added:
                made[name] = channel_image(self.ctx, name, self.width, self.height)
        except BaseException:
            for image in made.values():
                image.close()
            raise
        self.images.update(made)
        self.channels = ordered_channels(self.images)
        return added

    def shrink(self, names: Iterable[str]) -> None:
        """Release channels `grow` added (undoing it when what depends on them failed)."""
        for name in names:
            self.images.pop(name).close()
        self.channels = ordered_channels(self.images)

    def clear_colors(self) -> list[tuple[float, float, float, float]]:
        """The raster pass's clear value of each output location."""
        values = [(0.0, 0.0, 0.0, 0.0)] * LOCATIONS
        for c in ATTACHED:
            values[c.location] = c.clear
        return values

    def by_location(self) -> list[Image | None]:
        """Images indexed by output location, None where a channel is not allocated."""
        slots: list[Image | None] = [None] * LOCATIONS
        for name, image in self.images.items():
            if CHANNELS[name].location is not None:
                slots[CHANNELS[name].location] = image
        return slots

    def upload(self, arrays: dict[str, np.ndarray]) -> None:
        """Fill channels from arrays (H, W, C) (e.g. a stored G-buffer); layout becomes GENERAL.
        Every channel is checked before any is uploaded: a refused call leaves the G-buffer as it was."""
        checked = {}
        for name in self.channels:
            if name not in arrays:
                raise InputError(f"G-buffer data has no {name!r} channel")
            fmt = FORMATS[CHANNELS[name].format]
            data = np.asarray(arrays[name])
            if data.ndim == 2:
                data = data[:, :, None]
            channels = PACKED[name][2] if name in PACKED else fmt.channels
            if data.shape != (self.height, self.width, channels):
                raise InputError(
                    f"G-buffer channel {name!r} must be {self.height}x{self.width}x{channels}, got {data.shape}"
                )
            if name == DEPTH:
                checked[name] = pack_depth(data, self.depth_terms)
            else:
                checked[name] = PACKED[name][0](data) if name in PACKED else data.astype(fmt.dtype)
        for name, data in checked.items():
            upload_image(self.ctx, self.images[name], [data], vk.VK_IMAGE_LAYOUT_GENERAL)

    def download(self) -> dict[str, np.ndarray]:
        """Copies of every allocated channel as numpy arrays (H, W, C); packed channels decoded
        (in float64), the depth as linear depth (float32, from the D32 value with the terms)."""
        out = {}
        for name, image in self.images.items():
            fmt = FORMATS[CHANNELS[name].format]
            out[name] = download_image(self.ctx, image, vk.VK_IMAGE_LAYOUT_GENERAL, fmt.dtype, fmt.channels)
            if name in PACKED:
                out[name] = PACKED[name][1](out[name])
            elif name == DEPTH:
                out[name] = unpack_depth(out[name], self.depth_terms).astype(np.float32)
        return out

    def download_stored(self, name: str) -> np.ndarray:
        """One channel's stored values as they are (a packed channel not decoded)."""
        fmt = FORMATS[CHANNELS[name].format]
        return download_image(self.ctx, self.images[name], vk.VK_IMAGE_LAYOUT_GENERAL, fmt.dtype, fmt.channels)

    def close(self) -> None:
        for image in self.images.values():
            image.close()
