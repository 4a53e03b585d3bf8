"""The Vulkan instance, device and queue, plus the bookkeeping every resource shares.

Device choice: an explicit `device=` argument, else the VKHATCH_DEVICE environment
variable, else the CPU device (Mesa lavapipe) with the newest driver, else the first device.
A choice is an index into the device list or a case-insensitive part of its name or of its
driver's name and info (e.g. "Mesa 22"). Before any instance is made, the lavapipe that
tools/install_lavapipe.sh put in the environment is offered to the loader (gpu/drivers.py).
"""

from __future__ import annotations

import os
from collections import Counter
from typing import Protocol

from vkhatch.errors import DeviceError
from vkhatch.gpu import drivers, vk
from vkhatch.gpu import validation as val
from vkhatch.gpu.pipeline_cache import PipelineCache

DEFAULT_FENCE_TIMEOUT_S = 60.0


class _Releasable(Protocol):
    def close(self) -> None: ...


API_VERSION = vk.VK_MAKE_VERSION(1, 2, 0)


def _new_instance(info):
    drivers.offer_drivers()
    try:
        return vk.vkCreateInstance(info, None)
    except vk.VulkanCallError as exc:
        raise DeviceError(f"cannot create a Vulkan instance ({exc.result}): is a Vulkan driver installed?") from exc


def list_devices() -> list[drivers.DeviceInfo]:
    """The Vulkan devices the loader sees, in enumeration order, with their drivers."""
    instance = _new_instance(vk.VkInstanceCreateInfo(pApplicationInfo=vk.VkApplicationInfo(apiVersion=API_VERSION)))
    try:
        return [drivers.describe(pd, i) for i, pd in enumerate(vk.vkEnumeratePhysicalDevices(instance))]
    finally:
        vk.vkDestroyInstance(instance, None)


class GpuContext:
    """One Vulkan device and queue. Close it (or use `with`) to release everything made on it."""

    def __init__(
        self,
        device: str | int | None = None,
        validation: bool | None = None,
        fence_timeout_s: float = DEFAULT_FENCE_TIMEOUT_S,
    ) -> None:
        self.fence_timeout_s = fence_timeout_s
        self._init_state()
        try:
            self._create_instance(val.validation_requested(validation))
            self._pick_physical_device(device if device is not None else os.environ.get("VKHATCH_DEVICE"))
            self._create_device()
        except BaseException:
            self.close()
            raise

    # -- set-up ---------------------------------------------------------------------------

    def _init_state(self) -> None:
        self.instance = None
        self.device = None
        self.messenger = None
        self.validation_log: val.ValidationLog | None = None
        self._log_id: int | None = None
        self._children: list[_Releasable] = []
        self.created: Counter[str] = Counter()  # Vulkan objects created, by kind
        self.stalled = False  # set while submitted work has outlived a fence timeout
        self.pipeline_cache = None  # every pipeline is made through it (gpu/pipeline_cache.py)
        self.transfers = None  # the one-shot transfers' kept objects (vkhatch/gpu/commands.py Transfers)
        self._closed = False

    def _create_instance(self, validation: bool) -> None:
        layers, extensions, chained = [], [], None
        if validation:
            available = {p.layerName for p in vk.vkEnumerateInstanceLayerProperties()}
            available = {n if isinstance(n, str) else vk.ffi.string(n).decode() for n in available}
            if val.VALIDATION_LAYER not in available:
                raise DeviceError(
                    f"validation requested but {val.VALIDATION_LAYER} is not installed "
                    "(Debian: apt-get install vulkan-validationlayers)"
                )
            layers.append(val.VALIDATION_LAYER)
            extensions.append(vk.VK_EXT_DEBUG_UTILS_EXTENSION_NAME)
            self._log_id, self.validation_log = val.register_log()
            messenger_info = val.messenger_create_info(self._log_id)
            self._features = val.validation_features()
            self._features.pNext = vk.ffi.addressof(messenger_info)
            chained = self._features  # instance -> validation features -> messenger (creation-time messages)
        app = vk.VkApplicationInfo(pApplicationName="vkhatch", pEngineName="vkhatch", apiVersion=API_VERSION)
        info = vk.VkInstanceCreateInfo(
            pNext=chained,
            pApplicationInfo=app,
            ppEnabledLayerNames=layers,
            ppEnabledExtensionNames=extensions,
        )
        self.instance = _new_instance(info)
        if validation:
            create = vk.vkGetInstanceProcAddr(self.instance, "vkCreateDebugUtilsMessengerEXT")
            self._destroy_messenger = vk.vkGetInstanceProcAddr(self.instance, "vkDestroyDebugUtilsMessengerEXT")
            self._messenger_info = messenger_info  # the layer keeps pUserData; keep the struct alive
            self.messenger = create(self.instance, messenger_info, None)

    def _pick_physical_device(self, choice: str | int | None) -> None:
        devices = vk.vkEnumeratePhysicalDevices(self.instance)
        if not devices:
            raise DeviceError("no Vulkan device found (Debian: apt-get install mesa-vulkan-drivers for lavapipe)")
        infos = [drivers.describe(pd, i) for i, pd in enumerate(devices)]
        listing = "; ".join(f"{d.index}: {d.label}" for d in infos)
        text = str(choice).strip() if choice is not None else ""
        if text == "":
            index = drivers.default_device(infos)
        elif (isinstance(choice, int) or text.isascii() and text.isdigit()) and 0 <= int(text) < len(devices):
            index = int(text)
        elif isinstance(choice, int) or text.isascii() and text.isdigit():
            raise DeviceError(f"device index {choice} out of range; devices: {listing}")
        else:
            matches = [d.index for d in infos if text.lower() in d.label.lower()]
            if not matches:
                raise DeviceError(f"no Vulkan device matches {choice!r}; devices: {listing}")
            index = matches[0]
        self.physical_device = devices[index]
        self.device_info = infos[index]
        self.properties = vk.vkGetPhysicalDeviceProperties(self.physical_device)
        self.device_name = self.device_info.name
        self.limits = self.properties.limits
        self.memory_properties = vk.vkGetPhysicalDeviceMemoryProperties(self.physical_device)
        families = vk.vkGetPhysicalDeviceQueueFamilyProperties(self.physical_device)
        wanted = vk.VK_QUEUE_GRAPHICS_BIT | vk.VK_QUEUE_COMPUTE_BIT
        for i, family in enumerate(families):
            if family.queueFlags & wanted == wanted:
                self.queue_family = i
                self.timestamp_valid_bits = family.timestampValidBits
                break
        else:
            raise DeviceError(f"device {self.device_name!r} has no queue for both graphics and compute")

    def _create_device(self) -> None:
        queue_info = vk.VkDeviceQueueCreateInfo(
            queueFamilyIndex=self.queue_family, queueCount=1, pQueuePriorities=[1.0]
        )
        info = vk.VkDeviceCreateInfo(pQueueCreateInfos=[queue_info], pEnabledFeatures=vk.VkPhysicalDeviceFeatures())
        self.device = vk.vkCreateDevice(self.physical_device, info, None)
        self.queue = vk.vkGetDeviceQueue(self.device, self.queue_family, 0)
        self.command_pool = vk.vkCreateCommandPool(
            self.device,
            vk.VkCommandPoolCreateInfo(
                queueFamilyIndex=self.queue_family, flags=vk.VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT
            ),
            None,
        )
        self.pipeline_cache = PipelineCache(self.device, self.properties)

    # -- bookkeeping shared by resources ---------------------------------------------------

    def adopt(self, resource: _Releasable, kind: str) -> None:
        """Record a resource made on this context so `close()` releases it if its owner forgot."""
        if self._closed:
            raise DeviceError("the GPU context is closed")
        self._children.append(resource)
        self.created[kind] += 1

    def forget(self, resource: _Releasable) -> None:
        try:
            self._children.remove(resource)
        except ValueError:
            pass

    @property
    def live_resources(self) -> int:
        return len(self._children)

    def memory_type(self, type_bits: int, flags: int) -> int:
        """Index of the first memory type allowed by `type_bits` that has all of `flags`."""
        for i in range(self.memory_properties.memoryTypeCount):
            if type_bits & (1 << i) and self.memory_properties.memoryTypes[i].propertyFlags & flags == flags:
                return i
        raise DeviceError(f"device {self.device_name!r} has no memory type with flags {flags:#x}")

    @property
    def timestamp_period_ns(self) -> float:
        return float(self.limits.timestampPeriod)

    @property
    def max_image_size(self) -> int:
        return int(
            min(self.limits.maxImageDimension2D, self.limits.maxFramebufferWidth, self.limits.maxFramebufferHeight)
        )

    def wait_idle(self) -> None:
        if self.device is not None:
            vk.vkDeviceWaitIdle(self.device)

    # -- teardown --------------------------------------------------------------------------

    def close(self) -> None:
        """Release every resource still alive, then the device and instance. Safe to call twice."""
        if getattr(self, "_closed", True):
            return
        self._closed = True
        if self.device is not None and self.stalled:
            # Work that timed out may still run: waiting could hang, destroying is undefined.
            # Abandon the device (the process exit reclaims it) rather than do either.
            self._children.clear()
            self.device = None
        if self.device is not None:
            vk.vkDeviceWaitIdle(self.device)
            for child in reversed(list(self._children)):
                child.close()
            self._children.clear()
            self.pipeline_cache.close()
            vk.vkDestroyCommandPool(self.device, self.command_pool, None)
            vk.vkDestroyDevice(self.device, None)
            self.device = None
        if self.messenger is not None:
            self._destroy_messenger(self.instance, self.messenger, None)
            self.messenger = None
        if self.instance is not None:
            vk.vkDestroyInstance(self.instance, None)
            self.instance = None
        if self._log_id is not None:
            val.unregister_log(self._log_id)
            self._log_id = None

    def __enter__(self) -> GpuContext:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
