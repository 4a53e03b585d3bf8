#!/usr/bin/env python3
"""The tone at `uv = "field"`'s patch borders against the tone inside the patches.

    .venv/bin/python tools/seam_tone.py [MESH ...] [--size 640x480]

Without meshes: the shared research meshes (../shared/meshes/*.obj) where the folder exists.
Each mesh is drawn in the default style with uv = "field", no outlines, under uniform light
(ambient 0.45 only, so every pixel asks for the same tone). Patch borders are found in the
G-buffer: pixels whose UVs jump between neighbours more than their derivatives say, where
the normal is continuous (a border, not a silhouette). The picture's tone (1 - grey) is
smoothed over 9x9 pixels (about two stroke spacings) within the surface; printed: its mean
over the pixels at the borders, over the pixels at least 8 pixels from any border, and the
difference (the issue's bound: 0.03). tests/test_field_uv.py measures a sphere and a lumpy
blob with these functions.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
from bench import parse_size  # tools/bench.py, beside this script

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "meshes"


def patch_borders(gbuffer: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(border, covered): pixels where the UVs jump between right or lower neighbours on
    a smooth stretch of surface (the normal continuous): a patch border, not a silhouette."""
    covered = gbuffer["normal"][..., 3] > 0.5
    uv = gbuffer["uv"][..., :2].astype(np.float64)
    deriv = gbuffer["uv_deriv"].astype(np.float64)
    normal = gbuffer["normal"][..., :3].astype(np.float64)
    border = np.zeros(covered.shape, bool)
    for axis, d in ((1, deriv[..., 0:2]), (0, deriv[..., 2:4])):
        step = np.diff(uv, axis=axis)
        predicted = np.take(d, range(d.shape[axis] - 1), axis=axis)
        both = np.take(covered, range(covered.shape[axis] - 1), axis=axis) & np.diff(covered, axis=axis) == 0
        both &= np.take(covered, range(covered.shape[axis] - 1), axis=axis)
        smooth = np.linalg.norm(np.diff(normal, axis=axis), axis=-1) < 0.2
        jump = np.linalg.norm(step - predicted, axis=-1) > 0.05
        found = both & smooth & jump
        pad = [(0, 0), (0, 0)]
        pad[axis] = (0, 1)
        border |= np.pad(found, pad)
    return border, covered


def grow(mask: np.ndarray, steps: int) -> np.ndarray:
    out = mask.copy()
    for _ in range(steps):
        out[1:] |= out[:-1].copy()
        out[:-1] |= out[1:].copy()
        out[:, 1:] |= out[:, :-1].copy()
        out[:, :-1] |= out[:, 1:].copy()
    return out


def box_mean(image: np.ndarray, radius: int) -> np.ndarray:
    padded = np.pad(image, radius, mode="edge")
    total = np.zeros_like(image)
    for dy in range(2 * radius + 1):
        for dx in range(2 * radius + 1):
            total += padded[dy : dy + image.shape[0], dx : dx + image.shape[1]]
    return total / (2 * radius + 1) ** 2


def border_tone(picture: np.ndarray, gbuffer: dict[str, np.ndarray]) -> tuple[float, float, int]:
    """(mean smoothed tone at the patch borders, well inside the patches, border pixels),
    over the surface at least 6 pixels inside the silhouette."""
    border, covered = patch_borders(gbuffer)
    inner = covered & ~grow(~covered, 6)
    tone = 1.0 - picture[..., :3].astype(np.float64).mean(axis=2) / 255.0
    smoothed = box_mean(np.where(covered, tone, 0.0), 4) / np.maximum(box_mean(covered.astype(float), 4), 1e-9)
    at_border = grow(border, 1) & inner
    inside = inner & ~grow(border, 8)
    if not at_border.any() or not inside.any():
        return float("nan"), float("nan"), 0
    return float(smoothed[at_border].mean()), float(smoothed[inside].mean()), int((border & inner).sum())


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from vkhatch.io.mesh_file import load_mesh
    from vkhatch.model.light import Light
    from vkhatch.model.style import HatchingStyle
    from vkhatch.rendering.renderer import Renderer

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="*", type=Path)
    parser.add_argument("--size", type=parse_size, default=(640, 480), help="WIDTHxHEIGHT (default 640x480)")
    args = parser.parse_args(argv)
    size = args.size
    paths = args.meshes or (sorted(SHARED.glob("*.obj")) if SHARED.is_dir() else [])
    if not paths:
        print("no meshes: give some, or put the shared meshes at", SHARED, file=sys.stderr)
        return 1
    style = dataclasses.replace(HatchingStyle(uv="field"), ambient=0.45, outline=False)
    print(f"{'mesh':<18} {'at borders':>10} {'inside':>7} {'difference':>10} {'border px':>9}")
    for path in paths:
        with Renderer(size, style=style) as renderer:
            renderer.set_mesh(load_mesh(path))
            renderer.set_lights([Light(direction=(0.0, 0.0, 1.0), intensity=0.0)])
            picture = renderer.render()
            at_border, inside, count = border_tone(picture, renderer.gbuffer_arrays())
        print(f"{path.stem:<18} {at_border:>10.3f} {inside:>7.3f} {at_border - inside:>+10.3f} {count:>9}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
