"""Which Vulkan drivers the loader is offered, and which driver each device runs on.

tools/install_lavapipe.sh unpacks lavapipe from Mesa >= 25 into the virtual environment
(`share/vkhatch/lavapipe/lvp_icd.json`) beside the system's Mesa. Before each instance is
created, that manifest is *added* to the drivers the loader finds (VK_ADD_DRIVER_FILES),
so the system's drivers and GPUs stay visible. Both lavapipes call their device
"llvmpipe (LLVM 15.0.6, 256 bits)": they are told apart by VkPhysicalDeviceDriverProperties
(driver info "Mesa 25.0.7 ...") and the API version.

VKHATCH_DRIVER_FILE=PATH offers another manifest instead; VKHATCH_DRIVER_FILE=system offers
none (the system's drivers only). A user's own VK_DRIVER_FILES / VK_ICD_FILENAMES, which
choose the drivers outright, are respected: nothing is added to them.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import vulkan as vk

from vkhatch.errors import DeviceError

DRIVER_FILE_ENV = "VKHATCH_DRIVER_FILE"
SYSTEM_ONLY = ("system", "none")
LOADER_ADD_ENV = "VK_ADD_DRIVER_FILES"
LOADER_EXCLUSIVE_ENVS = ("VK_DRIVER_FILES", "VK_ICD_FILENAMES")


def private_driver_file() -> Path:
    """Where tools/install_lavapipe.sh puts its manifest in the running environment."""
    return Path(sys.prefix) / "share" / "vkhatch" / "lavapipe" / "lvp_icd.json"


def offered_driver_file() -> Path | None:
    """The manifest vkhatch adds to the loader's drivers, or None."""
    choice = os.environ.get(DRIVER_FILE_ENV, "").strip()
    if choice.lower() in SYSTEM_ONLY:
        return None
    if choice:
        path = Path(choice).expanduser()
        if not path.is_file():
            raise DeviceError(f"{DRIVER_FILE_ENV}={choice!r} is not a driver manifest file")
        return path.resolve()
    path = private_driver_file()
    return path if path.is_file() else None


def offer_drivers() -> None:
    """Add the offered manifest to VK_ADD_DRIVER_FILES (once); the loader reads it per instance."""
    path = offered_driver_file()
    if path is None or any(os.environ.get(name) for name in LOADER_EXCLUSIVE_ENVS):
        return
    current = [p for p in os.environ.get(LOADER_ADD_ENV, "").split(os.pathsep) if p]
    if str(path) not in current:
        os.environ[LOADER_ADD_ENV] = os.pathsep.join([*current, str(path)])


def _text(value) -> str:
    return value if isinstance(value, str) else vk.ffi.string(value).decode(errors="replace")


def _version(packed: int) -> str:
    return f"{vk.VK_VERSION_MAJOR(packed)}.{vk.VK_VERSION_MINOR(packed)}.{vk.VK_VERSION_PATCH(packed)}"


DEVICE_TYPES = {
    vk.VK_PHYSICAL_DEVICE_TYPE_CPU: "cpu",
    vk.VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: "integrated gpu",
    vk.VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: "discrete gpu",
    vk.VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: "virtual gpu",
}


@dataclass(frozen=True)
class DeviceInfo:
    """One physical device as vkhatch lists and chooses it."""

    index: int
    name: str
    kind: str  # "cpu", "discrete gpu", ...
    driver_name: str  # e.g. "llvmpipe"
    driver_info: str  # e.g. "Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)"
    api_version: str  # e.g. "1.4.305"
    api_packed: int

    @property
    def mesa_version(self) -> tuple[int, ...] | None:
        match = re.search(r"Mesa (\d+)\.(\d+)(?:\.(\d+))?", self.driver_info)
        return tuple(int(v or 0) for v in match.groups()) if match else None

    @property
    def label(self) -> str:
        """What a --device choice is matched against: the name, then the driver."""
        return f"{self.name} [{self.driver_name}, {self.driver_info}]"

    def line(self) -> str:
        return f"{self.index}: {self.name} ({self.kind}) driver {self.driver_name} {self.driver_info}, Vulkan {self.api_version}"


def describe(physical_device, index: int) -> DeviceInfo:
    """Name, type, driver and API version of one physical device (needs a Vulkan 1.2 instance)."""
    driver = vk.VkPhysicalDeviceDriverProperties()
    properties2 = vk.VkPhysicalDeviceProperties2(pNext=driver)
    vk.vkGetPhysicalDeviceProperties2(physical_device, properties2)
    props = properties2.properties
    return DeviceInfo(
        index=index,
        name=_text(props.deviceName),
        kind=DEVICE_TYPES.get(props.deviceType, "other"),
        driver_name=_text(driver.driverName),
        driver_info=_text(driver.driverInfo),
        api_version=_version(props.apiVersion),
        api_packed=int(props.apiVersion),
    )


def default_device(devices: list[DeviceInfo]) -> int:
    """The CPU device (lavapipe) with the newest driver, else the first device."""
    cpu = [d for d in devices if d.kind == "cpu"]
    if not cpu:
        return devices[0].index
    return max(cpu, key=lambda d: (d.mesa_version or (0,), d.api_packed, -d.index)).index
