"""Stored G-buffers: the channels of a frame as a .npz file (snapshot tests carry them)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def save_gbuffer(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    np.savez_compressed(path, **arrays)


def load_gbuffer(path: str | Path) -> dict[str, np.ndarray]:
    with np.load(path) as data:
        return {name: data[name] for name in data.files}
