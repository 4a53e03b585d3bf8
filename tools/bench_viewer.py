#!/usr/bin/env python3
"""The viewer's frame rate: `vkhatch view`'s server on loopback, driven as a page drives it.

    .venv/bin/python tools/bench_viewer.py [--size 640x360] [--frames 60] [--style hatch] [--rounds 3]

Two drags on the teapot, alternating: the light swept over 120 degrees (compute passes only), and the
camera orbiting 60 degrees (every frame rasterized). A page sends its next request when a
frame arrives (what a fast mouse gets: the server coalesces the rest), as JPEG while moving;
"frame" is the time from request to the frame's bytes on the page (rendering, encoding and
the socket), "render" the renderer's own. Medians over the frames of all rounds (the first
frame of each drag left out); fps is 1000 / the median frame. Goal: >= 10 fps for the light drag.
"""

from __future__ import annotations

import argparse
import asyncio
import copy
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import aiohttp  # noqa: E402

from vkhatch.app.viewer.server import Viewer, start  # noqa: E402
from vkhatch.app.viewer.state import ViewSource  # noqa: E402

GOAL_FPS = 10.0


def light_drag(state: dict, i: int, n: int) -> dict:
    state = copy.deepcopy(state)
    angle = math.radians(-60 + 120 * i / max(n - 1, 1))
    state["light"]["direction"] = [math.sin(angle), 0.7, math.cos(angle)]
    return state


def orbit_drag(state: dict, i: int, n: int) -> dict:
    state = copy.deepcopy(state)
    eye, target = state["camera"]["eye"], state["camera"]["target"]
    offset = [e - t for e, t in zip(eye, target, strict=True)]
    angle = math.radians(60 * i / max(n - 1, 1))
    c, s = math.cos(angle), math.sin(angle)
    x, z = offset[0] * c + offset[2] * s, -offset[0] * s + offset[2] * c
    state["camera"]["eye"] = [target[0] + x, eye[1], target[2] + z]
    return state


async def drag(ws_url: str, motion, frames: int) -> tuple[list[float], list[float], int]:
    """One page doing one drag; (frame ms, render ms) of each frame but the first."""
    async with aiohttp.ClientSession() as http, http.ws_connect(ws_url) as ws:
        hello = json.loads((await ws.receive()).data)
        round_trips, renders, kinds = [], [], set()
        for i in range(frames + 1):
            started = time.perf_counter()
            await ws.send_json({"type": "render", "id": i, "moving": True, "state": motion(hello["state"], i, frames)})
            meta = json.loads((await ws.receive()).data)
            if meta["type"] != "frame":
                raise SystemExit(f"bench_viewer: the server answered {meta}")
            await ws.receive()  # the JPEG
            if i > 0:  # the first frame makes the renderer
                round_trips.append((time.perf_counter() - started) * 1e3)
                renders.append(meta["ms"])
                kinds.add(meta["reran"])
        return round_trips, renders, len(kinds)


async def main_async(args) -> None:
    size = tuple(int(v) for v in args.size.lower().split("x"))
    viewer = Viewer(ViewSource(None, [args.style]), size=size)
    runner, port = await start(viewer, "127.0.0.1", 0)
    ws_url = f"http://127.0.0.1:{port}/ws?token={viewer.token}"
    try:
        motions = {"light drag": light_drag, "orbit": orbit_drag}
        times: dict[str, tuple[list, list]] = {name: ([], []) for name in motions}
        for _ in range(args.rounds):  # the drags alternate, so a machine's load drifts over both alike
            for name, motion in motions.items():
                trips, renders, _ = await drag(ws_url, motion, args.frames)
                times[name][0].extend(trips)
                times[name][1].extend(renders)
        results = {name: (statistics.median(t), statistics.median(r)) for name, (t, r) in times.items()}
        device = await viewer.worker.run(lambda: viewer.worker.context().device_info.line())
    finally:
        await runner.cleanup()
    print(f"vkhatch view frame rate: teapot, style {args.style}, {size[0]}x{size[1]}, JPEG frames, "
          f"{args.rounds} x {args.frames} frames per drag; {platform.node()}, {os.cpu_count()} CPUs")  # fmt: skip
    print(f"device {device}")
    print(f"{'drag':12} {'frame ms':>9} {'render ms':>10} {'fps':>6}  goal")
    for name, (trip, render) in results.items():
        fps = 1000.0 / trip
        goal = f">= {GOAL_FPS:g} fps: {'met' if fps >= GOAL_FPS else 'NOT met'}" if name == "light drag" else ""
        print(f"{name:12} {trip:9.1f} {render:10.1f} {fps:6.1f}  {goal}")
    light, orbit = results["light drag"][0], results["orbit"][0]
    print(f"ratio orbit / light drag frame time: {orbit / light:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--style", default="hatch")
    asyncio.run(main_async(parser.parse_args()))


if __name__ == "__main__":
    main()
