"""What a frame is asked for, checked once: its size, its lights, and the quality preset's supersampling."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import trimesh

from vkhatch.errors import InputError
from vkhatch.model.light import Light
from vkhatch.model.mesh import MeshData
from vkhatch.model.quality import apply_quality, quality_preset
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.resolve import check_supersample

MeshSource = str | Path | trimesh.Trimesh | MeshData | None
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
        return (_light_from_numbers(items),)
    return tuple(item if isinstance(item, Light) else _light_from_numbers(list(item)) for item in items)


def _light_from_numbers(values: list) -> Light:
    """(x, y, z) or (x, y, z, intensity)."""
    if len(values) not in (3, 4):
        raise InputError(f"a light is (x, y, z) or (x, y, z, intensity), got {values!r}")
    direction = tuple(float(v) for v in values[:3])
    return Light(direction=direction, intensity=float(values[3])) if len(values) == 4 else Light(direction=direction)


def styled_quality(style: HatchingStyle, quality: str | None, supersample: int | None) -> tuple[HatchingStyle, int]:
    """The style with the quality preset's filter and antialiasing (`quality`; a style's
    own `quality` was applied when it was made), and the supersampling factor
    (`supersample`, else the preset's, else 1)."""
    name = quality if quality is not None else style.quality
    factor = 1
    if name is not None:
        factor = quality_preset(name).supersample
    if quality is not None:  # a style's own quality already set its filter (and a style file may override it)
        style = apply_quality(style, quality)
    if supersample is not None:
        factor = check_supersample(supersample)
    return style, factor
