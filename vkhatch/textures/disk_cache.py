"""Generated textures kept on disk between processes.

Building a stroke texture takes about half a second (stroke-lookup textures more), and every
new process used to build its own: `vkhatch render` spent a third of its run on it. The
arrays a generator returns are stored in one compressed .npz per texture, under a name
that hashes the generator's arguments, the source files of the generator and NumPy's
version, so a changed generator never reads an old texture. The cache can only make a
texture faster to get: a missing, unreadable or corrupt file is built again, and a folder
that cannot be written is skipped, silently.

Where: $VKHATCH_CACHE_DIR ("" or "off": no disk cache), else $XDG_CACHE_HOME/vkhatch, else
~/.cache/vkhatch.
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

CACHE_ENV = "VKHATCH_CACHE_DIR"
OFF = ("", "off")


def cache_dir() -> Path | None:
    """The folder textures are cached in, or None when the disk cache is off."""
    value = os.environ.get(CACHE_ENV)
    if value is not None:
        return None if value.strip().lower() in OFF else Path(value)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vkhatch"


@functools.cache
def _source_digest(path: Path) -> bytes:
    return hashlib.sha256(path.read_bytes()).digest()


def cache_key(kind: str, arguments: tuple, sources: Sequence[Path]) -> str:
    """The file stem for a texture: its kind, then a hash of the arguments, the generator's
    sources and NumPy's version."""
    digest = hashlib.sha256(f"{kind}|{arguments!r}|numpy {np.__version__}".encode())
    for source in sources:
        digest.update(_source_digest(Path(source)))
    return f"{kind}-{digest.hexdigest()[:32]}"


def cached_arrays(
    kind: str,
    arguments: tuple,
    sources: Sequence[Path],
    build: Callable[[], list[np.ndarray]],
    stacklevel: int = 2,
) -> list[np.ndarray]:
    """`build()`'s arrays (read-only), from the disk cache when it holds them. Warnings the
    build gives are stored with them and given again on every later read, `stacklevel`
    frames above the caller."""
    folder = cache_dir()
    path = None if folder is None else folder / f"{cache_key(kind, arguments, sources)}.npz"
    if path is not None:
        found = _read(path)
        if found is not None:
            arrays, messages = found
            for message in messages:
                warnings.warn(message, RuntimeWarning, stacklevel=stacklevel + 1)
            return arrays
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        arrays = build()
    messages = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    for array in arrays:
        array.setflags(write=False)
    if path is not None:
        _write(path, arrays, messages)
    return arrays


def _read(path: Path) -> tuple[list[np.ndarray], list[str]] | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            count = int(data["count"])
            arrays = [data[f"a{i}"] for i in range(count)]
            messages = [str(m) for m in data["warnings"]]
    except Exception:  # absent, unreadable, truncated, from another layout: build it again
        return None
    for array in arrays:
        array.setflags(write=False)
    return arrays, messages


def _write(path: Path, arrays: list[np.ndarray], messages: list[str]) -> None:
    """Write atomically (other processes may read the same name meanwhile); any failure skips."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as out:
                np.savez_compressed(
                    out,
                    count=np.array(len(arrays)),
                    warnings=np.array(messages, dtype=str),
                    **{f"a{i}": a for i, a in enumerate(arrays)},
                )
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass
