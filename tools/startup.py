#!/usr/bin/env python3
"""What one `vkhatch render` costs as a whole process: the interpreter, importing vkhatch,
making the renderer (the stroke texture: built, or read from the disk cache), the first
frame and writing the PNG. Runs the command alternately with the texture cache off and
warm, so the shared machine's noise falls on both alike, and prints the medians and their
ratio.

    .venv/bin/python tools/startup.py [--runs 7] [--size 1920x1080] [--style hatch]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run_once(args: list[str], cache: str) -> float:
    env = dict(os.environ, VKHATCH_CACHE_DIR=cache)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vkhatch", *args], env=env, check=True, capture_output=True)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--style", default="hatch")
    options = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "picture.png"
        cache = str(Path(folder) / "cache")
        args = ["render", "--size", options.size, "--style", options.style, "-o", str(out)]
        run_once(args, cache)  # fills the cache
        times: dict[str, list[float]] = {"cache off": [], "cache warm": []}
        for _ in range(options.runs):
            times["cache off"].append(run_once(args, "off"))
            times["cache warm"].append(run_once(args, cache))
    off, warm = (statistics.median(v) for v in times.values())
    print(f"`vkhatch render --size {options.size} --style {options.style}` as a process, medians of {options.runs}:")
    print()
    print("| texture cache | s | against off |")
    print("|---|---:|---:|")
    print(f"| off | {off:.2f} | 1.00x |")
    print(f"| warm | {warm:.2f} | {warm / off:.2f}x |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
