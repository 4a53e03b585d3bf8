"""The benchmarks' pass-through floor: the fused hatching pass's reads and write, without the
hatching (tools/floor.comp). tools/bench.py times passes against it over the same buffers,
over the whole screen (tiles="all") or over the covered tiles only (tiles="covered").

Not a pass of the package: no frame plans it. `FloorPass.compile()` writes its generated
header and compiles its shader with glslang into a temporary folder, once per process.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from vkhatch.errors import DeviceError
from vkhatch.graph.pass_interface import DEPTH_TEXTURE, OUTPUT, ComputePass, ImageSlot, channel
from vkhatch.rendering.shader_interface import pass_header

TOOLS = Path(__file__).resolve().parent
GLSL = TOOLS.parent / "glsl"
BUILD = Path(tempfile.mkdtemp(prefix="vkhatch-floor-"))


class FloorPass(ComputePass):
    name = "floor"
    shader = str(BUILD / "floor")  # the stem of the SPIR-V compile() writes
    images = (
        channel("normal"),
        channel("uv"),
        channel("uv_deriv"),
        ImageSlot(OUTPUT, "rgba8", "write"),
    )
    textures = (DEPTH_TEXTURE,)  # the raster's depth attachment, sampled
    tiles = "all"
    stage = None  # never planned: the benchmark runs it in a graph of its own

    def __init__(self, ctx, style, group: int | None = None, tiles: str = "all") -> None:
        super().__init__(ctx, style, group)
        self.tiles = tiles  # which tiles it runs over; it reads the same whatever they are

    @classmethod
    def compile(cls) -> None:
        """The generated header and the SPIR-V (float16 G-buffer), under BUILD."""
        if (BUILD / "floor.comp.spv").exists():
            return
        glslang = shutil.which("glslangValidator")
        if glslang is None:
            raise DeviceError("the floor pass needs glslangValidator (tools/setup.sh installs it)")
        (BUILD / "generated").mkdir(exist_ok=True)
        (BUILD / "generated" / "floor.glsl").write_text(pass_header(cls))
        subprocess.run(
            [glslang, "-V", "--target-env", "vulkan1.2", f"-I{BUILD}", f"-I{GLSL}", f"-I{GLSL / 'generated'}",
             "-o", str(BUILD / "floor.comp.spv"), str(TOOLS / "floor.comp")],
            check=True, capture_output=True,
        )  # fmt: skip
