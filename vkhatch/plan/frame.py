"""From a style to a frame plan: which passes run, hence which G-buffer channels are
rasterized. Only what the style (and any extra effect asked for) calls for is allocated,
drawn and dispatched."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass

from vkhatch.gpu.memory import FORMATS
from vkhatch.graph.gbuffer import CHANNELS, channel_format, ordered_channels
from vkhatch.graph.registry import pass_class
from vkhatch.model.effects import WORKGROUP
from vkhatch.model.style import HatchingStyle

SCHEME_PASSES = {"threshold": "hatching", "lookup": "lookup_hatching"}
# Lighting in a pass of its own (one "light" image any effect reads) or fused into the
# hatching pass: tools/bench.py measures both; fused is the default where no other pass
# reads the light image, since on lavapipe the extra pass and image cost more than they save.
FUSE_LIGHTING_DEFAULT = True


@dataclass(frozen=True)
class Plan:
    passes: tuple[str, ...]  # registered pass names, in the order the planner lists them
    channels: tuple[str, ...]  # union of the G-buffer channels they read, plus extra_channels
    extra_channels: tuple[str, ...] = ()
    effects: tuple[str, ...] = ()  # extra registered passes asked for
    fuse_lighting: bool = FUSE_LIGHTING_DEFAULT
    supersample: int = 1  # the passes run at this many times the size per side, then "resolve"

    def options(self, name: str) -> dict:
        """Constructor options of one planned pass."""
        if name == "resolve":
            return {"factor": self.supersample}
        return {"fused_lighting": self.fuse_lighting} if name in SCHEME_PASSES.values() else {}


def plan_frame(
    style: HatchingStyle,
    extra_channels: Iterable[str] = (),
    effects: Iterable[str] = (),
    fuse_lighting: bool | None = None,
    supersample: int = 1,
) -> Plan:
    """The passes a style needs. `effects` adds registered passes by name (e.g. a post
    effect); `extra_channels` adds channels nobody reads (e.g. to capture a full G-buffer
    for snapshot tests); `fuse_lighting` overrides the default lighting arrangement;
    `supersample` > 1 adds the resolve pass, which box-filters the picture down."""
    effects = tuple(effects)
    for name in effects:
        pass_class(name)  # unknown names fail here
    fuse = FUSE_LIGHTING_DEFAULT if fuse_lighting is None else bool(fuse_lighting)
    hatching = (SCHEME_PASSES[style.scheme],) if style.draws_hatching else ()
    brush = ("brush",) if style.brush is not None else ()
    outline = ("outline",) if style.outline else ()
    lighting = () if fuse or not hatching else ("lighting",)
    resolve = ("resolve",) if supersample > 1 else ()
    passes = ("paper", *lighting, *hatching, *brush, *outline, *effects, *resolve)
    extra = ordered_channels(extra_channels)
    plan = Plan(passes=passes, channels=(), extra_channels=extra, effects=effects, fuse_lighting=fuse,
                supersample=supersample)  # fmt: skip
    wanted = set(extra) | set(pass_class("classify").reads_for(style))
    for name in passes:
        wanted |= {c for c in pass_class(name).reads_for(style, **plan.options(name)) if c in CHANNELS}
    return dataclasses.replace(plan, channels=ordered_channels(wanted))


@dataclass(frozen=True)
class PlanRow:
    kind: str  # "pass", "channel", "image", "left out"
    name: str
    detail: str
    bytes: int = 0


def channel_rows(channels: Iterable[str], pixels: int, precision: str = "float16") -> list[PlanRow]:
    """A row per G-buffer channel with its format at `precision` and its bytes."""
    rows = []
    for name in channels:
        fmt = channel_format(name, precision)
        rows.append(PlanRow("channel", name, f"G-buffer {fmt}", pixels * FORMATS[fmt].texel_bytes))
    return rows


def explain(plan: Plan, style: HatchingStyle, size: tuple[int, int], precision: str = "float16") -> list[PlanRow]:
    """What a frame of `plan` runs and allocates at `size` (with the G-buffer at `precision`),
    and what it leaves out and why, without making any Vulkan object (the planner's answer
    to "only what is called for")."""
    width, height = size
    pixels = width * height
    rows = []
    for name in plan.passes:
        cls = pass_class(name)
        options = plan.options(name)
        variant = ", ".join(f"{k}={v}" for k, v in options.items())
        if name == "hatching":
            variant = ", ".join(filter(None, [variant, f"filter={style.filter}"]))
        where = "a clear of the picture" if cls.kind == "clear" else f"over the {cls.tiles} tiles"
        reads = ", ".join(cls.reads_for(style, **options)) or "nothing"
        rows.append(PlanRow("pass", name, f"{where}; reads {reads}" + (f"; {variant}" if variant else "")))
    rows += channel_rows(plan.channels, pixels, precision)
    written: dict[str, str] = {}
    for name in plan.passes:
        cls = pass_class(name)
        for slot in cls.images:
            if slot.access in ("write", "read_write") and slot.name not in CHANNELS:
                written.setdefault(slot.name, slot.format)
    read = {r for name in plan.passes for r in pass_class(name).reads_for(style, **plan.options(name))}
    read |= {w.name for name in plan.passes if pass_class(name).result for w in pass_class(name).images
             if w.access != "read"}  # fmt: skip
    for name, fmt in written.items():
        if name == "color" or name in read:
            rows.append(PlanRow("image", name, f"{fmt}, written by the frame", pixels * FORMATS[fmt].texel_bytes))
    tiles = -(-width // WORKGROUP) * -(-height // WORKGROUP)
    rows.append(PlanRow("image", "tile lists", f"covered and background, {tiles} tiles each", 2 * (16 + 4 * tiles)))
    rows.append(PlanRow("image", "readback", "rgba8, host-visible", pixels * 4))
    if "base_color" not in plan.channels:
        why = "no style draws on the base colour (surface = paper)"
        if style.brush is not None:
            why = "brush colours from the mesh's texture (colors = 'texture') and surface = paper"
        rows.append(PlanRow("left out", "base_color", why))
    if "object_position" not in plan.channels:
        rows.append(PlanRow("left out", "object_position, object_rate", f"the style's uv is {style.uv!r}"))
    if "outline" not in plan.passes:
        rows.append(PlanRow("left out", "outline", "the style has outline = false"))
    if "brush" not in plan.passes:
        rows.append(PlanRow("left out", "brush", "the style has no brush"))
    if "lighting" not in plan.passes:
        why = "fused into the hatching pass: no other pass reads light"
        if not style.draws_hatching:
            why = "no hatching pass: the brush pass lights what it reads itself"
        rows.append(PlanRow("left out", "lighting pass", why))
    other = set(SCHEME_PASSES.values()) - set(plan.passes)
    for name in sorted(other):
        why = f"the style's scheme is {style.scheme!r}"
        if not style.draws_hatching:
            why = "the brush paints without hatching (brush hatching = false)"
        rows.append(PlanRow("left out", name, why))
    if style.filter != "hardware" and style.scheme == "threshold" and style.draws_hatching:
        rows.append(PlanRow("left out", "sampler filtering", "filter = exact: texels from a buffer, filtered by hand"))
    return rows
