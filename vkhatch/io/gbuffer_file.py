"""Stored G-buffers: the channels of a frame as a .npz file (snapshot tests carry them)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vkhatch.reference.packing import as_packed


def save_gbuffer(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Store channels as `GBuffer.download` gives them (the depth as linear view depth); the
    decoded normal as float32 (it packs back to the same stored values)."""
    if "normal" in arrays and arrays["normal"].dtype == np.float64:
        arrays = {**arrays, "normal": arrays["normal"].astype(np.float32)}
    np.savez_compressed(path, **arrays)


def load_gbuffer(path: str | Path) -> dict[str, np.ndarray]:
    """The stored channels as the G-buffer holds them once uploaded (the normal packed and
    decoded, the linear depth packed as the depth attachment holds it with the default
    camera's terms and read back: vkhatch/reference/packing.py), so twins fed them see what
    the GPU reads."""
    with np.load(path) as data:
        return as_packed({name: data[name] for name in data.files})
