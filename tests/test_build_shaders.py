"""The glslang build step: committed SPIR-V matches the GLSL sources."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "tools" / "build_shaders.py"

needs_glslang = pytest.mark.skipif(shutil.which("glslangValidator") is None, reason="glslangValidator not installed")


@needs_glslang
def test_committed_spirv_matches_sources():
    result = subprocess.run([sys.executable, str(TOOL), "--check"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@needs_glslang
def test_check_names_a_file_that_differs(tmp_path):
    """Run --check on a copy of the tree with one shader changed and another's SPIR-V removed
    (one run: --check reports every problem): it fails and names both."""
    for part in ("glsl", "spirv", "tools"):
        shutil.copytree(ROOT / part, tmp_path / part)
    source = tmp_path / "glsl" / "resolve.comp"
    source.write_text(source.read_text().replace("sum / float(k * k)", "sum / float(k * k + 1)"))
    (tmp_path / "spirv" / "hatch.comp.spv").unlink()
    result = subprocess.run(
        [sys.executable, str(tmp_path / "tools" / "build_shaders.py"), "--check"], capture_output=True, text=True
    )
    assert result.returncode != 0
    assert "resolve.comp.spv differs" in result.stderr
    assert "hatch.comp.spv is missing" in result.stderr
    assert result.stderr.count("spirv/") == 2, result.stderr  # nothing else: the rest of the copy is clean
