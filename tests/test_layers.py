"""The package's structure: the layers of docs/architecture.md, no import cycle, and float64
twins that need neither Vulkan nor a mesh library."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import grimp
import networkx as nx

ROOT = Path(__file__).resolve().parents[1]


def test_the_import_contracts_hold():
    """pyproject.toml's import-linter contracts: lower layers never import higher ones, and
    the twins import no Vulkan and no trimesh, directly or through what they import."""
    result = subprocess.run(
        [str(Path(sys.executable).with_name("lint-imports")), "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    assert "BROKEN" not in result.stdout and "3 kept, 0 broken" in result.stdout


def test_no_two_modules_import_each_other():
    graph = grimp.build_graph("vkhatch", cache_dir=None)
    edges = nx.DiGraph()
    for module in graph.modules:
        for imported in graph.find_modules_directly_imported_by(module):
            edges.add_edge(module, imported)
    cycles = sorted(sorted(c) for c in nx.strongly_connected_components(edges) if len(c) > 1)
    assert not cycles, f"import cycles: {cycles}"


def test_vkhatch_imports_vkhatch_only_at_module_level():
    """Imports of vkhatch inside functions hid cycles; optional dependencies (ray, matplotlib,
    imageio-ffmpeg, scipy) may still be imported where they are used."""
    import ast

    inner = []
    for path in sorted((ROOT / "vkhatch").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and node.col_offset > 0:
                names = [node.module or ""] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
                if any(n == "vkhatch" or n.startswith("vkhatch.") for n in names):
                    inner.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not inner, inner


BLOCKED = """
import sys
class Blocked:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("vulkan", "trimesh"):
            raise ImportError(f"{name} is blocked")
sys.meta_path.insert(0, Blocked())
import importlib, pkgutil
import vkhatch.reference as reference
for module in pkgutil.iter_modules(reference.__path__):
    importlib.import_module(f"vkhatch.reference.{module.name}")
print(sorted(m for m in sys.modules if m.startswith("vkhatch")))
"""


def test_the_twins_import_with_vulkan_and_trimesh_blocked():
    """Every module of vkhatch.reference imports in a process where importing vulkan or
    trimesh fails (the package's own __init__ is bypassed: it is the whole API)."""
    code = BLOCKED.replace("import vkhatch.reference as reference", "import types, importlib.util\n"
                           "spec = importlib.util.find_spec('vkhatch')\n"
                           "root = types.ModuleType('vkhatch'); root.__path__ = list(spec.submodule_search_locations)\n"
                           "sys.modules['vkhatch'] = root\n"
                           "import vkhatch.reference as reference")  # fmt: skip
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    loaded = eval(result.stdout.strip().splitlines()[-1])
    assert "vkhatch.reference.hatching" in loaded and not any(
        m.startswith(("vkhatch.gpu", "vkhatch.passes")) for m in loaded
    )
