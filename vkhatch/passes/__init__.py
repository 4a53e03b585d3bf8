"""Compute passes, each a `ComputePass` (vkhatch/passes/base.py) registered by name.

The planner (vkhatch/plan.py) asks for passes by name; the graph (vkhatch/graph.py)
orders, binds, dispatches and times them. Registering a pass is all it takes to plug one in.
"""

from __future__ import annotations

import importlib
import pkgutil

from vkhatch.passes.base import ComputePass

_REGISTRY: dict[str, type[ComputePass]] = {}


def register_pass(cls: type[ComputePass]) -> type[ComputePass]:
    """Class decorator: make a pass available to the planner under `cls.name`."""
    existing = _REGISTRY.get(cls.name)
    if existing is not None and existing is not cls:
        raise ValueError(f"a pass named {cls.name!r} is already registered ({existing.__module__})")
    _REGISTRY[cls.name] = cls
    return cls


def unregister_pass(name: str) -> None:
    _REGISTRY.pop(name, None)


def _load_builtin_passes() -> None:
    """Import every module of this package: each registers the passes it defines."""
    for module in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{module.name}")


def registered_passes(builtin_only: bool = False) -> dict[str, type[ComputePass]]:
    """Every registered pass by name; the built-in ones (this package's modules) load first."""
    _load_builtin_passes()

    if builtin_only:
        return {n: c for n, c in _REGISTRY.items() if c.__module__.startswith("vkhatch.passes.")}
    return dict(_REGISTRY)


def pass_class(name: str) -> type[ComputePass]:
    passes = registered_passes()
    if name not in passes:
        raise KeyError(f"no pass named {name!r}; registered: {', '.join(sorted(passes))}")
    return passes[name]
