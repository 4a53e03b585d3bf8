"""From a style to a frame plan: which compute passes run, hence which G-buffer
channels are rasterized. Only what the style calls for is allocated and drawn."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from vkhatch.gbuffer import ordered_channels
from vkhatch.passes.hatching import HatchingPass
from vkhatch.passes.lookup import LookupHatchingPass
from vkhatch.style import HatchingStyle


@dataclass(frozen=True)
class Plan:
    passes: tuple[type, ...]
    channels: tuple[str, ...]  # union of what the passes read, plus extra_channels
    extra_channels: tuple[str, ...] = ()


def plan_frame(style: HatchingStyle, extra_channels: Iterable[str] = ()) -> Plan:
    """The passes a style needs, in order. `extra_channels` adds channels nobody reads
    (e.g. to capture a full G-buffer for snapshot tests)."""
    passes: tuple[type, ...] = (LookupHatchingPass,) if style.scheme == "lookup" else (HatchingPass,)
    extra = ordered_channels(extra_channels)
    wanted = {name for p in passes for name in p.reads} | set(extra)
    if style.needs_base_color:
        wanted.add("base_color")
    channels = ordered_channels(wanted)
    return Plan(passes=passes, channels=channels, extra_channels=extra)
