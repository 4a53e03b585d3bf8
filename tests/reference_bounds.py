"""How a GPU pass is held to its float64 twin (tests/test_reference.py, tests/test_lookup.py).

Exact filter: a pixel may differ from the twin's picture by more than one 8-bit level only
where one of the comparisons the shader makes (intensity or highlight against a threshold
or an interval end, stencil against 0.99) is decided by less than EPSILON, since float32
and float64 rounding may decide it differently there. Those pixels are excused as ties,
but boundedly:

- at most MAX_TIES of the pixels may be near a decision (the cases here need at most
  0.55 %: the icosphere in pencil shades of its base colour);
- at most MAX_OFF of the pixels may differ by more than one level at all (none do on the
  stored scenes).

So a twin whose decision margins are all zero, or whose picture is wrong everywhere,
cannot pass by excusing every pixel; tests/test_broken_twin.py runs these tests with such
twins and expects them to fail.
"""

from __future__ import annotations

import numpy as np

EPSILON = 1e-4  # float32 shader vs float64 reference: decisions closer than this may flip
MAX_TIES = 0.02
MAX_OFF = 0.005


def differing(picture: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels more than one 8-bit level from the twin's float picture in any channel."""
    expected = np.round(reference * 255).astype(np.int16)
    return np.abs(picture.astype(np.int16) - expected).max(axis=2) > 1


def check_exact(
    label: str,
    picture: np.ndarray,
    reference: np.ndarray,
    margin: np.ndarray,
    max_ties: float = MAX_TIES,
    max_off: float = MAX_OFF,
) -> None:
    """Assert the exact-filter tolerance above; prints the fractions it measured. A case
    built to sit on a decision (tests/test_hard_cases.py) may excuse more ties (`max_ties`),
    never more differing pixels."""
    off, near = differing(picture, reference), margin < EPSILON
    print(
        f"{label}: {near.mean():.4%} of pixels within {EPSILON:g} of a decision (bound {max_ties:.0%}); "
        f"{off.mean():.4%} differ from the reference (bound {max_off:.1%}), "
        f"{np.mean(off & ~near):.4%} of them away from a decision"
    )
    problems = []
    if off.mean() > max_off:
        problems.append(f"{off.mean():.3%} of pixels differ from the reference (at most {max_off:.1%} may)")
    if near.mean() > max_ties:
        problems.append(f"{near.mean():.3%} of pixels excused as ties (at most {max_ties:.0%} may be)")
    if np.any(off & ~near):
        problems.append(f"{np.count_nonzero(off & ~near)} pixels differ from the reference away from any decision")
    assert not problems, f"{label}: " + "; ".join(problems)


# -- normal maps (the billboard-normals pass, tests/test_billboard.py) -------------------------

ANGLE_TOLERANCE_DEG = 0.1  # rgba16f normals: about 0.03 degrees of rounding
DEPTH_TOLERANCE = 5e-4  # rgba16f depth in units of the drawing's height (at most 0.5 or so: 1.2e-4 rounding)


def normal_angles_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(H, W) angle between the xyz of two normal maps, each normalized (float16 is not unit)."""
    a = a[..., :3].astype(np.float64)
    b = b[..., :3].astype(np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def check_normal_map(
    label: str,
    normal_map: np.ndarray,
    reference: np.ndarray,
    unstable: np.ndarray,
    max_ties: float = MAX_TIES,
    max_off: float = MAX_OFF,
) -> None:
    """A texel may be more than ANGLE_TOLERANCE_DEG or DEPTH_TOLERANCE off the twin only
    where the twin is unstable (a decision within 1e-5 of it: a silhouette, where two
    primitives meet); at most `max_ties` of the texels may be excused, `max_off` may differ."""
    off = (normal_angles_deg(normal_map, reference) > ANGLE_TOLERANCE_DEG) | (
        np.abs(normal_map[..., 3] - reference[..., 3]) > DEPTH_TOLERANCE
    )
    print(
        f"{label}: {unstable.mean():.4%} of texels near a decision (bound {max_ties:.0%}); "
        f"{off.mean():.4%} off the twin (bound {max_off:.1%}), {np.mean(off & ~unstable):.4%} away from a decision"
    )
    problems = []
    if off.mean() > max_off:
        problems.append(f"{off.mean():.3%} of texels differ from the reference (at most {max_off:.1%} may)")
    if unstable.mean() > max_ties:
        problems.append(f"{unstable.mean():.3%} of texels excused as ties (at most {max_ties:.0%} may be)")
    if np.any(off & ~unstable):
        problems.append(f"{np.count_nonzero(off & ~unstable)} texels differ from the reference away from any decision")
    assert not problems, f"{label}: " + "; ".join(problems)
