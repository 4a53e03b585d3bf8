"""The same frame is bitwise identical: twice in one renderer, in a fresh renderer, and in
another process."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from cli_harness import subprocess_env

from vkhatch.rendering.renderer import Renderer

SCRIPT = """
import sys, numpy as np
from vkhatch.rendering.renderer import Renderer
with Renderer((80, 60), style=sys.argv[2]) as renderer:
    renderer.set_mesh(None)
    np.save(sys.argv[1], renderer.render(light=(0.3, 0.9, 0.5)))
"""


def frame(gpu, style: str) -> tuple[np.ndarray, np.ndarray]:
    with Renderer((80, 60), context=gpu, style=style) as renderer:
        renderer.set_mesh(None)
        first = renderer.render(light=(0.3, 0.9, 0.5))
        renderer.set_camera(None)  # rasterize again
        return first, renderer.render(light=(0.3, 0.9, 0.5))


def test_frames_are_bitwise_identical_in_one_renderer_a_fresh_one_and_another_process(gpu, tmp_path):
    for style in ("hatch", "ink"):
        first, again = frame(gpu, style)
        assert np.array_equal(first, again), f"{style}: the same renderer drew two different frames"
        fresh, _ = frame(gpu, style)
        assert np.array_equal(first, fresh), f"{style}: a fresh renderer drew another frame"
        out = tmp_path / f"{style}.npy"
        subprocess.run(
            [sys.executable, "-c", SCRIPT, str(out), style], check=True, env=subprocess_env(), capture_output=True
        )
        assert np.array_equal(first, np.load(out)), f"{style}: another process drew another frame"
