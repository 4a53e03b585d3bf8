"""A compute pass written outside the package (one module, one shader), for the tests that
show passes plan themselves (tests/test_plugin_pass.py, tests/test_style_changes.py)."""

from __future__ import annotations

import contextlib
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vkhatch.graph.registry import unregister_pass
from vkhatch.rendering.shader_interface import constants_header, pass_header

GLSLANG = shutil.which("glslangValidator")
DIM = 0.5

MODULE = '''
"""A post effect of one's own: the picture dimmed over the covered tiles, in place."""
from pathlib import Path

from vkhatch.graph.pass_interface import OUTPUT, ComputePass, ImageSlot
from vkhatch.graph.registry import register_pass


@register_pass
class DimPass(ComputePass):
    name = "plugin_dim"
    shader = str(Path(__file__).with_name("plugin_dim"))  # spirv beside this module
    images = (ImageSlot(OUTPUT, "rgba8", "read_write"),)
    shared_constants = {"PLUGIN_DIM": ("float", KEEP, "how much of the picture the dimming keeps")}
    twin = "plugin_pass:dim_twin"
'''.replace("KEEP", repr(DIM))

SHADER = """#version 450
#extension GL_GOOGLE_include_directive : require
#include "generated/plugin_dim.glsl"
void main() {
    ivec2 pixel = pass_pixel();
    if (any(greaterThanEqual(pixel, imageSize(color_image)))) return;
    vec4 c = imageLoad(color_image, pixel);
    imageStore(color_image, pixel, vec4(c.rgb * PLUGIN_DIM, 1.0));
}
"""


def dim_twin(picture: np.ndarray, covered_tiles: np.ndarray) -> np.ndarray:
    out = picture.astype(np.float64) / 255.0
    out[covered_tiles] *= DIM
    return out


@contextlib.contextmanager
def plugin_pass(tmp_path: Path):
    """A pass of one's own, outside the package: its module imported (it registers its pass),
    its header generated and its shader compiled, all under tmp_path; unregistered after."""
    if GLSLANG is None:
        pytest.fail("glslangValidator is part of the set-up (tools/setup.sh)")
    (tmp_path / "plugin_dim.py").write_text(MODULE)
    spec = importlib.util.spec_from_file_location("plugin_dim", tmp_path / "plugin_dim.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["plugin_dim"] = module
    spec.loader.exec_module(module)
    try:
        generated = tmp_path / "generated"
        generated.mkdir()
        (generated / "constants.glsl").write_text(constants_header())  # with the pass's own constant
        (generated / "plugin_dim.glsl").write_text(pass_header(module.DimPass))
        (tmp_path / "plugin_dim.comp").write_text(SHADER)
        subprocess.run(
            [GLSLANG, "-V", "--target-env", "vulkan1.2", "-I" + str(tmp_path), "-o",
             str(tmp_path / "plugin_dim.comp.spv"), str(tmp_path / "plugin_dim.comp")],
            check=True, capture_output=True,
        )  # fmt: skip
        yield module.DimPass
    finally:
        unregister_pass("plugin_dim")
        sys.modules.pop("plugin_dim", None)
