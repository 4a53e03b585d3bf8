"""Exceptions that vkhatch raises for bad input or a failing device.

Every message is one line that names the problem, so the CLI can print it as is.
"""


class VkhatchError(Exception):
    """Base class: anything vkhatch refuses or cannot do."""


class InputError(VkhatchError, ValueError):
    """Bad input: a missing or malformed file, NaN geometry, an impossible size or parameter."""


class DeviceError(VkhatchError, RuntimeError):
    """The Vulkan device is missing, failed, or timed out."""
