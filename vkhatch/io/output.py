"""Writing pictures: a file appears whole or not at all."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from vkhatch.errors import InputError


def write_image_atomically(path: Path, image: np.ndarray) -> None:
    """Write through a temporary file in the same folder, so a failure leaves no partial file.
    A failure names `path`, not the temporary file."""
    import imageio.v3 as iio

    if path.is_dir():
        raise InputError(f"output {str(path)!r} is a folder")
    tmp: str | None = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".vkhatch-", suffix=path.suffix, dir=path.parent)  # short: any name fits
        os.close(fd)
        iio.imwrite(tmp, image, extension=path.suffix.lower())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a picture gets the usual mode
        os.replace(tmp, path)
    except OSError as exc:
        raise InputError(f"cannot write output {str(path)!r}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            Path(tmp).unlink()
