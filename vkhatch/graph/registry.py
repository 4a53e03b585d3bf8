"""The pass registry: every `ComputePass` (vkhatch/graph/pass_interface.py) by name.

A pass registers itself with `@register_pass` when its module is imported; importing
`vkhatch.passes` imports every built-in pass. The planner (vkhatch/plan/) asks for passes
by name; the frame graph (vkhatch/graph/frame_graph.py) orders, binds, dispatches and
times them.
"""

from __future__ import annotations

from vkhatch.graph.pass_interface import ComputePass

BUILTIN_MODULES = ("vkhatch.passes.", "vkhatch.graph.")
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


def registered_passes(builtin_only: bool = False) -> dict[str, type[ComputePass]]:
    """Every registered pass by name (the built-in ones are registered by importing
    vkhatch.passes); `builtin_only`: those of vkhatch.passes and the graph's own."""
    if builtin_only:
        return {n: c for n, c in _REGISTRY.items() if c.__module__.startswith(BUILTIN_MODULES)}
    return dict(_REGISTRY)


def pass_class(name: str) -> type[ComputePass]:
    passes = registered_passes()
    if name not in passes:
        raise KeyError(f"no pass named {name!r}; registered: {', '.join(sorted(passes))}")
    return passes[name]


def frame_passes() -> list[type[ComputePass]]:
    """The passes a frame may plan (those with a stage), in stage order."""
    return sorted((c for c in _REGISTRY.values() if c.stage is not None), key=lambda c: c.stage)


def shared_constants() -> dict[str, tuple[str, object, str]]:
    """Every registered pass's `shared_constants` (one definition per name)."""
    constants: dict[str, tuple[str, object, str]] = {}
    for cls in _REGISTRY.values():
        for name, value in cls.shared_constants.items():
            if constants.setdefault(name, value) != value:
                raise ValueError(f"pass {cls.name!r} defines the shared constant {name} differently")
    return constants
