"""The `vulkan` package as vkhatch/gpu/ uses it: the same names, except that a vk* call
that fails with a Vulkan error code raises VulkanCallError, a DeviceError naming the call
and the code in one line ("vkCreateImage failed: VK_ERROR_OUT_OF_DEVICE_MEMORY"), instead
of the package's bare VkError subclass, which carries no message.

Non-error result codes (VK_TIMEOUT, VK_NOT_READY, ...) still raise the package's own
VkException subclasses, e.g. VkTimeout, for callers that expect them (Fence.wait).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable

import vulkan as _vulkan
from vulkan import *  # noqa: F403 - constants, structs, ffi and exception classes, unchanged

from vkhatch.errors import DeviceError


class VulkanCallError(DeviceError):
    """A Vulkan call returned an error code; `function` and `result` name them."""

    def __init__(self, function: str, result: str) -> None:
        super().__init__(f"{function} failed: {result}")
        self.function = function
        self.result = result


def result_name(error: BaseException) -> str:
    """The result code's name, e.g. VK_ERROR_OUT_OF_DEVICE_MEMORY for VkErrorOutOfDeviceMemory."""
    name = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", type(error).__name__).upper()
    return name if hasattr(_vulkan, name) else type(error).__name__


def checked(name: str, function: Callable) -> Callable:
    """`function` raising VulkanCallError(name, code) where it would raise a VkError."""

    @functools.wraps(function)
    def call(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except _vulkan.VkError as exc:
            raise VulkanCallError(name, result_name(exc)) from exc

    return call


for _name, _value in vars(_vulkan).items():
    if _name.startswith("vk") and callable(_value):
        globals()[_name] = checked(_name, _value)


# Extension functions come from these two; they are checked as well.
def vkGetInstanceProcAddr(instance, name: str) -> Callable:  # noqa: N802 - Vulkan's name
    return checked(name, _vulkan.vkGetInstanceProcAddr(instance, name))


def vkGetDeviceProcAddr(device, name: str) -> Callable:  # noqa: N802 - Vulkan's name
    return checked(name, _vulkan.vkGetDeviceProcAddr(device, name))
