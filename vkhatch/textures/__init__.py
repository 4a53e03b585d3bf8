"""Stroke textures: prioritized, tiling hatching strokes with generated mip levels."""

from vkhatch.textures.stroke_texture import StrokeTexture, make_stroke_texture

__all__ = ["StrokeTexture", "make_stroke_texture"]
