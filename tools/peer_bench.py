#!/usr/bin/env python3
"""vkhatch against a peer on the same CPU: three.js's toon hatching material
(ToonShaderHatching, examples/jsm/shaders/ToonShader.js) in headless Chromium on
SwiftShader (software WebGL), drawing vkhatch's own teapot triangles from vkhatch's camera
under its lights at the same size, interleaved in one run with vkhatch (lavapipe).

    .venv/bin/python tools/peer_bench.py [--three DIR] [--rounds 6] [--frames 8] [--size 1920x1080]
                                         [--device NAME] [--pictures DIR]

three.js is not a dependency of vkhatch: install it once into a cache outside the repository
(`npm install --prefix ~/.cache/vkhatch-peer three`; that is the default --three, its
node_modules/three) or pass --three DIR (an unpacked `three` package). Needs Debian's
chromium and chromium-driver, and selenium (the viewer's browser tests use them too). The
page is served from 127.0.0.1 by this script: nothing else is fetched.

What is measured. Each iteration draws the peer's frames, then one frame of each vkhatch
row, back to back; each ratio is the median of per-iteration ratios (a moment when the
shared machine is slow slows both sides of its ratio), and the spread is that of the
rounds' medians (`--frames` iterations a round).

- peer frame: one `renderer.render()` of the teapot (9,216 triangles, both sides drawn, as
  vkhatch draws this mesh, which is not closed) into the 1920x1080 canvas, the light
  alternating between two directions frame to frame, then `gl.readPixels` of one pixel. The
  read is what makes the time honest: WebGL calls only queue commands for Chromium's GPU
  process, and a read into JavaScript memory waits until every queued command, the draw
  included, has run (ANGLE submits the frame to SwiftShader and waits for it). The timer is
  `performance.now()` around the frame, in the page. Limitations: Chromium's compositor is
  left out. The peer's frames of an iteration run in one task of the page, and the browser
  can composite the canvas only after the task, outside the timings (a browser showing every
  frame pays that too). vkhatch's first frame after the peer's ran 1.4x slower than its next
  (the browser's work after the task overlaps it, presumably that compositing), so it is
  drawn and not kept. The IPC to the GPU process and three.js's own work per frame are
  included.
- peer frame, whole picture read back: the same with the whole picture read into JavaScript,
  as vkhatch's frames end with the picture in a NumPy array; for reference.
- vkhatch, the peer's look: the `hatch` preset without outlines (four threshold hatching
  layers over the tone and no lines, as ToonShaderHatching; its strokes lie on the surface,
  the peer's are screen-space diagonals one pixel wide). Its light change (compute passes and
  readback, the G-buffer kept: tools/bench.py's "light change" row) and its whole frame
  (rasterized again). Host wall clock: submit, wait, readback to an RGB array.
- vkhatch, the default preset (`hatch`, with outlines): light change and whole frame.

The goals (issue 22) compare light changes: after the light moves the peer draws its whole
frame again, where vkhatch re-runs only its compute passes.

Threads: SwiftShader (marl's workers) and lavapipe (llvmpipe's; LP_NUM_THREADS unset: one a
core) both use every core; nothing here limits either, and the header prints the workers
counted in /proc. They take turns: the page has no animation loop, so the browser is idle
while vkhatch draws, and this process waits on the browser while the peer draws.

--pictures DIR saves the two frames (the peer; vkhatch with the peer's look) and
peer_side_by_side.png: both small, and the middle of each pixel for pixel.
"""

from __future__ import annotations

import argparse
import base64
import dataclasses
import http.server
import io
import json
import os
import re
import statistics
import subprocess
import threading
from collections import defaultdict
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from bench import LIGHTS, WARMUP_ITERATIONS, parse_size, rasterize, relight, spread  # noqa: E402 - tools/bench.py
from PIL import Image

from vkhatch import Camera, Renderer, load_mesh
from vkhatch.model.mesh import MeshData
from vkhatch.model.presets import PRESETS

CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
DEFAULT_THREE = Path.home() / ".cache" / "vkhatch-peer" / "node_modules" / "three"
# Headless Chromium with WebGL on SwiftShader through ANGLE. On Chromium 156 --use-angle=swiftshader
# alone gets it; --enable-unsafe-swiftshader keeps it where a Chromium restricts the software
# fallback. main() checks the WebGL renderer's name.
CHROMIUM_FLAGS = (
    "--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-extensions",
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
)  # fmt: skip
GOALS = {  # vkhatch's light change / the peer's frame, at most (issue 22)
    "peer look, light change": 1.0,
    "default preset, light change": 1.5,
}
PEER_ROWS = ("peer frame", "peer frame, whole picture read back")
VKHATCH_ROWS = (
    "peer look, light change",
    "peer look, whole frame",
    "default preset, light change",
    "default preset, whole frame",
)

PAGE = """<!doctype html><meta charset="utf-8"><title>peer</title>
<style>body { margin: 0 }</style>
<script type="importmap">{"imports": {"three": "/three/build/three.module.js"}}</script>
<script type="module">
import * as THREE from "three";
import { ToonShaderHatching } from "/three/examples/jsm/shaders/ToonShader.js";
try {
  const setup = await (await fetch("/setup.json")).json();
  const bin = await (await fetch("/teapot.bin")).arrayBuffer();
  const v = setup.vertices, n = setup.indices, [w, h] = setup.size;
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(bin, 0, 3 * v), 3));
  geometry.setAttribute("normal", new THREE.BufferAttribute(new Float32Array(bin, 12 * v, 3 * v), 3));
  geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(bin, 24 * v, n), 1));
  const material = new THREE.ShaderMaterial({
    uniforms: THREE.UniformsUtils.clone(ToonShaderHatching.uniforms),
    vertexShader: ToonShaderHatching.vertexShader,
    fragmentShader: ToonShaderHatching.fragmentShader,
    side: THREE.DoubleSide,
  });
  const scene = new THREE.Scene();
  scene.add(new THREE.Mesh(geometry, material));
  const c = setup.camera;
  const camera = new THREE.PerspectiveCamera(c.fov_y_deg, w / h, c.near, c.far);
  camera.position.fromArray(c.eye);
  camera.up.fromArray(c.up);
  camera.lookAt(new THREE.Vector3().fromArray(c.target));
  camera.updateMatrixWorld();
  const canvas = document.createElement("canvas");
  document.body.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
  renderer.setPixelRatio(1);
  renderer.setSize(w, h, false);
  renderer.setClearColor(0xffffff, 1);
  const gl = renderer.getContext();
  const pixel = new Uint8Array(4), picture = new Uint8Array(4 * w * h);
  const info = gl.getExtension("WEBGL_debug_renderer_info");
  const draw = (i, whole) => {
    material.uniforms.uDirLightPos.value.fromArray(setup.lights[i % setup.lights.length]);
    renderer.render(scene, camera);
    if (whole) gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, picture);
    else gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  };
  window.peer = {
    renderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
    canvas: [canvas.width, canvas.height],
    run(plan) {  // [[light index, whole picture read?], ...], all in one task: the ms of each
      return plan.map(([i, whole]) => {
        const start = performance.now();
        draw(i, whole);
        return performance.now() - start;
      });
    },
    picture() { draw(0, false); return canvas.toDataURL("image/png"); },
  };
} catch (e) {
  window.peer = { error: String(e && e.stack || e) };
}
</script>
"""


def teapot_buffers(mesh: MeshData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What the peer draws: vkhatch's own indexed vertices (world positions and normals,
    float32) and triangle indices (uint32), as the raster pass uploads them."""
    vertices, indices = mesh.indexed
    positions = (vertices[:, :3].astype(np.float64) + mesh.origin).astype(np.float32)
    normals = np.ascontiguousarray(vertices[:, 3:6], dtype=np.float32)
    return positions, normals, np.ascontiguousarray(indices, dtype=np.uint32)


def peer_setup(mesh: MeshData, camera: Camera, size: tuple[int, int], lights=LIGHTS) -> tuple[dict, bytes]:
    """The page's setup (JSON) and its binary buffer: positions, then normals, then indices.
    ToonShaderHatching dots its light with the view-space normal, so each light goes to the
    page as its direction in view space (Light.view_space, as vkhatch's passes get it)."""
    positions, normals, indices = teapot_buffers(mesh)
    view = camera.view_matrix()
    light_dirs = []
    for light in lights:
        xyz = light.view_space(view)[:3]
        light_dirs.append([float(c) for c in xyz / np.linalg.norm(xyz)])
    setup = {
        "size": list(size),
        "vertices": len(positions),
        "indices": len(indices),
        "camera": {
            "eye": list(camera.eye),
            "target": list(camera.target),
            "up": list(camera.up),
            "fov_y_deg": camera.fov_y_deg,
            "near": camera.near,
            "far": camera.far,
        },
        "lights": light_dirs,
    }
    return setup, positions.tobytes() + normals.tobytes() + indices.tobytes()


def serve(three: Path, setup: dict, buffer: bytes) -> http.server.ThreadingHTTPServer:
    """The page, its setup and buffer, and the three package's files, on 127.0.0.1 (a free port)."""
    root = three.resolve()
    files = {"/": (PAGE.encode(), "text/html"), "/setup.json": (json.dumps(setup).encode(), "application/json"),
             "/teapot.bin": (buffer, "application/octet-stream")}  # fmt: skip

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 - the http.server interface
            body, kind = files.get(self.path, (None, None))
            if body is None and self.path.startswith("/three/"):
                path = (root / self.path.removeprefix("/three/")).resolve()
                if path.is_relative_to(root) and path.is_file():  # nothing outside the package
                    body, kind = path.read_bytes(), "text/javascript"
            if body is None:
                self.send_error(404)
                return
            self.send_response(200)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args) -> None:
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=server.serve_forever, name="peer-page", daemon=True).start()
    return server


def open_browser(url: str, size: tuple[int, int]):
    """Headless Chromium on SwiftShader showing the page; waits until the page is ready."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.support.ui import WebDriverWait

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in (*CHROMIUM_FLAGS, f"--window-size={size[0]},{size[1]}"):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    driver.set_script_timeout(600)
    driver.get(url)
    WebDriverWait(driver, 60).until(lambda d: d.execute_script("return window.peer !== undefined"))
    error = driver.execute_script("return window.peer.error || null")
    if error:
        driver.quit()
        raise RuntimeError(f"the peer's page failed: {error}")
    return driver


def peer_frames(driver, plan: Sequence[tuple[int, bool]]) -> list[float]:
    """The peer's frames, in ms: one per (light index, read the whole picture back?) of
    `plan`, all in one task of the page (so that the browser composites none between them)."""
    return driver.execute_script("return window.peer.run(arguments[0])", [list(step) for step in plan])


def versions(driver) -> dict[str, str]:
    """Chromium's and three.js's versions and the WebGL renderer, for the table's header."""
    chromium = subprocess.run([CHROMIUM, "--version"], capture_output=True, text=True).stdout.strip()
    return {
        "chromium": chromium,
        "three": driver.execute_script("return (await import('three')).REVISION"),
        "webgl": driver.execute_script("return window.peer.renderer"),
    }


def measure_round(driver, flat: Renderer, lined: Renderer, frames: int, s) -> None:
    """One round of `frames` iterations, each the peer's two frames (one-pixel read, then a
    whole-picture read, in one task of the page) and then one of each vkhatch row, back to
    back; appended to s (a defaultdict(list)) as one list per row for the round.
    vkhatch's first frame after the peer's is drawn and not kept: it ran 1.4x slower than
    the next one (the browser's work after the peer's task overlaps it); the peer's first
    frame after vkhatch's is as fast as its next ones."""
    rows = defaultdict(list)
    for i in range(frames):
        one_pixel, whole = peer_frames(driver, [(i, False), (i + 1, True)])
        rows["peer frame"].append(one_pixel)
        rows["peer frame, whole picture read back"].append(whole)
        relight(flat, i + 1)  # not kept
        rows["peer look, light change"].append(relight(flat, i))
        rows["default preset, light change"].append(relight(lined, i))
        rows["peer look, whole frame"].append(rasterize(flat))
        rows["default preset, whole frame"].append(rasterize(lined))
    for name, values in rows.items():
        s[name].append(values)


def save_pictures(driver, flat: Renderer, folder: Path, width: int = 480) -> None:
    """The peer's canvas and vkhatch's peer look (light 0), at full size, and
    peer_side_by_side.png (grey): the two frames `width` pixels across (peer left), and
    under them the middle of each frame pixel for pixel (where the peer's one-pixel lines show)."""
    folder.mkdir(parents=True, exist_ok=True)
    url = driver.execute_script("return window.peer.picture()")
    peer = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("L")
    ours = Image.fromarray(flat.render(light=LIGHTS[0])).convert("L")
    peer.save(folder / "peer.png", optimize=True)
    ours.save(folder / "vkhatch_peer_look.png", optimize=True)
    height = round(width * peer.height / peer.width)
    left, top = (peer.width - width) // 2, (peer.height - height) // 2
    grid = Image.new("L", (2 * width, 2 * height), 255)
    for k, image in enumerate((peer, ours)):
        grid.paste(image.resize((width, height), Image.LANCZOS), (k * width, 0))
        grid.paste(image.crop((left, top, left + width, top + height)), (k * width, height))
    grid.quantize(16).save(folder / "peer_side_by_side.png", optimize=True)  # 16 greys: a small file


def report(s: dict[str, list[list[float]]], frames: int, header: str, size: tuple[int, int]) -> str:
    """The table (medians over every iteration, with the spread of the rounds' medians) and
    the ratios against the peer's frame: medians of per-iteration ratios (each vkhatch frame
    against the peer's frame of its iteration), with the spread of the rounds' medians."""
    rounds = len(s["peer frame"])
    lines = [header, "", f"{rounds} rounds of {frames} iterations (after a warm-up round of {WARMUP_ITERATIONS}); "
             "each iteration draws one frame of every row, peer first; times in ms.", "",
             "| measurement | median ms | IQR ms | min–max ms | rounds' medians, min–max | n |",
             "|---|---:|---:|---:|---:|---:|"]  # fmt: skip
    for name in (*PEER_ROWS, *VKHATCH_ROWS):
        every = [v for per_round in s[name] for v in per_round]
        medians = [statistics.median(per_round) for per_round in s[name]]
        lines.append(f"| {name} | {' | '.join(spread(every))} | {min(medians):.2f}–{max(medians):.2f} | {len(every)} |")
    lines += ["", "Against the peer's frame (medians of per-iteration ratios; min–max of the rounds' medians):", ""]
    for name in VKHATCH_ROWS:
        per_round = [[a / b for a, b in zip(ours, theirs, strict=True)]
                     for ours, theirs in zip(s[name], s["peer frame"], strict=True)]  # fmt: skip
        value = statistics.median(r for ratios in per_round for r in ratios)
        medians = [statistics.median(ratios) for ratios in per_round]
        text = f"- {name} / peer frame: {value:.2f}x ({min(medians):.2f}–{max(medians):.2f}x)"
        if name in GOALS:
            text += f" — goal at most {GOALS[name]:g}x: {'met' if value <= GOALS[name] else 'NOT met'}"
            if tuple(size) != (1920, 1080):
                text += f" (the goal is for 1920x1080; this ran at {size[0]}x{size[1]})"
        lines.append(text)
    return "\n".join(lines)


def worker_threads(driver) -> tuple[int, int]:
    """Threads named as the two CPU drivers' workers: SwiftShader's (marl's "Thread<NN>", in
    the browser's GPU process under this script's chromedriver) and lavapipe's
    ("llvmpipe-N", in this process). Linux only (/proc)."""

    def children(pid: int) -> list[int]:
        found = []
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(stat.parent.name))
        return found

    def names(pid: int) -> list[str]:
        return [comm.read_text().strip() for comm in Path(f"/proc/{pid}/task").glob("*/comm")]

    todo, swiftshader = [driver.service.process.pid], 0
    while todo:
        pid = todo.pop()
        todo += children(pid)
        if b"--type=gpu-process" in Path(f"/proc/{pid}/cmdline").read_bytes():
            swiftshader += sum(re.fullmatch(r"Thread<\d+>", name) is not None for name in names(pid))
    lavapipe = sum(name.startswith("llvmpipe-") for name in names(os.getpid()))
    return swiftshader, lavapipe


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--three", type=Path, default=DEFAULT_THREE, help=f"the three package (default {DEFAULT_THREE})"
    )
    parser.add_argument("--size", type=parse_size, default=(1920, 1080), help="WIDTHxHEIGHT (default 1920x1080)")
    parser.add_argument("--rounds", type=int, default=6, help="rounds (default 6)")
    parser.add_argument("--frames", type=int, default=8, help="iterations per round (default 8)")
    parser.add_argument("--device", default=None, help="vkhatch's Vulkan device: index or part of its name or driver")
    parser.add_argument("--pictures", type=Path, default=None, help="save the two pictures and a side-by-side here")
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.frames < 1:
        parser.error("--rounds and --frames must be at least 1")
    if not (args.three / "build" / "three.module.js").is_file():
        parser.error(f"no three.js at {args.three}: npm install --prefix ~/.cache/vkhatch-peer three, or pass --three")
    size = args.size
    look = dataclasses.replace(PRESETS["hatch"], outline=False)
    with (
        Renderer(size, style=look, device=args.device, validation=False) as flat,
        Renderer(size, style=PRESETS["hatch"], context=flat.ctx) as lined,
    ):
        mesh = load_mesh(None)
        for renderer in (flat, lined):
            renderer.set_mesh(mesh)
            renderer.render()
        setup, buffer = peer_setup(mesh, flat.camera, size)
        server = serve(args.three, setup, buffer)
        driver = open_browser(f"http://127.0.0.1:{server.server_address[1]}/", size)
        try:
            if driver.execute_script("return window.peer.canvas") != list(size):
                raise RuntimeError("the peer's canvas is not the benchmark's size")
            about = versions(driver)
            threads = worker_threads(driver)
            if "swiftshader" not in about["webgl"].lower():
                raise RuntimeError(f"the peer is not on SwiftShader: {about['webgl']}")
            load = [os.getloadavg()[0]]  # other work on the machine: 1-minute load averages
            measure_round(driver, flat, lined, WARMUP_ITERATIONS, defaultdict(list))
            s: dict[str, list[list[float]]] = defaultdict(list)
            for _ in range(args.rounds):
                measure_round(driver, flat, lined, args.frames, s)
            load.append(os.getloadavg()[0])
            if args.pictures is not None:
                save_pictures(driver, flat, args.pictures)
        finally:
            driver.quit()
            server.shutdown()
        device = flat.ctx.device_info
    date = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    cores = len(os.sched_getaffinity(0))
    header = (f"## Peer comparison: teapot {size[0]}x{size[1]}, {date}, {cores} cores, load average "
              f"{load[0]:.1f} before and {load[1]:.1f} after\n\n"
              f"- vkhatch: {device.name}, driver {device.driver_info}\n"
              f"- peer: three.js r{about['three']} ToonShaderHatching, {about['chromium']}, WebGL renderer "
              f"{about['webgl']}\n"
              f"- worker threads: SwiftShader {threads[0]}, lavapipe {threads[1]} (the machine has {cores} cores)\n"
              f"- the same {setup['indices'] // 3} triangles ({setup['vertices']} vertices), camera and lights")  # fmt: skip
    print(report(s, args.frames, header, size))


if __name__ == "__main__":
    main()
