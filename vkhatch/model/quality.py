"""Quality presets: named points of the accuracy-vs-time front (tools/accuracy.py,
docs/accuracy.md). Each sets the supersampling of the G-buffer and passes, the stroke
filter and the threshold antialiasing; `Renderer(quality=...)`, `render(quality=...)`,
`vkhatch render --quality` and the style-file key `quality` take them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from vkhatch.checks import choice
from vkhatch.model.style import MESH_UV_MODES, HatchingStyle


@dataclass(frozen=True)
class Quality:
    supersample: int  # per side: the passes run at this many times the size, then resolve
    filter: str  # the style's stroke filter
    antialias: str  # the style's threshold antialiasing
    shadow_map: int = 2048  # texels per side of each shadow-map layer (vkhatch/model/shadows.py)
    shadow_kernel: int = 1  # percentage-closer filter radius r: (2r+1)^2 taps


# Chosen from the front of tools/accuracy.py's study (docs/accuracy.md): draft is its
# fastest trilinear point; default is the renderer's own default (the exact filter the twin
# holds to every pixel); high its 2x2 knee; reference the most accurate GPU configuration
# (not the float64 twin). Since the
# thresholding pass thresholds the two levels around the level of detail each on its own
# (tone fidelity), the smooth step, which thresholds one blended sample, measures less
# accurate than the hard step at every supersampling: no preset uses it.
QUALITIES = {
    "draft": Quality(supersample=1, filter="hardware", antialias="none", shadow_map=1024, shadow_kernel=0),
    "default": Quality(supersample=1, filter="exact", antialias="none", shadow_map=2048, shadow_kernel=1),
    "high": Quality(supersample=2, filter="hardware", antialias="none", shadow_map=2048, shadow_kernel=1),
    "reference": Quality(supersample=4, filter="exact", antialias="none", shadow_map=4096, shadow_kernel=2),
}


def quality_preset(name: object) -> Quality:
    """The preset of that name; anything else is a one-line InputError."""
    return QUALITIES[choice("quality", name, tuple(QUALITIES))]


def apply_quality(style: HatchingStyle, name: str | None) -> HatchingStyle:
    """The style with the preset's filter and antialiasing (lookup styles filter by hand and
    keep theirs: they take only the supersampling; box and triplanar keep the hard step)."""
    if name is None:
        return style
    preset = quality_preset(name)
    if style.hatching.scheme == "lookup":
        return dataclasses.replace(style, quality=name)
    # The smooth step reads the mesh UVs' derivatives: box and triplanar keep the hard step.
    antialias = preset.antialias if style.uv in MESH_UV_MODES else "none"
    return dataclasses.replace(style, filter=preset.filter, antialias=antialias, quality=name)
