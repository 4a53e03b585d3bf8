"""Reading a user's image file (stroke images, brush images, billboard drawings and normal
maps): one reader, so that every kind of image is refused the same way, in one line naming
the file."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from vkhatch.checks import path_exists
from vkhatch.errors import InputError

MAX_IMAGE_SIDE = 4096  # pixels per side of any image file vkhatch reads


def read_image_file(path: str | Path, what: str, max_side: int = MAX_IMAGE_SIDE) -> np.ndarray:
    """The first frame of an image file as imageio decodes it (any dtype, 2 or 3 dims
    unchecked); a missing, empty, unreadable or oversized file is an InputError
    "WHAT PATH: reason"."""
    import imageio.v3 as iio
    from PIL import Image

    path = Path(path)
    if not path_exists(path, what):
        raise InputError(f"{what} {path}: no such file")
    if not path.is_file():
        raise InputError(f"{what} {path}: not a file")
    try:
        if path.stat().st_size == 0:
            raise InputError(f"{what} {path}: empty file")
        with warnings.catch_warnings():  # imageio's fallback plugins warn of their own deprecation
            warnings.simplefilter("ignore", DeprecationWarning)
            warnings.simplefilter("error", Image.DecompressionBombWarning)  # refused below, not printed
            shape = iio.improps(path, index=0).shape  # before decoding: a huge image is refused unread
            if len(shape) >= 2 and max(shape[:2]) > max_side:
                raise InputError(f"{what} {path}: {shape[1]}x{shape[0]} pixels, at most {max_side} per side")
            return np.asarray(iio.imread(path, index=0))
    except InputError:
        raise
    except Exception as exc:  # imageio raises many kinds for unreadable or foreign data
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{what} {path}: cannot read it as an image ({reason})") from None


def unit_pixels(array: np.ndarray, what: str) -> np.ndarray:
    """Pixel values as float64 in [0, 1]: booleans as 0 and 1, integers scaled by their
    type's maximum, floats clipped; NaN or infinite pixels and other types are an
    InputError "WHAT: reason"."""
    if array.dtype == np.bool_:
        return array.astype(np.float64)
    if np.issubdtype(array.dtype, np.integer):
        return np.clip(array.astype(np.float64) / float(np.iinfo(array.dtype).max), 0.0, 1.0)
    if np.issubdtype(array.dtype, np.floating):
        values = array.astype(np.float64)
        if not np.isfinite(values).all():
            raise InputError(f"{what}: has NaN or infinite pixels")
        return np.clip(values, 0.0, 1.0)
    raise InputError(f"{what}: unsupported pixel type {array.dtype}")
