"""Stroke-lookup pass (glsl/lookup_hatch.comp); twin: vkhatch/reference/lookup.py.

The look of the strokes is data: the single-stroke images live in a fixed buffer of
MAX_STROKE_KINDS strokes, so changing the strokes uploads new texels into a buffer that
already exists — no pipeline, buffer or descriptor changes, no re-recording.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from vkhatch.checks import path_exists
from vkhatch.errors import InputError
from vkhatch.gpu.commands import upload_storage_buffer
from vkhatch.gpu.memory import Buffer
from vkhatch.graph.pass_interface import (
    DEPTH_TEXTURE,
    GROUP,
    OBJECT_GROUPS,
    SHADOW_RADIUS,
    SHADOW_SLOT,
    SHADOWS,
    SPECULAR,
    TILE_LIST,
    BufferSlot,
)
from vkhatch.graph.registry import register_pass
from vkhatch.model.style import MAX_STROKE_KINDS, HatchingStyle
from vkhatch.model.tone import lookup_band
from vkhatch.passes.stroke import FUSED_LIGHTING, UV_MODE, StrokePass, level_texels
from vkhatch.textures import (
    SINGLE_STROKE_KINDS,
    SINGLE_STROKE_SHAPE,
    StrokeLookupTexture,
    load_stroke_image,
    make_stroke_lookup_texture,
    single_stroke,
)
from vkhatch.textures.stroke_lookup import STENCIL_MIN

SINGLE_STROKE_PAD = 2  # white texels around each single stroke: the shader clamps its cell to [-2, width]


def lookup_texture_params(style: HatchingStyle) -> dict:
    """The lookup texture's arguments: its band is the one in which the style's single
    strokes are drawn stroke_width wide (vkhatch.model.tone.lookup_band)."""
    band = float(lookup_band(style))
    return {**style.texture_params(), "stroke_width": band, "kinds": len(style.hatching.strokes)}


def lookup_texture_for(style: HatchingStyle) -> StrokeLookupTexture:
    return make_stroke_lookup_texture(**lookup_texture_params(style))


@lru_cache(maxsize=32)
def _stroke_image(entry: str, mtime: float) -> np.ndarray:
    return single_stroke(entry) if entry in SINGLE_STROKE_KINDS else load_stroke_image(entry)


def _mtime(entry: str) -> float:
    path = Path(entry)
    return path.stat().st_mtime if entry not in SINGLE_STROKE_KINDS and path_exists(path, "stroke image") else 0.0


def strokes_key(style: HatchingStyle) -> tuple:
    return tuple((entry, _mtime(entry)) for entry in style.hatching.strokes)


def single_strokes_for(style: HatchingStyle) -> np.ndarray:
    """The style's single strokes as (kinds, H, W, 3) uint8: built-in kinds or PNG paths."""
    images = []
    for entry in style.hatching.strokes:
        if entry not in SINGLE_STROKE_KINDS and not path_exists(entry, "stroke image"):
            raise InputError(
                f"unknown stroke {entry!r}: built-in strokes are {', '.join(SINGLE_STROKE_KINDS)}, or give a PNG file"
            )
        images.append(_stroke_image(entry, _mtime(entry)))
    return np.stack(images)


@register_pass
class LookupHatchingPass(StrokePass):
    name = "lookup_hatching"
    shader = "lookup_hatch"
    # The textures as storage buffers, laid out as the threshold pass's stroke texels
    # (level_texels; glsl/lookup_hatch.comp says how each is packed).
    buffers = (
        TILE_LIST,
        BufferSlot("lookup_masks", "vec2 texels[];", "read"),
        BufferSlot("lookup_coords", "vec2 texels[];", "read"),
        BufferSlot("index_texels", "uint words[];", "read"),
        BufferSlot("single_texels", "uint texels[];", "read"),
        OBJECT_GROUPS,
    )
    textures = (DEPTH_TEXTURE, SHADOW_SLOT)
    constants = (FUSED_LIGHTING, GROUP, SPECULAR, UV_MODE, SHADOWS, SHADOW_RADIUS)
    twin = "vkhatch.reference.lookup:lookup_hatch"
    scheme = "lookup"
    shared_constants = {
        **StrokePass.shared_constants,
        "STENCIL_MIN": ("float", STENCIL_MIN, "the seed's a > 0.99: only texels whose neighbours are all stroke"),
        "SINGLE_STROKE_WIDTH": ("int", SINGLE_STROKE_SHAPE[1], "texels of a single stroke along it"),
        "SINGLE_STROKE_HEIGHT": ("int", SINGLE_STROKE_SHAPE[0], "texels of a single stroke across it"),
        "SINGLE_STROKE_PAD": ("int", SINGLE_STROKE_PAD, "white texels around each single stroke in its buffer"),
    }

    masks_buffer: Buffer | None = None
    coords_buffer: Buffer | None = None
    index_buffer: Buffer | None = None
    singles_buffer: Buffer | None = None
    texture: StrokeLookupTexture | None = None
    singles: np.ndarray | None = None

    def __init__(self, ctx, style: HatchingStyle, group: int | None = None, fused_lighting: bool = False) -> None:
        super().__init__(ctx, style, group, fused_lighting)
        try:
            self._upload_singles(style)
            self._upload_lookup(lookup_texture_for(style))
        except BaseException:
            self.close()
            raise

    @classmethod
    def check_style(cls, style) -> None:
        single_strokes_for(style)  # a missing or unreadable stroke image fails here, before any change

    def buffer_resources(self) -> dict:
        return {
            "lookup_masks": self.masks_buffer,
            "lookup_coords": self.coords_buffer,
            "index_texels": self.index_buffer,
            "single_texels": self.singles_buffer,
        }

    def _upload_lookup(self, texture: StrokeLookupTexture) -> None:
        """Upload the lookup and index textures (into new buffers where their size changed)."""
        # The shader reads (b, a) everywhere and (r, g) only where a stroke is drawn: two buffers.
        texels = level_texels(texture.levels).reshape(-1, 4)
        self.masks_buffer = upload_storage_buffer(self.ctx, self.masks_buffer, texels[:, 2:])
        self.coords_buffer = upload_storage_buffer(self.ctx, self.coords_buffer, texels[:, :2])
        index = level_texels(texture.index_levels)
        words = np.zeros(-(-index.size // 4) * 4, np.uint8)  # four bytes to a word, the last one padded
        words[: index.size] = index
        self.index_buffer = upload_storage_buffer(self.ctx, self.index_buffer, words.view(np.uint32))
        self.texture = texture

    def _upload_singles(self, style: HatchingStyle) -> None:
        """Upload the single strokes into a buffer of MAX_STROKE_KINDS of them (made once),
        each inside a white border SINGLE_STROKE_PAD texels wide (the shader clamps into it)."""
        singles = single_strokes_for(style)
        self._singles_key = strokes_key(style)
        height, width = SINGLE_STROKE_SHAPE
        pad = SINGLE_STROKE_PAD
        layers = np.full((MAX_STROKE_KINDS, height + 2 * pad, width + 2 * pad, 4), 255, np.uint8)
        layers[: len(singles), pad : pad + height, pad : pad + width, :3] = singles
        self.singles_buffer = upload_storage_buffer(self.ctx, self.singles_buffer, layers.reshape(-1).view(np.uint32))
        self.singles = singles

    def set_style(self, style: HatchingStyle) -> None:
        old, self.style = self.style, style
        if lookup_texture_params(style) != lookup_texture_params(old):
            self._upload_lookup(lookup_texture_for(style))
        if strokes_key(style) != self._singles_key:  # other strokes, or a stroke image edited in place
            self._upload_singles(style)

    def close(self) -> None:
        for resource in (self.masks_buffer, self.coords_buffer, self.index_buffer, self.singles_buffer):
            if resource is not None:
                resource.close()
