#!/usr/bin/env python3
"""What one `vkhatch render` costs as a whole process: the interpreter, importing vkhatch,
making the renderer (the stroke texture and the teapot: built, or read from the disk
cache), the first frame and writing the PNG. Runs the command alternately with the disk
cache off and warm, and with `--against TREE` also from another checkout (its `vkhatch`
package first on PYTHONPATH, the same interpreter and drivers), so the shared machine's
noise falls on all alike, and prints the medians and their ratios.

    .venv/bin/python tools/startup.py [--runs 7] [--size 1920x1080] [--style hatch] [--against ../old]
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

ROOT = Path(__file__).resolve().parent.parent
GOAL = 0.6  # issue 22: a whole `vkhatch render` at most 0.6x the time of 7c26b6e's


def run_once(args: list[str], tree: Path, cache: str) -> float:
    env = dict(os.environ, VKHATCH_CACHE_DIR=cache, PYTHONPATH=str(tree))
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vkhatch", *args], env=env, check=True, capture_output=True, cwd=tree)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--style", default="hatch")
    parser.add_argument("--against", type=Path, help="another checkout to time alternately (e.g. 7c26b6e's)")
    options = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "picture.png"
        cache = str(Path(folder) / "cache")
        args = ["render", "--size", options.size, "--style", options.style, "-o", str(out)]
        variants = {"this tree, cache off": (ROOT, "off"), "this tree, cache warm": (ROOT, cache)}
        if options.against is not None:
            variants[f"{options.against}"] = (options.against.resolve(), str(Path(folder) / "other-cache"))
        for tree, where in variants.values():
            run_once(args, tree, where)  # fills the caches, warms the file cache
        times: dict[str, list[float]] = {name: [] for name in variants}
        for _ in range(options.runs):
            for name, (tree, where) in variants.items():
                times[name].append(run_once(args, tree, where))
    medians = {name: statistics.median(v) for name, v in times.items()}
    base_name = str(options.against) if options.against is not None else "this tree, cache off"
    base = medians[base_name]
    print(f"`vkhatch render --size {options.size} --style {options.style}` as a process, medians of {options.runs}:")
    print()
    print(f"| run | s | against {base_name} |")
    print("|---|---:|---:|")
    for name, seconds in medians.items():
        print(f"| {name} | {seconds:.2f} | {seconds / base:.2f}x |")
    if options.against is not None:
        ratio = medians["this tree, cache warm"] / base
        print()
        print(
            f"goal: this tree (cache warm) <= {GOAL}x {options.against}: {ratio:.2f}x ({'met' if ratio <= GOAL else 'not met'})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
