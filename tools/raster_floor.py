"""The benchmarks' raster floor: a renderer whose raster pass draws with tools/raster_floor.frag,
a fragment shader that writes the same attachments and computes nothing. tools/bench.py
times the real raster pass against it, same mesh, camera and attachments.

`RasterFloor.compile()` compiles the shader with glslang into a temporary folder, once per
process; `use_raster_floor(renderer)` swaps a renderer's raster pipelines for it (before
its first mesh).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from vkhatch.errors import DeviceError
from vkhatch.rendering.renderer import Renderer

TOOLS = Path(__file__).resolve().parent
GLSL = TOOLS.parent / "glsl"
BUILD = Path(tempfile.mkdtemp(prefix="vkhatch-raster-floor-"))
SPIRV = BUILD / "raster_floor.frag.spv"


def compile_floor() -> Path:
    """The floor's SPIR-V, compiled once per process."""
    if not SPIRV.exists():
        glslang = shutil.which("glslangValidator")
        if glslang is None:
            raise DeviceError("the raster floor needs glslangValidator (tools/setup.sh installs it)")
        subprocess.run(
            [glslang, "-V", "--target-env", "vulkan1.2", f"-I{GLSL}", "-o", str(SPIRV), str(TOOLS / "raster_floor.frag")],
            check=True, capture_output=True,
        )  # fmt: skip
    return SPIRV


def use_raster_floor(renderer: Renderer) -> None:
    """Draw the renderer's raster pass with the floor shader from now on."""
    spirv = str(compile_floor())
    renderer.raster.fragment_shaders = {False: spirv, True: spirv}
    renderer.raster.retarget()  # the pipelines made so far, again with the floor shader
