"""The GPU-vs-reference tests can fail: run two of them (one thresholding, one stroke-lookup
case) in a subprocess with a deliberately broken float64 twin patched in, and expect both to
fail with the bound that catches it. A run with the plugin but an intact twin passes, so the
failures are the twins' doing. Compare tests/test_gpu.py, which proves the validation canary.
"""

from __future__ import annotations

from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent

# Loaded with -p before the test modules import the twins, so their `from ... import hatch`
# gets the broken one. BROKEN_TWIN picks the breakage.
PLUGIN = """
import dataclasses
import os

import numpy as np

import vkhatch.reference.hatching as hatching
import vkhatch.reference.lookup as lookup
from vkhatch.model.style import HatchingStyle

KIND = os.environ["BROKEN_TWIN"]


def shifted(style):
    apps = tuple(dataclasses.replace(a, start=a.start + 0.02) for a in style.applications)
    return dataclasses.replace(style, applications=apps)


def broken(twin):
    def run(*args, **kwargs):
        if KIND == "shifted_threshold":  # every threshold start + t (end - start) moves up
            args = [shifted(a) if isinstance(a, HatchingStyle) else a for a in args]
        picture, intensity, margin = twin(*args, **kwargs)
        if KIND in ("zero_margins", "halved"):  # every pixel looks like a tie
            margin = np.zeros_like(margin)
        if KIND == "halved":
            picture = picture * 0.5
        return picture, intensity, margin

    return run


hatching.hatch = broken(hatching.hatch)
lookup.lookup_hatch = broken(lookup.lookup_hatch)
"""

CASES = "exact-teapot_side-hatch or ink-teapot_side-x"  # light and dark strokes, both schemes

TWINS = [
    ("intact", None),
    ("zero_margins", "*pixels excused as ties (at most 2% may be)*"),
    ("halved", "*pixels differ from the reference (at most 0.5% may)*"),
    ("shifted_threshold", "*pixels differ from the reference away from any decision*"),
]


@pytest.mark.parametrize("twin, message", TWINS, ids=[t for t, _ in TWINS])
def test_a_broken_twin_fails_the_reference_tests(pytester, monkeypatch, twin, message):
    pytester.makepyfile(broken_twin=PLUGIN)
    monkeypatch.setenv("BROKEN_TWIN", twin)
    monkeypatch.setenv("PYTHONPATH", str(ROOT))  # this checkout's vkhatch, whatever is installed
    result = pytester.runpytest_subprocess(
        str(TESTS / "test_reference.py"), str(TESTS / "test_lookup.py"),
        "-p", "broken_twin", "-p", "no:cacheprovider", "-q", "-k", CASES,
    )  # fmt: skip
    if message is None:
        result.assert_outcomes(passed=2)
        return
    result.assert_outcomes(failed=2)
    result.stdout.fnmatch_lines([f"*teapot_side/hatch/exact: {message}", f"*teapot_side/ink: {message}"])


# The billboard-normals pass (tests/test_billboard.py) against broken twins of its own.
BILLBOARD_PLUGIN = """
import os

import numpy as np

import vkhatch.reference.billboard as billboard

KIND = os.environ["BROKEN_TWIN"]

if KIND == "ellipsoid_normal":  # the gradient q / e instead of q / e^2: wrong off a sphere
    ellipsoid = billboard._ellipsoid

    def broken_ellipsoid(best, o, d, e, centre=(0.0, 0.0, 0.0), keep=None):
        inner = billboard._Best(best.s.shape)
        ellipsoid(inner, o, d, e, centre, keep)
        q = o + np.where(np.isfinite(inner.s), inner.s, 0.0)[..., None] * d
        best.offer(inner.s, np.isfinite(inner.s), (q - np.asarray(centre)) / e)

    billboard.SHAPES["ellipsoid"] = broken_ellipsoid
if KIND == "farthest":  # the far side wins
    offer = billboard._Best.offer

    def far_offer(self, s, valid, normal):
        offer(self, -s, valid, -normal)

    billboard._Best.offer = far_offer
if KIND == "all_unstable":  # every texel excused
    billboard.unstable_texels = lambda primitives, width, height, angle_deg, step=1e-5: np.ones((height, width), bool)
"""

BILLBOARD_TWINS = [
    ("intact", None),
    ("ellipsoid_normal", "*texels differ from the reference away from any decision*"),
    ("farthest", "*texels differ from the reference (at most 0.5% may)*"),
    ("all_unstable", "*texels excused as ties (at most 2% may be)*"),
]


@pytest.mark.parametrize("twin, message", BILLBOARD_TWINS, ids=[t for t, _ in BILLBOARD_TWINS])
def test_a_broken_billboard_twin_fails_the_normals_test(pytester, monkeypatch, twin, message):
    pytester.makepyfile(broken_billboard=BILLBOARD_PLUGIN)
    monkeypatch.setenv("BROKEN_TWIN", twin)
    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    result = pytester.runpytest_subprocess(
        str(TESTS / "test_billboard.py"), "-p", "broken_billboard", "-p", "no:cacheprovider", "-q",
        "-k", "test_the_normals_pass_matches_its_twin and mixed",
    )  # fmt: skip
    if message is None:
        result.assert_outcomes(passed=1)
        return
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([f"*mixed: {message}"])


# The cast shadows (tests/test_shadows.py) against broken ray-casting twins.
SHADOW_PLUGIN = """
import os

import numpy as np

import vkhatch.reference.shadows as shadows

KIND = os.environ["BROKEN_TWIN"]
cast = shadows.visibility

if KIND == "turned":  # the rays go toward a light turned by 20 degrees about the vertical
    import dataclasses
    import math

    def turned(points, light, triangles, offset):
        x, y, z = light.direction
        c, s = math.cos(math.radians(20.0)), math.sin(math.radians(20.0))
        return cast(points, dataclasses.replace(light, direction=(c * x + s * z, y, c * z - s * x)), triangles, offset)

    shadows.visibility = turned
if KIND == "every_other":  # every other point in shadow: all of them next to a shadow edge
    def every_other(points, light, triangles, offset):
        seen = cast(points, light, triangles, offset)
        seen[::2] = 0.0
        return seen

    shadows.visibility = every_other
"""

SHADOW_TWINS = [
    ("intact", None),
    ("turned", "*pixels differ from the ray-cast twin by more than 0.002 away from edges*"),
    ("every_other", "*pixels excused near shadow edges*"),
]


@pytest.mark.parametrize("twin, message", SHADOW_TWINS, ids=[t for t, _ in SHADOW_TWINS])
def test_a_broken_shadow_twin_fails_the_shadow_test(pytester, monkeypatch, twin, message):
    pytester.makepyfile(broken_shadows=SHADOW_PLUGIN)
    monkeypatch.setenv("BROKEN_TWIN", twin)
    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    result = pytester.runpytest_subprocess(
        str(TESTS / "test_shadows.py"), "-p", "broken_shadows", "-p", "no:cacheprovider", "-q",
        "-k", "test_shadows_match_the_ray_cast_twin",
    )  # fmt: skip
    if message is None:
        result.assert_outcomes(passed=1)
        return
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([message])
