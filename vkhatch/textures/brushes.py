"""Brush shapes for offset brush textures (vkhatch/textures/brush_texture.py): binary masks
with an anchor, the point of the brush whose colour the whole stroke takes.

A brush is a boolean mask (rows top to bottom, columns left to right; the texture's v runs
with the rows) and an anchor pixel inside it. Built-in shapes:

- ``dot``: a round dot (pointillism, the seed's Figure 7 brush);
- ``tile``: a square mosaic tile with slightly rounded corners, 84 % of its box, so that
  tiles on a grid leave grout between them;
- ``oil``: a long stroke, 4:1, round at the start and tapering at the end;
- ``daub``: a short, irregular blob, 2:1;

and two kinds made from data:

- a **word brush**: a word or short text rendered with Pillow's own scalable font
  (``ImageFont.load_default(size=...)``, Pillow >= 10.1; no system font is needed), as in
  the seed's Figure 8b;
- a **brush image**: a PNG whose alpha (or, without alpha, whose dark pixels) is the brush.

The anchor is the mask pixel nearest to the image centre (the centre itself for every
built-in shape); a word's centre may fall between letters, so its anchor may not be there.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vkhatch.checks import path_exists
from vkhatch.errors import InputError
from vkhatch.textures.image_file import read_image_file, unit_pixels

BRUSH_SHAPES = ("dot", "tile", "oil", "daub")
MAX_BRUSH_IMAGE_SIDE = 4096
MAX_TEXT_LENGTH = 32
TEXT_FONT_SIZE = 64  # pixels: the word brush's resolution before it is fitted to a stroke
_RESOLUTION = 96  # built-in shapes: pixels along their longer side


@dataclass(frozen=True, eq=False)
class Brush:
    """A brush mask with its anchor. ``half_extent`` is how far the mask reaches from the
    anchor's centre, in pixels, along x and y: a stroke fits the brush into its box by it."""

    name: str
    mask: np.ndarray  # (H, W) bool
    anchor: tuple[int, int]  # (x, y) pixel of the mask

    @functools.cached_property
    def half_extent(self) -> tuple[float, float]:
        ys, xs = np.nonzero(self.mask)
        ax, ay = self.anchor
        return (float(max(ax - xs.min(), xs.max() - ax)) + 0.5, float(max(ay - ys.min(), ys.max() - ay)) + 0.5)


def _anchor_of(mask: np.ndarray) -> tuple[int, int]:
    """The mask pixel nearest to the image centre."""
    height, width = mask.shape
    ys, xs = np.nonzero(mask)
    d2 = (xs - (width - 1) / 2) ** 2 + (ys - (height - 1) / 2) ** 2
    best = int(np.argmin(d2))
    return int(xs[best]), int(ys[best])


def _from_mask(name: str, mask: np.ndarray) -> Brush:
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        raise InputError(f"brush {name!r} is empty (no pixel of it paints)")
    ys, xs = np.nonzero(mask)
    mask = mask[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]  # crop to what paints
    mask.setflags(write=False)
    return Brush(name, mask, _anchor_of(mask))


def _grid(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel centres in [-1, 1] along x and [-h, h] along y (h = height / width)."""
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    scale = 2.0 / width
    return (xs + 0.5) * scale - 1.0, (ys + 0.5) * scale - height / width


def _builtin(kind: str) -> np.ndarray:
    n = _RESOLUTION
    if kind == "dot":
        x, y = _grid(n, n)
        return x * x + y * y <= 1.0
    if kind == "tile":
        x, y = _grid(n, n)
        corner = 0.12
        inner = 0.84 - corner  # the tile covers 84 % of its box; corners rounded by `corner`
        dx, dy = np.maximum(np.abs(x) - inner, 0.0), np.maximum(np.abs(y) - inner, 0.0)
        return (np.abs(x) <= 0.84) & (np.abs(y) <= 0.84) & (dx * dx + dy * dy <= corner * corner)
    if kind == "oil":
        height = n // 4
        x, y = _grid(n, height)  # y in [-0.25, 0.25]
        s = (x + 1.0) / 2.0  # 0 at the start, 1 at the end
        head = np.sqrt(np.clip(s / 0.12, 0.0, 1.0))  # round start
        tail = np.clip((1.0 - s) / 0.45, 0.0, 1.0) ** 0.6  # tapering end
        bend = 0.04 * np.sin(math.pi * s)  # a slight curve
        return np.abs(y - bend) <= 0.22 * head * tail
    if kind == "daub":
        height = n // 2
        x, y = _grid(n, height)  # y in [-0.5, 0.5]
        angle = np.arctan2(y / 0.5, x)
        radius = 1.0 + 0.08 * np.sin(3 * angle + 0.7) + 0.05 * np.sin(5 * angle + 2.1)
        return (x / 0.96) ** 2 + (y / 0.46) ** 2 <= (radius * 0.98) ** 2
    raise InputError(f"unknown brush {kind!r}: built-in brushes are {', '.join(BRUSH_SHAPES)}, or give a PNG file")


def _font(size: int):
    """Pillow's own scalable font (Pillow >= 10.1 with FreeType); else its small bitmap font."""
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size), True
    except (TypeError, OSError, ImportError):  # an older Pillow, or one built without FreeType
        return ImageFont.load_default(), False


def text_mask(text: str, size: int = TEXT_FONT_SIZE) -> np.ndarray:
    """A word rendered in white on black as a (H, W) bool mask, `size` pixels high."""
    from PIL import Image, ImageDraw

    font, scalable = _font(size)
    left, top, right, bottom = ImageDraw.Draw(Image.new("L", (1, 1))).textbbox((0, 0), text, font=font)
    pad = 2
    image = Image.new("L", (right - left + 2 * pad, bottom - top + 2 * pad), 0)
    ImageDraw.Draw(image).text((pad - left, pad - top), text, fill=255, font=font)
    if not scalable:  # the bitmap font is about 11 pixels high: scale it up, keeping its blocky look
        factor = max(1, round(size / 11))
        image = image.resize((image.width * factor, image.height * factor), Image.NEAREST)
    return np.asarray(image) >= 128


def check_text(text: object) -> str:
    if not isinstance(text, str) or not text.strip():
        raise InputError(f"the brush text must be a non-empty string, got {text!r}")
    if len(text) > MAX_TEXT_LENGTH:
        raise InputError(f"the brush text must be at most {MAX_TEXT_LENGTH} characters, got {len(text)}")
    if any(not c.isprintable() for c in text):
        raise InputError(f"the brush text must be printable characters, got {text!r}")
    return text


def load_brush_image(path: str | Path) -> np.ndarray:
    """A brush from a PNG as a (H, W) bool mask: its alpha where it has one that is not
    all opaque, else its dark pixels (luminance below one half)."""
    path = Path(path)
    image = read_image_file(path, "brush image", MAX_BRUSH_IMAGE_SIDE)
    if image.ndim == 2:
        image = image[..., None]
    if image.ndim != 3 or image.size == 0 or image.shape[2] > 4:
        raise InputError(f"brush image {path}: not a grey, grey+alpha, RGB or RGBA image (shape {image.shape})")
    values = unit_pixels(image, f"brush image {path}")
    channels = values.shape[2]
    if channels in (2, 4) and values[..., -1].min() < 1.0:
        return values[..., -1] >= 0.5
    grey = values[..., :3].mean(axis=-1) if channels >= 3 else values[..., 0]
    return grey < 0.5


@functools.lru_cache(maxsize=32)
def _brush_cached(entry: str, mtime: float) -> Brush:
    if entry.startswith("text:"):
        return _from_mask(entry, text_mask(entry[len("text:") :]))
    if entry in BRUSH_SHAPES:
        return _from_mask(entry, _builtin(entry))
    return _from_mask(entry, load_brush_image(entry))


def brush(entry: str) -> Brush:
    """A brush by its entry: a built-in shape name, ``"text:WORD"``, or a PNG path."""
    if entry.startswith("text:"):
        check_text(entry[len("text:") :])
        return _brush_cached(entry, 0.0)
    if entry in BRUSH_SHAPES:
        return _brush_cached(entry, 0.0)
    path = Path(entry)
    if not path_exists(path, "brush image"):
        raise InputError(f"unknown brush {entry!r}: built-in brushes are {', '.join(BRUSH_SHAPES)}, or give a PNG file")
    return _brush_cached(entry, path.stat().st_mtime)
