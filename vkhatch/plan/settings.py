"""What a frame is asked for, checked once: its size, its lights, and the quality preset's supersampling."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Union

import numpy as np

from vkhatch.checks import real
from vkhatch.errors import InputError
from vkhatch.model.light import Light
from vkhatch.model.mesh import MeshData
from vkhatch.model.quality import apply_quality, quality_preset
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.resolve import check_supersample

if TYPE_CHECKING:
    import trimesh

MeshSource = Union[str, Path, "trimesh.Trimesh", MeshData, None]  # noqa: UP007 - a forward reference
LightSpec = Light | Sequence[float] | Iterable[Light | Sequence[float]]


def parse_size(size: Sequence[int], max_size: int | None = None) -> tuple[int, int]:
    """(width, height) as positive ints no larger than the device allows."""
    try:
        width, height = (int(v) for v in size)
        if (width, height) != tuple(size):
            raise ValueError
    except (TypeError, ValueError):
        raise InputError(f"size must be two whole numbers (width, height), got {size!r}") from None
    if width <= 0 or height <= 0:
        raise InputError(f"image size must be positive, got {width}x{height}")
    if max_size is not None and max(width, height) > max_size:
        raise InputError(f"image size {width}x{height} exceeds the device limit of {max_size} pixels per side")
    return width, height


def as_lights(spec: LightSpec | None) -> tuple[Light, ...]:
    """A Light, a direction (x, y, z), or a list of either."""
    if spec is None:
        return (Light(),)
    if isinstance(spec, Light):
        return (spec,)
    if isinstance(spec, (str, bytes)) or not isinstance(spec, Iterable):
        raise InputError(f"light must be a Light, a direction (x, y, z) or a list of them, got {spec!r}")
    items = list(spec)
    if len(items) in (3, 4) and all(isinstance(v, (int, float, np.number)) for v in items):
        return (_light_from_numbers(items, "light"),)
    return tuple(item if isinstance(item, Light) else _light_from_numbers(item, f"light[{i}]")
                 for i, item in enumerate(items))  # fmt: skip


def _light_from_numbers(values: object, argument: str) -> Light:
    """(x, y, z) or (x, y, z, intensity); anything else is refused naming `argument` (e.g. light[2])."""
    usage = f"{argument}: a light is (x, y, z) or (x, y, z, intensity), or a vkhatch.Light"
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise InputError(f"{usage}, got {values!r}")
    numbers = list(values)
    if len(numbers) not in (3, 4):
        raise InputError(f"{usage}, got {values!r}")
    direction = tuple(real(f"{argument} direction", v) for v in numbers[:3])
    if len(numbers) == 4:
        return Light(direction=direction, intensity=real(f"{argument} intensity", numbers[3]))
    return Light(direction=direction)


def quality_supersample(quality: str | None) -> int:
    """The supersampling per side a quality preset asks for; none: 1."""
    return 1 if quality is None else quality_preset(quality).supersample


@dataclass(frozen=True)
class FrameSettings:
    """How a renderer draws, resolved once from a style and the quality asked for: the style
    with the preset's filter and antialiasing, and the supersampling (the renderer, `vkhatch
    plan` and the turntable and batch renderers all resolve it here)."""

    style: HatchingStyle
    supersample: int
    shadow_map: int = 2048  # shadow-map layers' texels per side (the preset's; vkhatch/model/shadows.py)
    shadow_kernel: int = 1  # the percentage-closer filter's radius


def frame_settings(style: HatchingStyle, quality: str | None = None, supersample: int | None = None) -> FrameSettings:
    """`quality` (a preset name; by default the style's own) sets the filter, antialiasing and
    supersampling; `supersample` overrides the preset's."""
    name = quality if quality is not None else style.quality
    factor = quality_supersample(name)
    preset = quality_preset(name if name is not None else "default")
    if quality is not None:  # a style's own quality already set its filter (and a style file may override it)
        style = apply_quality(style, quality)
    if supersample is not None:
        factor = check_supersample(supersample)
    return FrameSettings(style, factor, preset.shadow_map, preset.shadow_kernel)
