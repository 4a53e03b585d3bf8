"""Packaging: a wheel built from this checkout, installed into a fresh venv, renders.

Offline: the wheel is built with the running venv's setuptools (no build isolation), and
the fresh venv reaches vkhatch's dependencies through a .pth file naming this venv's
site-packages. A .pth file's path lines add directories but the .pth files inside those
are not processed, so this venv's editable install of vkhatch stays inactive there: the
picture must come from the wheel (the test checks vkhatch.__file__).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

RENDER = """
import vkhatch
from vkhatch.app.viewer.server import static_files
print(vkhatch.__file__)
print(sorted(p.name for p in static_files() if p.is_file()))
picture = vkhatch.render(size=(64, 48))
print(picture.shape, (picture < 128).mean())
"""
VIEWER_FILES = ["index.html", "viewer.css", "viewer.js"]  # vkhatch view's page: the wheel ships it


def _run(*args, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # nothing but the venv's own paths
    return subprocess.run([*map(str, args)], capture_output=True, text=True, cwd=cwd, env=env, timeout=120)


@pytest.mark.wheel
def test_wheel_installed_in_a_fresh_venv_renders(tmp_path):
    # Build from a copy, so setuptools' build/ and egg-info never land in the checkout.
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    for name in ("vkhatch", "spirv"):
        shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    dist = tmp_path / "dist"
    built = _run(
        sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
        "-w", dist, source, cwd=tmp_path,
    )  # fmt: skip
    assert built.returncode == 0, built.stdout + built.stderr
    (wheel,) = dist.glob("vkhatch-*.whl")
    shaders = {p.name for p in (ROOT / "spirv").glob("*.spv")}
    assert shaders, "no committed SPIR-V to package"
    with zipfile.ZipFile(wheel) as archive:
        packaged = {Path(n).name for n in archive.namelist() if n.startswith("vkhatch/_spirv/")}
    assert shaders <= packaged, f"wheel lacks {sorted(shaders - packaged)}"
    with zipfile.ZipFile(wheel) as archive:
        page = sorted(Path(n).name for n in archive.namelist() if n.startswith("vkhatch/app/viewer/static/"))
    assert page == VIEWER_FILES, page

    venv = tmp_path / "venv"
    made = _run(sys.executable, "-m", "venv", "--without-pip", venv, cwd=tmp_path)
    assert made.returncode == 0, made.stderr
    python = venv / "bin" / "python"
    site = Path(
        _run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])", cwd=tmp_path).stdout.strip()
    )
    (site / "outer_site_packages.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    installed = _run(
        sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index", "-q", wheel, cwd=tmp_path
    )
    assert installed.returncode == 0, installed.stdout + installed.stderr

    elsewhere = tmp_path / "elsewhere"  # a cwd outside the checkout: nothing found beside it
    elsewhere.mkdir()
    result = _run(python, "-c", RENDER, cwd=elsewhere)
    assert result.returncode == 0, result.stderr
    module, page_files, stats = result.stdout.splitlines()[-3:]
    assert page_files == str(VIEWER_FILES), page_files
    assert Path(module).resolve().is_relative_to(site.resolve()), f"vkhatch imported from {module}, not the wheel"
    assert stats.startswith("(48, 64, 3)")
    assert float(stats.split()[-1]) > 0.02  # strokes were drawn
