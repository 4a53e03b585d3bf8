"""Compiled pipelines kept on disk between processes (a VkPipelineCache).

Every pipeline the renderer makes goes through the context's cache; the cache starts from
the file a previous process saved for the same device and driver (the name holds the
vendor, the device and the driver's pipelineCacheUUID, so another driver never reads it),
and is saved when the context closes if it learnt something. The driver validates what it
is given: a stale or corrupt file costs only a compile. Lavapipe keeps nothing in it (its
data is the 32-byte header alone, measured in docs/benchmarks.md), so on the CPU driver this
changes nothing; a GPU driver's cache saves its shader compiles. The folder is the disk
cache's (vkhatch/textures/disk_cache.py: $VKHATCH_CACHE_DIR, "off" for none).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from vkhatch.gpu import vk
from vkhatch.textures.disk_cache import cache_dir

HEADER_BYTES = 32  # VkPipelineCacheHeaderVersionOne: a cache holding no pipeline


def cache_file(properties) -> Path | None:
    """Where this device and driver's pipelines are kept, or None when the disk cache is off."""
    folder = cache_dir()
    if folder is None:
        return None
    uuid = bytes(vk.ffi.buffer(properties.pipelineCacheUUID, vk.VK_UUID_SIZE)).hex()
    return folder / f"pipelines-{properties.vendorID:x}-{properties.deviceID:x}-{uuid}.bin"


class PipelineCache:
    """The context's VkPipelineCache, started from its file and saved to it on close."""

    def __init__(self, device, properties) -> None:
        self.device = device
        self.path = cache_file(properties)
        self.loaded = b""
        if self.path is not None:
            try:
                self.loaded = self.path.read_bytes()
            except OSError:
                self.loaded = b""
        initial = vk.ffi.from_buffer(self.loaded) if self.loaded else None
        info = vk.VkPipelineCacheCreateInfo(initialDataSize=len(self.loaded), pInitialData=initial)
        self.handle = vk.vkCreatePipelineCache(device, info, None)

    def data(self) -> bytes:
        """What the driver would store now (the python bindings lack this call: cffi's)."""
        size = vk.ffi.new("size_t *")
        vk.lib.vkGetPipelineCacheData(self.device, self.handle, size, vk.ffi.NULL)
        buffer = vk.ffi.new("char[]", size[0])
        if vk.lib.vkGetPipelineCacheData(self.device, self.handle, size, buffer) != vk.VK_SUCCESS:
            return b""
        return bytes(vk.ffi.buffer(buffer, size[0]))

    def save(self) -> None:
        """Write the cache when it holds more than what was loaded; silently skip a folder
        that cannot be written (the cache can only make pipelines faster)."""
        if self.path is None:
            return
        data = self.data()
        if len(data) <= HEADER_BYTES or data == self.loaded:
            return
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=self.path.parent, delete=False, suffix=".tmp") as out:
                out.write(data)
            os.replace(out.name, self.path)
            self.loaded = data
        except OSError:
            pass

    def close(self) -> None:
        if self.handle is not None:
            self.save()
            vk.vkDestroyPipelineCache(self.device, self.handle, None)
            self.handle = None
