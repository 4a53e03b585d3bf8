"""The stroke filters and threshold antialiasing held to their float64 twins
(vkhatch/reference/sampling.py, vkhatch/reference/hatching.py), on the stored G-buffers.

Tolerance as for the exact filter (tests/reference_bounds.py): every pixel within one 8-bit
level of the twin except pixels within EPSILON of a decision, boundedly. The nearest-texel
filter makes one more decision, which texel a pixel reads: float32 and float64 may pick
neighbouring texels where the UV lies within rounding of a texel edge, so up to
NEAREST_MAX_EDGE of the pixels may differ away from a threshold decision.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from reference_bounds import MAX_OFF, check_exact, differing
from test_reference import gpu_and_reference

from vkhatch.errors import InputError
from vkhatch.model.style import ANTIALIAS, FILTERS, HatchingStyle

NEAREST_MAX_EDGE = 0.001
CASES = [
    ("teapot", "hatch", "nearest", "none"),
    ("teapot", "hatch", "bilinear", "none"),
    ("teapot", "hatch", "aniso", "none"),
    ("teapot", "hatch", "exact", "smooth"),
    ("teapot", "hatch", "aniso", "smooth"),
    ("teapot", "hatch", "nearest", "smooth"),
    ("teapot_side", "highlights", "aniso", "smooth"),
    ("teapot_side", "highlights", "bilinear", "none"),
]


def apart(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels of two uint8 pictures more than one level apart."""
    return float(np.mean(np.abs(a.astype(np.int16) - b).max(axis=2) > 1))


@pytest.mark.parametrize("scene_name, style_name, filter_name, antialias", CASES, ids=["-".join(c) for c in CASES])
def test_filters_match_their_twins(gpu, scene_name, style_name, filter_name, antialias):
    from snapshot_scenes import SNAPSHOT_STYLES

    style = dataclasses.replace(SNAPSHOT_STYLES[scene_name][style_name], filter=filter_name, antialias=antialias)
    picture, reference, _, margin = gpu_and_reference(gpu, scene_name, style)
    label = f"{scene_name}/{style_name}/{filter_name}/{antialias}"
    if filter_name == "nearest":
        off = differing(picture, reference)
        away = off & ~(margin < 1e-4)
        print(f"{label}: {off.mean():.4%} differ, {away.mean():.4%} away from a threshold decision")
        assert off.mean() <= MAX_OFF and away.mean() <= NEAREST_MAX_EDGE
    else:
        check_exact(label, picture, reference, margin)


def test_filters_and_antialiasing_change_the_picture(gpu):
    """Each variant really runs: no two filters draw the teapot alike, nor the ramp as the step."""
    from snapshot_scenes import SNAPSHOT_STYLES

    base = SNAPSHOT_STYLES["teapot"]["hatch"]
    pictures = {}
    for name in ("nearest", "bilinear", "exact", "aniso"):
        pictures[name] = gpu_and_reference(gpu, "teapot", dataclasses.replace(base, filter=name))[0]
    names = list(pictures)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert apart(pictures[a], pictures[b]) > 0.001, (a, b)
    smooth = gpu_and_reference(gpu, "teapot", dataclasses.replace(base, antialias="smooth"))[0]
    print(f"smooth vs hard step: {apart(smooth, pictures['exact']):.2%} of pixels differ")
    assert apart(smooth, pictures["exact"]) > 0.01


def test_bad_filter_and_antialias_values_are_one_line_errors():
    assert "aniso" in FILTERS and ANTIALIAS == ("none", "smooth")
    for field, value in (("filter", "cubic"), ("antialias", "msaa"), ("antialias", True)):
        with pytest.raises(InputError, match=field) as info:
            HatchingStyle(**{field: value})
        assert "\n" not in str(info.value)
    with pytest.raises(InputError, match="threshold scheme"):
        HatchingStyle(scheme="lookup", filter="aniso")
    with pytest.raises(InputError, match="threshold scheme"):
        HatchingStyle(scheme="lookup", antialias="smooth")


@pytest.mark.parametrize("broken", ["fewer taps", "wider ramp", "nearest as bilinear"])
def test_a_broken_twin_is_caught(gpu, monkeypatch, broken):
    """The comparison can fail: a twin with fewer aniso taps, a ramp twice as wide, or the
    nearest filter read bilinearly disagrees with the GPU beyond the bounds."""
    from snapshot_scenes import SNAPSHOT_STYLES

    import vkhatch.reference.hatching as twin
    import vkhatch.reference.sampling as sampling

    base = SNAPSHOT_STYLES["teapot"]["hatch"]
    if broken == "fewer taps":
        monkeypatch.setattr(twin, "MAX_ANISO_TAPS", 2)
        style = dataclasses.replace(base, filter="aniso")
    elif broken == "wider ramp":
        weight = twin.stroke_weight
        monkeypatch.setattr(twin, "stroke_weight", lambda x, width: weight(x, 2.0 * width))
        style = dataclasses.replace(base, antialias="smooth")
    else:
        monkeypatch.setattr(sampling, "nearest_texel", sampling.bilinear_level)
        style = dataclasses.replace(base, filter="nearest")
    picture, reference, _, margin = gpu_and_reference(gpu, "teapot", style)
    with pytest.raises(AssertionError):
        check_exact(f"broken twin: {broken}", picture, reference, margin)
