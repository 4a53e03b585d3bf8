"""Single-stroke textures: the built-in strokes and user stroke images (no Vulkan)."""

from __future__ import annotations

import itertools
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from vkhatch.errors import InputError
from vkhatch.textures import SINGLE_STROKE_KINDS, SINGLE_STROKE_SHAPE, load_stroke_image, single_stroke
from vkhatch.textures import single_strokes as ss

REQUIRED = ("short_pencil", "long_pencil", "tapered_ink", "dry_brush", "dotted")


def test_kinds_and_shape():
    assert SINGLE_STROKE_SHAPE == (32, 128)
    assert set(REQUIRED) <= set(SINGLE_STROKE_KINDS)
    assert len(set(SINGLE_STROKE_KINDS)) == len(SINGLE_STROKE_KINDS)


@pytest.mark.parametrize("kind", SINGLE_STROKE_KINDS)
def test_each_stroke_has_ink_and_a_white_border(kind: str):
    stroke = single_stroke(kind)
    assert stroke.shape == (32, 128, 3) and stroke.dtype == np.uint8
    assert not stroke.flags.writeable
    assert (stroke < 128).any(), "no dark ink"
    edge = np.concatenate([stroke[0], stroke[-1], stroke[:, 0], stroke[:, -1]])
    assert edge.min() >= 250, "ink reaches the border"
    # The ink fades towards the border: the second ring is nearly white too.
    ring = np.concatenate([stroke[1], stroke[-2], stroke[:, 1], stroke[:, -2]])
    assert ring.mean() > 200
    # Smooth (anti-aliased) edges: some intermediate greys, not just ink and paper.
    grey = stroke[..., 0]
    assert ((grey > 40) & (grey < 215)).any()


def test_strokes_differ_from_each_other():
    strokes = {k: single_stroke(k).astype(np.float64) for k in SINGLE_STROKE_KINDS}
    for a, b in itertools.combinations(SINGLE_STROKE_KINDS, 2):
        assert np.abs(strokes[a] - strokes[b]).mean() > 10, (a, b)


def test_looks():
    """Coarse checks of each look: where along/across the stroke the ink lies."""
    ink = {k: 1.0 - single_stroke(k)[..., 0] / 255.0 for k in SINGLE_STROKE_KINDS}
    along = {k: v.mean(axis=0) for k, v in ink.items()}
    # short_pencil covers only part of the length (about s in [0.08, 0.75]), long_pencil nearly all of it.
    s = (np.arange(128) + 0.5) / 128
    inked = along["short_pencil"] > 0.05
    assert 0.05 < s[inked].min() < 0.2 and 0.65 < s[inked].max() < 0.85
    inked = along["long_pencil"] > 0.05
    assert s[inked].min() < 0.1 and s[inked].max() > 0.9
    # tapered_ink: dark and full width in the middle, pointed at both ends.
    height = (ink["tapered_ink"] > 0.5).sum(axis=0)
    assert height[60:68].min() >= 24 and height[:6].max() <= 6 and height[-6:].max() <= 6
    assert ink["tapered_ink"].max() > 0.9
    # dotted: separate dots along the centre (several runs of ink along the middle row).
    middle = ink["dotted"][16] > 0.5
    assert np.count_nonzero(np.diff(middle.astype(np.int8)) == 1) >= 5
    # Pencils are grainy graphite (hardly a texel solid), charcoal a grainy dark grey (never solid
    # black); ink and brush are near black.
    for pencil in ("long_pencil", "short_pencil"):
        assert (ink[pencil] > 0.9).mean() < 0.02 and ink[pencil][8:24, 20:80].std() > 0.04
    assert ink["dry_brush"].max() > 0.9
    body = ink["charcoal"][8:24, 20:108]
    assert ink["charcoal"].max() < 0.95 and body.std() > 0.04 and ink["tapered_ink"][8:24, 40:88].std() == 0


def test_deterministic():
    first = {k: single_stroke(k).copy() for k in SINGLE_STROKE_KINDS}
    ss._stroke_cached.cache_clear()
    for kind in SINGLE_STROKE_KINDS:
        np.testing.assert_array_equal(single_stroke(kind), first[kind])


def test_unknown_kind():
    with pytest.raises(ValueError, match="crayon") as info:
        single_stroke("crayon")
    message = str(info.value)
    assert "\n" not in message and all(kind in message for kind in SINGLE_STROKE_KINDS)


# -- user stroke images ----------------------------------------------------------------------------


def ellipse(rows: int, cols: int) -> np.ndarray:
    """Boolean mask of an ellipse centred in a rows x cols image, half axes 0.4 of each edge."""
    y = (np.arange(rows)[:, None] + 0.5) / rows - 0.5
    x = (np.arange(cols)[None, :] + 0.5) / cols - 0.5
    return (x / 0.4) ** 2 + (y / 0.4) ** 2 < 1


def check_ellipse(stroke: np.ndarray, ink: int = 0):
    assert stroke.shape == (32, 128, 3) and stroke.dtype == np.uint8
    inside = ellipse(32, 128)
    # Inside, away from the edge: the ink; outside, away from the edge: white.
    core = inside & ~_dilate(_dilate(~inside))  # two pixels off the edge: resampling blurs it
    far = ~inside & ~_dilate(_dilate(inside))
    assert np.abs(stroke[core].astype(int) - ink).max() <= 3
    assert stroke[far].min() >= 252


def _dilate(mask: np.ndarray) -> np.ndarray:
    out = mask.copy()
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            out |= np.roll(mask, (dr, dc), axis=(0, 1))
    return out


@pytest.mark.parametrize("shape", [(64, 256), (50, 300), (16, 64), (32, 128)])
def test_grey_alpha_png_round_trip(tmp_path: Path, shape: tuple[int, int]):
    mask = ellipse(*shape)
    image = np.zeros(shape + (2,), np.uint8)  # black, opaque on the ellipse, transparent elsewhere
    image[..., 1] = np.where(mask, 255, 0)
    path = tmp_path / "stroke_la.png"
    iio.imwrite(path, image)
    check_ellipse(load_stroke_image(path))
    check_ellipse(load_stroke_image(str(path)))


def test_rgba_rgb_and_grey_pngs(tmp_path: Path):
    mask = ellipse(64, 256)
    rgba = np.zeros((64, 256, 4), np.uint8)
    rgba[..., :3] = (40, 40, 40)
    rgba[..., 3] = np.where(mask, 255, 0)
    rgba[~mask, :3] = (255, 0, 0)  # colour under full transparency must not show
    iio.imwrite(tmp_path / "rgba.png", rgba)
    check_ellipse(load_stroke_image(tmp_path / "rgba.png"), ink=40)
    rgb = np.where(mask[..., None], np.uint8(30), np.uint8(255)).repeat(3, axis=2)
    iio.imwrite(tmp_path / "rgb.png", rgb)
    check_ellipse(load_stroke_image(tmp_path / "rgb.png"), ink=30)
    grey = np.where(mask, np.uint16(0), np.uint16(65535))
    iio.imwrite(tmp_path / "grey16.png", grey)
    check_ellipse(load_stroke_image(tmp_path / "grey16.png"))
    # Half-transparent ink composites over white.
    half = np.zeros((32, 128, 2), np.uint8)
    half[..., 1] = 128
    iio.imwrite(tmp_path / "half.png", half)
    assert abs(int(load_stroke_image(tmp_path / "half.png")[16, 64, 0]) - 127) <= 1


def test_colour_is_kept(tmp_path: Path):
    rgb = np.full((32, 128, 3), 255, np.uint8)
    rgb[8:24, 16:112] = (200, 30, 10)
    iio.imwrite(tmp_path / "red.png", rgb)
    stroke = load_stroke_image(tmp_path / "red.png")
    assert tuple(stroke[16, 64]) == (200, 30, 10)


def _assert_input_error(path: Path, fragment: str):
    with pytest.raises(InputError) as info:
        load_stroke_image(path)
    message = str(info.value)
    assert str(path) in message and "\n" not in message, message
    assert fragment in message, message


def test_bad_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    _assert_input_error(tmp_path / "missing.png", "no such file")
    _assert_input_error(tmp_path, "not a file")
    text = tmp_path / "notes.png"
    text.write_text("this is not an image\n")
    _assert_input_error(text, "cannot read")
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    _assert_input_error(empty, "empty")
    # Decoded images that are unusable: zero-size, too many channels, not 2D.
    fake = tmp_path / "fake.png"
    iio.imwrite(fake, np.zeros((4, 4), np.uint8))
    for array, fragment in (
        (np.zeros((0, 5), np.uint8), "empty"),
        (np.zeros((4, 4, 5), np.uint8), "5 channels"),
        (np.zeros((2, 4, 4, 3), np.uint8), "not a 2D image"),
        (np.full((4, 4), np.nan), "NaN or infinite"),
    ):
        monkeypatch.setattr(iio, "imread", lambda *args, _a=array, **kwargs: _a)
        _assert_input_error(fake, fragment)
