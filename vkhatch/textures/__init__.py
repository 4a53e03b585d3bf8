"""Stroke textures: prioritized, tiling hatching strokes with generated mip levels; stroke-lookup and single-stroke
textures for run-time stroke styles."""

from vkhatch.textures.single_strokes import SINGLE_STROKE_KINDS, SINGLE_STROKE_SHAPE, load_stroke_image, single_stroke
from vkhatch.textures.stroke_lookup import StrokeLookupTexture, make_stroke_lookup_texture
from vkhatch.textures.stroke_texture import StrokeTexture, make_stroke_texture

__all__ = [
    "SINGLE_STROKE_KINDS",
    "SINGLE_STROKE_SHAPE",
    "StrokeLookupTexture",
    "StrokeTexture",
    "load_stroke_image",
    "make_stroke_lookup_texture",
    "make_stroke_texture",
    "single_stroke",
]
