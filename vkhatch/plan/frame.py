"""From a style to a frame plan: which passes run, hence which G-buffer channels are
rasterized. Only what the style (and any extra effect asked for) calls for is allocated,
drawn and dispatched."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass

import vkhatch.passes  # noqa: F401 - registers every built-in pass
from vkhatch.errors import InputError
from vkhatch.gpu.memory import FORMATS
from vkhatch.graph.classify import ClassifyPass
from vkhatch.graph.gbuffer import CHANNELS, DEPTH, ordered_channels
from vkhatch.graph.pass_interface import TILES_DISPATCHED, FrameRequest
from vkhatch.graph.registry import frame_passes, pass_class
from vkhatch.graph.tiles import TILE_LISTS, tile_list_bytes
from vkhatch.model.effects import WORKGROUP
from vkhatch.model.style import HatchingStyle
from vkhatch.plan.settings import parse_size

# Lighting in a pass of its own (one "light" image any effect reads) or fused into the
# hatching pass: tools/bench.py measures both; fused is the default where no other pass
# reads the light image, since on lavapipe the extra pass and image cost more than they save.
FUSE_LIGHTING_DEFAULT = True


@dataclass(frozen=True)
class Plan:
    passes: tuple[str, ...]  # registered pass names, in stage order
    channels: tuple[str, ...]  # union of the G-buffer channels they read, plus extra_channels
    extra_channels: tuple[str, ...] = ()
    effects: tuple[str, ...] = ()  # extra registered passes asked for
    fuse_lighting: bool = FUSE_LIGHTING_DEFAULT
    supersample: int = 1  # the passes run at this many times the size per side, then "resolve"

    @property
    def request(self) -> FrameRequest:
        """What the frame was asked for besides the style, as each pass reads it."""
        return FrameRequest(fuse_lighting=self.fuse_lighting, supersample=self.supersample, effects=self.effects)

    def options(self, name: str) -> dict:
        """Constructor options of one planned pass."""
        return pass_class(name).plan_options(self.request)


def check_effects(names: Iterable[str], what: str) -> tuple[str, ...]:
    """Pass names asked for by name, each a registered pass a frame can plan."""
    names = tuple(names)
    planned = {cls.name for cls in frame_passes()}
    for name in names:
        if name not in planned:
            raise InputError(
                f"{what}: no pass named {name!r}; the passes a frame can run are {', '.join(sorted(planned))}"
            )
    return names


def plan_frame(
    style: HatchingStyle,
    extra_channels: Iterable[str] = (),
    effects: Iterable[str] = (),
    fuse_lighting: bool | None = None,
    supersample: int = 1,
) -> Plan:
    """The passes a style needs: every registered pass that says a frame of this style wants
    it (`ComputePass.wanted`), in stage order. `effects` adds registered passes by name (e.g.
    a post effect); `extra_channels` adds channels nobody reads (e.g. to capture a full
    G-buffer for snapshot tests); `fuse_lighting` overrides the default lighting arrangement;
    `supersample` > 1 plans the resolve pass, which box-filters the picture down."""
    effects = check_effects(effects, "effects")
    check_effects(style.effects, "style effects")
    fuse = FUSE_LIGHTING_DEFAULT if fuse_lighting is None else bool(fuse_lighting)
    request = FrameRequest(fuse_lighting=fuse, supersample=supersample, effects=effects)
    asked = (*effects, *style.effects)
    planned = [cls for cls in frame_passes() if cls.wanted(style, request)]
    planned.sort(key=lambda cls: (cls.stage, asked.index(cls.name) if cls.name in asked else 0))
    passes = tuple(cls.name for cls in planned)
    extra = ordered_channels(extra_channels)
    plan = Plan(passes=passes, channels=(), extra_channels=extra, effects=effects, fuse_lighting=fuse,
                supersample=supersample)  # fmt: skip
    wanted = set(extra) | set(ClassifyPass.reads_for(style))
    for name in passes:
        wanted |= {c for c in pass_class(name).reads_for(style, **plan.options(name)) if c in CHANNELS}
    return dataclasses.replace(plan, channels=ordered_channels(wanted))


@dataclass(frozen=True)
class PlanRow:
    kind: str  # "pass", "channel", "image", "left out"
    name: str
    detail: str
    bytes: int = 0


DEPTH_BUFFER_BYTES = 4  # per pixel: the raster pass's depth attachment (D32_SFLOAT)


def gbuffer_pixel_bytes(channels: Iterable[str]) -> int:
    """Bytes per pixel of a G-buffer with these channels, the raster's depth buffer included
    (the depth channel is that buffer: counted once)."""
    channels = tuple(channels)
    own_depth = 0 if DEPTH in channels else DEPTH_BUFFER_BYTES
    return own_depth + sum(FORMATS[CHANNELS[name].format].texel_bytes for name in channels)


def channel_rows(channels: Iterable[str], pixels: int) -> list[PlanRow]:
    """A row per G-buffer channel with its format and its bytes, and the depth buffer's."""
    channels = tuple(channels)
    rows = []
    for name in channels:
        fmt = CHANNELS[name].format
        rows.append(PlanRow("channel", name, f"G-buffer {fmt}", pixels * FORMATS[fmt].texel_bytes))
    per_pixel = gbuffer_pixel_bytes(channels)
    if DEPTH in channels:
        rows.append(PlanRow("image", "depth buffer", f"the depth channel; G-buffer: {per_pixel} bytes per pixel", 0))
    else:
        detail = f"d32f, the raster pass's depth test; G-buffer with it: {per_pixel} bytes per pixel"
        rows.append(PlanRow("image", "depth buffer", detail, pixels * DEPTH_BUFFER_BYTES))
    return rows


def explain(plan: Plan, style: HatchingStyle, size: tuple[int, int]) -> list[PlanRow]:
    """What a frame of `plan` runs and allocates at `size`, and what it leaves out and why,
    without making any Vulkan object (the planner's answer to "only what is called for")."""
    if not isinstance(plan, Plan):
        raise InputError(
            f"plan must be a vkhatch.plan.frame.Plan (from plan_frame), got {type(plan).__name__} {plan!r}"
        )
    if not isinstance(style, HatchingStyle):
        raise InputError(f"style must be a vkhatch.HatchingStyle, got {type(style).__name__} {style!r}")
    width, height = parse_size(size)
    pixels = width * height
    rows = []
    for name in plan.passes:
        cls = pass_class(name)
        options = plan.options(name)
        variant = ", ".join(cls.variant_label(style, options))
        where = "a clear of the picture" if cls.kind == "clear" else f"over {TILES_DISPATCHED[cls.tiles]}"
        reads = ", ".join(cls.reads_for(style, **options)) or "nothing"
        rows.append(PlanRow("pass", name, f"{where}; reads {reads}" + (f"; {variant}" if variant else "")))
    rows += channel_rows(plan.channels, pixels)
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
    rows.append(PlanRow("image", "tile lists", f"{TILE_LISTS}, {tiles} tiles each", tile_list_bytes(width, height)))
    rows.append(PlanRow("image", "readback", "rgba8, host-visible", pixels * 4))
    if "base_color" not in plan.channels:
        why = "no style draws on the base colour (surface = paper)"
        if style.brush is not None:
            why = "brush colours from the mesh's texture (colors = 'texture') and surface = paper"
        rows.append(PlanRow("left out", "base_color", why))
    if "object_position" not in plan.channels:
        rows.append(PlanRow("left out", "object_position, object_rate", f"the style's uv is {style.uv!r}"))
    for cls in frame_passes():
        reason = None if cls.name in plan.passes else cls.left_out(style, plan.request)
        if reason is not None:
            rows.append(PlanRow("left out", cls.left_out_label or cls.name, reason))
    rows.append(PlanRow("left out", "shadow maps", "no light casts shadows (shadows = true, --shadows)"))
    if style.hatching.filter != "hardware" and style.hatching.scheme == "threshold" and style.draws_hatching:
        rows.append(PlanRow("left out", "sampler filtering", "filter = exact: texels from a buffer, filtered by hand"))
    return rows
