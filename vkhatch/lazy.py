"""Modules imported on first use. `import vkhatch` and a render of the built-in teapot need
no mesh library: trimesh (with scipy and networkx behind it) costs more to import than the
rest of vkhatch, so the modules that read files and build meshes bind it lazily."""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType


def lazy_module(name: str) -> ModuleType:
    """`name` as a module object that is imported when one of its attributes is first read
    (the standard library's LazyLoader); the module itself if it is already imported."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None:
        raise ImportError(f"No module named {name!r}", name=name)
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    loader.exec_module(module)
    return module
