"""The built-in compute passes, one module per effect; importing this package registers
every one of them (vkhatch/graph/registry.py). A pass is a `ComputePass`
(vkhatch/graph/pass_interface.py): its shader, its declarations and its float64 twin."""

from vkhatch.passes import (  # noqa: F401 - each module registers the passes it defines
    billboard_normals,
    brush,
    hatching,
    lighting,
    lookup,
    outline,
    paper,
    resolve,
)
