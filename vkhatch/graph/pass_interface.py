"""The one pass interface every compute pass plugs in through.

A pass declares, as class attributes:

- `images`: every storage image its shader binds, by name, with format and access. Names
  are G-buffer channels ("normal", "uv", ...), images other passes write ("light"), or
  the picture ("color"). `reads()` / `writes()` say which of them the current variant
  really uses; the graph binds a 1x1 placeholder to the others (never touched).
- `textures`: sampled images, by name and sampler type: ones the pass owns (its stroke
  textures, from `texture_resources()`), or, with `owner=SCENE`, ones the scene has and
  the renderer provides to the graph by name (`FrameGraph.set_scene_texture`; e.g.
  "mesh_texture", the mesh's own texture the raster pass samples). A scene texture that is
  replaced (a new mesh with a texture of another size) is rebound by the graph.
- `buffers`: storage buffers (the tile list the pass runs over, by default).
- `Params`: a dataclass of `uniform(...)` fields (vkhatch/gpu/std140.py), packed to std140.
- `constants`: specialization constants (its shader variants), by name.
- `tiles`: which tiles it is dispatched over: "covered" (tiles with mesh pixels),
  "background" (tiles without), or "all" (a full-screen grid).
- `twin`: the float64 twin in vkhatch/reference/, as "module:function".
- `kind`: "compute", or "clear" for a pass that only clears the image it writes to
  `clear_color()` (the paper).

From these, tools/build_shaders.py writes glsl/generated/<shader>.glsl: the bindings, the
uniform block with named members, the constants and `pass_pixel()`. Binding numbers are
given there and nowhere else: 0 = tile list, 1 = params, then images, textures, buffers
in declaration order. A new pass is its own files (shader, pass module, twin, tests) plus
`@register_pass`; the graph (vkhatch/graph/frame_graph.py) does the rest.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar, Literal, get_args

from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Image, Sampler
from vkhatch.gpu.std140 import layout_of
from vkhatch.graph.gbuffer import CHANNELS

TILES_BINDING, PARAMS_BINDING, FIRST_RESOURCE_BINDING = 0, 1, 2
OUTPUT = "color"  # the image the frame reads back
# Which tiles a pass is dispatched over; "near_edge": the covered tiles within the pass's
# near_edge radius of a tile that may hold an edge (vkhatch/graph/edges.py); a scene group's
# pass runs over its group's tiles whatever its kind.
TileKind = Literal["covered", "background", "all", "near_edge"]
TILE_KINDS: tuple[str, ...] = get_args(TileKind)
TILES_DISPATCHED = {  # what `vkhatch plan` says a pass runs over
    "covered": "the covered tiles",
    "background": "the background tiles",
    "all": "every tile",
    "near_edge": "the covered tiles near an edge",
}


@dataclass(frozen=True)
class ImageSlot:
    name: str
    format: str  # key of vkhatch.gpu.memory.FORMATS
    access: str = "read"  # "read", "write" or "read_write"

    @property
    def glsl_name(self) -> str:
        return f"{self.name}_image"


def channel(name: str) -> ImageSlot:
    """A G-buffer channel read by a pass."""
    return ImageSlot(name, CHANNELS[name].format, "read")


# Who provides a texture: the pass itself, the scene (through the renderer), or the G-buffer
# (a channel read sampled: the depth, which is the raster's depth attachment).
PASS, SCENE, GBUFFER = "pass", "scene", "gbuffer"
MESH_TEXTURE = "mesh_texture"  # the scene texture of the mesh's own base-colour texture (1x1 white without one)


@dataclass(frozen=True)
class TextureSlot:
    name: str  # the GLSL identifier, e.g. "stroke_texture"
    sampler: str = "sampler2D"  # "sampler2D", "usampler2D", "sampler2DArray"
    owner: str = PASS  # PASS: from texture_resources(); SCENE: from the graph's scene textures; GBUFFER: a channel
    channel: str = ""  # owner GBUFFER: the G-buffer channel bound


# The depth channel, sampled (D32 has no storage-image support on lavapipe): passes read the
# linear depth through include/depth.glsl, with the params' depth_terms.
DEPTH_TEXTURE = TextureSlot("depth_texture", "sampler2D", owner=GBUFFER, channel="depth")


@dataclass(frozen=True)
class BufferSlot:
    name: str
    members: str  # GLSL members of the std430 block, e.g. "uvec4 tile_count; uint tile_list[];"
    access: str = "read"  # "read" or "read_write"


@dataclass(frozen=True)
class Constant:
    name: str
    glsl: str  # "bool", "int" or "float"
    default: bool | int | float = False


TILE_LIST = BufferSlot("tiles", "uvec4 tile_count; uint tile_list[];")
TILED_CONSTANT_ID = 0  # constant_id of TILED; a pass's own constants follow

# Scenes: a pass instance may draw one group of objects (those sharing a style and material
# terms). Grouped passes declare these slots and the GROUP constant (-1: every pixel; g >= 0:
# only pixels whose object is in group g, looked up in object_groups by the object_id channel).
OBJECT_ID = "object_id"
GROUP_SLOTS = (ImageSlot(OBJECT_ID, "r32f", "read"),)
OBJECT_GROUPS = BufferSlot("object_groups", "uint group_of[];", "read")
GROUP = Constant("GROUP", "int", -1)
# Passes that light the surface (include/lighting.glsl): false leaves the specular code out
# (no material of the pass's objects has specular; the highlight is 0 either way).
SPECULAR = Constant("SPECULAR", "bool", True)
# Passes that light the surface: true where a light casts shadows (include/shadows.glsl reads
# the shadow map, the scene texture SHADOW_MAP); false leaves that code out.
SHADOWS = Constant("SHADOWS", "bool", False)
SHADOW_RADIUS = Constant("SHADOW_RADIUS", "int", 1)  # the percentage-closer filter's: (2r+1)^2 taps
SHADOW_MAP = "shadow_map"
SHADOW_SLOT = TextureSlot(SHADOW_MAP, "sampler2DArray", owner=SCENE)
MAX_GROUPS = 32  # bits of the classification's per-tile group mask
GROUP_LIST_ALIGN = 64  # words (256 bytes, the largest minStorageBufferOffsetAlignment Vulkan allows)


def group_list_words(tile_count: int) -> int:
    """Words of one group's tile list (header + tiles), rounded up to GROUP_LIST_ALIGN."""
    return -(-(4 + tile_count) // GROUP_LIST_ALIGN) * GROUP_LIST_ALIGN


# When a planned pass runs: once before every group's passes, per group, once after them.
FIRST, PER_GROUP, LAST = "first", "group", "last"
EFFECTS_STAGE = 50  # a pass asked for by name (the style's `effects`, a renderer's effects=)


@dataclass(frozen=True)
class FrameRequest:
    """What a frame is asked for besides its styles: what the planner tells each pass."""

    fuse_lighting: bool = True  # lighting fused into the hatching pass, or a pass of its own
    supersample: int = 1  # the passes run at this many times the size per side
    effects: tuple[str, ...] = ()  # passes asked for by name, for every style


@dataclass(frozen=True)
class FrameInputs:
    """What a pass's parameters are made from, frame by frame."""

    style: object  # HatchingStyle
    lighting: object  # vkhatch.model.light.Lighting
    width: int
    height: int
    mesh_textured: bool = False  # the mesh has a texture of its own (the "mesh_texture" scene texture)
    supersample: int = 1  # width and height are this many times the output size per side


class ComputePass:
    name: ClassVar[str]
    shader: ClassVar[str]  # stem: glsl/<shader>.comp, spirv/<shader>.comp.spv, glsl/generated/<shader>.glsl
    images: ClassVar[tuple[ImageSlot, ...]] = ()
    textures: ClassVar[tuple[TextureSlot, ...]] = ()
    buffers: ClassVar[tuple[BufferSlot, ...]] = (TILE_LIST,)
    constants: ClassVar[tuple[Constant, ...]] = ()
    Params: ClassVar[type | None] = None
    tiles: ClassVar[TileKind] = "covered"
    twin: ClassVar[str] = ""
    kind: ClassVar[str] = "compute"  # or "clear": no shader, the graph clears the image it writes
    order: ClassVar[int] = 0  # ties between passes that modify the same image in place
    result: ClassVar[bool] = False  # what it writes is read back (kept though no pass reads it)

    # -- how the planner plans it (vkhatch/plan/frame.py names no pass) --
    stage: ClassVar[int | None] = EFFECTS_STAGE  # where a planned pass runs, lowest first; None: never planned
    runs: ClassVar[str] = PER_GROUP  # FIRST / LAST: once per frame, before / after every group's passes
    style_key: ClassVar[str | None] = None  # the style key that turns it on (for plan explanations)
    left_out_label: ClassVar[str | None] = None  # its name in a plan's "left out" rows, if not `name`
    draws_strokes: ClassVar[bool] = False  # the pass drawing a style's strokes (Renderer.stroke_pass)
    borders_from_object_ids: ClassVar[bool] = False  # reads the object ids, where rasterized, for borders
    # GLSL constants (name -> (type, value, comment)) this pass's shader shares with Python,
    # written into glsl/generated/constants.glsl with every other pass's.
    shared_constants: ClassVar[Mapping[str, tuple[str, object, str]]] = {}

    specular: bool = True  # the SPECULAR variant, for passes that declare it (see `configure`)
    shadows: bool = False  # the SHADOWS variant, for passes that declare it (set by the renderer)
    shadow_radius: int = 1  # the SHADOW_RADIUS variant (the quality preset's kernel)

    def __init_subclass__(cls, **kwargs) -> None:
        """A pass that declares an unknown tile kind or way of running is refused when it is defined."""
        super().__init_subclass__(**kwargs)
        if cls.tiles not in TILE_KINDS:
            raise ValueError(f"pass {cls.__name__}: tiles must be one of {', '.join(TILE_KINDS)}, got {cls.tiles!r}")
        if cls.runs not in (FIRST, PER_GROUP, LAST):
            raise ValueError(f"pass {cls.__name__}: runs must be FIRST, PER_GROUP or LAST, got {cls.runs!r}")

    def __init__(self, ctx: GpuContext, style, group: int | None = None) -> None:
        self.ctx = ctx
        self.style = style
        self.group = group  # the scene group this instance draws (None: every covered pixel)

    # -- what the planner asks (before any instance exists) ------------------------------------

    @classmethod
    def wanted(cls, style, request: FrameRequest) -> bool:
        """Whether a frame of `style` runs the pass; by default when asked for by name."""
        return cls.name in request.effects or cls.name in style.effects

    @classmethod
    def plan_options(cls, request: FrameRequest) -> dict:
        """The constructor options (beyond ctx, style and group) a planned pass is made with."""
        return {}

    @classmethod
    def left_out(cls, style, request: FrameRequest) -> str | None:
        """Why a frame of `style` runs no such pass, for the plan's explanation (None: no row)."""
        return None

    @classmethod
    def check_style(cls, style) -> None:
        """Refuse, in one line, a style the pass cannot draw (a stroke image that cannot be
        read, a bad brush), before the renderer changes anything."""

    @classmethod
    def variant_label(cls, style, options: Mapping) -> list[str]:
        """What the plan's explanation says of the variant: its options, `key=value`."""
        return [f"{k}={v}" for k, v in options.items()]

    @classmethod
    def once_summary(cls, request: FrameRequest) -> str:
        """A scene plan's row for a FIRST or LAST pass."""
        return "once"

    def configure(self, specular: bool, object_ids: bool) -> None:
        """What the pass takes from the objects it draws: whether any material has specular
        (the SPECULAR variant) and whether the object ids are rasterized."""
        self.specular = specular

    @classmethod
    def grouped(cls) -> bool:
        """Whether the pass can be restricted to one group of a scene's objects."""
        return GROUP in cls.constants

    @property
    def label(self) -> str:
        """The pass's name in timings and dispatch counts: `name`, or `name:g` for group g."""
        return self.name if self.group is None else f"{self.name}:{self.group}"

    # -- what the graph asks -----------------------------------------------------------------

    @classmethod
    def reads_for(cls, style, **options) -> tuple[str, ...]:
        """What the pass reads for a style and its options (the planner asks before it exists;
        the object ids only a grouped instance reads are not among them)."""
        images = tuple(s.name for s in cls.images if s.access in ("read", "read_write") and s.name != OBJECT_ID)
        return (*images, *(s.channel for s in cls.textures if s.owner == GBUFFER))

    def reads(self) -> tuple[str, ...]:
        own = self.reads_for(self.style, **self.options())
        return (*own, OBJECT_ID) if self.group is not None else own

    def options(self) -> dict:
        """The constructor options that shape the pass (beyond ctx and style)."""
        return {}

    def writes(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.images if s.access in ("write", "read_write"))

    def grid(self, width: int, height: int) -> tuple[int, int]:
        """The pixels a tiles="all" pass is dispatched over, for a render of width x height."""
        return width, height

    def variant(self) -> dict[str, bool | int | float]:
        """Specialization constants by name (defaults for any left out)."""
        return {}

    def near_edge(self, frame: FrameInputs) -> tuple[int, float]:
        """A tiles="near_edge" pass: (radius, cosine) for a frame: how many edge cells
        (vkhatch/graph/edges.py) around one that may hold an edge it must run over (it walks
        at most that far), and the cosine below which two neighbouring normals make an edge for it."""
        raise NotImplementedError(f"pass {self.name} runs over the near-edge tiles but says not how near")

    def params(self, frame: FrameInputs):
        """The Params instance for a frame (None if the pass has no Params)."""
        return None

    def texture_resources(self) -> Mapping[str, tuple[Image, Sampler]]:
        """The textures the pass owns (slots with owner PASS), by name."""
        return {}

    def buffer_resources(self) -> Mapping[str, object]:
        """Storage buffers the pass owns, by the names of its `buffers` slots."""
        return {}

    def set_style(self, style) -> None:
        """Apply a style (a pass that owns textures replaces those the style changes). What
        the recorded frame must be rebuilt for is the graph's to find (FrameGraph.update):
        the variant, the reads and writes, the bound textures and buffers, the clear colour."""
        self.style = style

    def clear_color(self) -> tuple[float, float, float, float]:
        """The colour a "clear" pass clears its image to (recorded into the command buffer)."""
        raise NotImplementedError

    def close(self) -> None:
        """Release what the pass made (textures, samplers)."""

    # -- the generated interface ---------------------------------------------------------------

    @classmethod
    def bindings(cls) -> dict[str, int]:
        """Binding number of every resource by name (tiles, params, images, textures, buffers)."""
        numbers = {TILE_LIST.name: TILES_BINDING} if TILE_LIST in cls.buffers else {}
        if cls.Params is not None:
            numbers["params"] = PARAMS_BINDING
        next_binding = FIRST_RESOURCE_BINDING
        for slot in (*cls.images, *cls.textures, *(b for b in cls.buffers if b is not TILE_LIST)):
            numbers[slot.name] = next_binding
            next_binding += 1
        return numbers

    @classmethod
    def constant_ids(cls) -> dict[str, int]:
        return {c.name: TILED_CONSTANT_ID + 1 + i for i, c in enumerate(cls.constants)}

    @classmethod
    def params_size(cls) -> int:
        return layout_of(cls.Params).size if cls.Params is not None else 0
