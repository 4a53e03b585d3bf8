#!/usr/bin/env python3
"""How many of triplanar's three projections a hatching pass draws, on the teapot: the share
of covered pixels, of rows of 8 pixels (what lavapipe runs as one SIMD vector: it skips a
projection only where no pixel of the row needs it) and of 8x8 tiles (what a per-tile
classification could skip) with 1, 2 or 3 weights above the cutoff, for the shaders' cutoff
and sharper ones (docs/benchmarks.md, "Stroke lookup and triplanar").

    .venv/bin/python tools/triplanar_layers.py [--size 1920x1080] [--cutoffs 512,64,8]
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from vkhatch import HatchingStyle, Renderer
from vkhatch.model.effects import TRIPLANAR_CUTOFF, WORKGROUP
from vkhatch.plan.settings import parse_size
from vkhatch.reference.surface_uv import squared_normal, triplanar_weights

ROW = 8  # lavapipe's SIMD width for 32-bit lanes (AVX2), along x: one row of a tile


def needed(layers: np.ndarray, covered: np.ndarray, height: int, width: int) -> np.ndarray:
    """How many projections each block of height x width pixels with a covered pixel needs
    (a projection is needed where any pixel of the block needs it)."""
    h, w = covered.shape[0] // height * height, covered.shape[1] // width * width
    shape = (h // height, height, w // width, width)
    flags = layers[:h, :w].reshape(*shape, 3).any(axis=(1, 3))
    any_covered = covered[:h, :w].reshape(shape).any(axis=(1, 3))
    return flags.sum(axis=-1)[any_covered]


UNITS = (("pixel", (1, 1)), (f"row of {ROW}", (1, ROW)), (f"{WORKGROUP}x{WORKGROUP} tile", (WORKGROUP, WORKGROUP)))


def projection_shares(gbuffer: dict[str, np.ndarray], cutoff: float) -> dict[str, tuple[np.ndarray, float]]:
    """Per unit (pixel, row of 8, tile): the shares of covered units drawing 1, 2 and 3
    projections at a weight cutoff, and the mean projections drawn."""
    covered = gbuffer["normal"][..., 3] > 0.5
    n2 = squared_normal(gbuffer["object_position"].reshape(-1, 4), gbuffer["object_rate"].reshape(-1, 4))
    layers = (triplanar_weights(n2, cutoff) > 0).reshape(*covered.shape, 3) & covered[..., None]
    shares = {}
    for unit, (height, width) in UNITS:
        counts = needed(layers, covered, height, width)
        shares[unit] = (np.array([np.mean(counts == k) for k in (1, 2, 3)]), float(counts.mean()))
    return shares


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=lambda text: parse_size([int(v) for v in text.lower().split("x")]),
                        default=(1920, 1080), help="WIDTHxHEIGHT (default 1920x1080)")  # fmt: skip
    parser.add_argument("--cutoffs", default="512,64,8", help="1/cutoff values besides the shaders' (default 512,64,8)")
    args = parser.parse_args(argv)
    with Renderer(args.size, style=HatchingStyle(uv="triplanar")) as r:
        r.set_mesh(None)
        r.render()
        gbuffer = r.gbuffer_arrays()
    covered = gbuffer["normal"][..., 3] > 0.5
    print(f"## Triplanar projections drawn: teapot {args.size[0]}x{args.size[1]}, {covered.sum():,} covered pixels")
    print()
    print("| weight cutoff | unit | 1 projection | 2 | 3 | mean projections drawn |")
    print("|---|---|---:|---:|---:|---:|")
    cutoffs = sorted({1.0 / TRIPLANAR_CUTOFF, *(float(v) for v in args.cutoffs.split(","))}, reverse=True)
    for inverse in cutoffs:
        label = f"1/{inverse:g}" + (" (the shaders')" if inverse == 1.0 / TRIPLANAR_CUTOFF else "")
        for unit, (shares, mean) in projection_shares(gbuffer, 1.0 / inverse).items():
            print(f"| {label} | {unit} | {' | '.join(f'{v:.1%}' for v in shares)} | {mean:.2f} |")
    print()


if __name__ == "__main__":
    main()
