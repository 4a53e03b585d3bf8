"""The GPU-vs-reference tests can fail: call the real tests (a thresholding and a stroke-lookup
case of tests/test_reference.py and tests/test_lookup.py, the billboard normals of
tests/test_billboard.py, the cast shadows of tests/test_shadows.py) in this process with a
deliberately broken float64 twin patched in where they read it, and expect each to fail with
the bound that catches it. The intact twin passes, so the failures are the twins' doing.
Compare tests/test_gpu.py, which proves the validation canary.
"""

from __future__ import annotations

import dataclasses
import math
from fnmatch import fnmatch

import numpy as np
import pytest
import test_billboard as billboard_tests
import test_lookup as lookup_tests
import test_reference as reference_tests
import test_shadows as shadow_tests

import vkhatch.reference.billboard as billboard
import vkhatch.reference.hatching as hatching
import vkhatch.reference.lookup as lookup
import vkhatch.reference.shadows as shadows
from vkhatch.model.style import HatchingStyle

TEST_MODULES = (reference_tests, lookup_tests, billboard_tests, shadow_tests)


def patch_twin(monkeypatch, module, name: str, replacement) -> None:
    """Put `replacement` wherever the tests read `module.name`: in the module, and in every test
    module that imported the name itself."""
    original = getattr(module, name)
    monkeypatch.setattr(module, name, replacement)
    for tests in TEST_MODULES:
        if getattr(tests, name, None) is original:
            monkeypatch.setattr(tests, name, replacement)


def fails_with(pattern: str, test, *args) -> None:
    """Run `test(*args)` and expect it to fail with an assertion whose message matches the
    fnmatch `pattern`."""
    with pytest.raises(AssertionError) as failure:
        test(*args)
    assert fnmatch(str(failure.value), pattern), str(failure.value)


# -- the thresholding and stroke-lookup passes -----------------------------------------------


def shifted(style: HatchingStyle) -> HatchingStyle:
    apps = tuple(dataclasses.replace(a, start=a.start + 0.02) for a in style.applications)
    return dataclasses.replace(style, applications=apps)


def broken(twin, kind: str):
    def run(*args, **kwargs):
        if kind == "shifted_threshold":  # every threshold start + t (end - start) moves up
            args = [shifted(a) if isinstance(a, HatchingStyle) else a for a in args]
        picture, intensity, margin = twin(*args, **kwargs)
        if kind in ("zero_margins", "halved"):  # every pixel looks like a tie
            margin = np.zeros_like(margin)
        if kind == "halved":
            picture = picture * 0.5
        return picture, intensity, margin

    return run


# Light and dark strokes, both schemes: exact-teapot_side-hatch and ink-teapot_side-x.
(HATCH_CASE,) = [case for case in reference_tests.CASES if case == ("teapot_side", "hatch")]
(LOOKUP_CASE,) = [c for c in lookup_tests.LOOKUP_CASES if c[0] == "ink" and c[1].name == "teapot_side" and c[2]]

TWINS = [
    ("intact", None),
    ("zero_margins", "*pixels excused as ties (at most 2% may be)*"),
    ("halved", "*pixels differ from the reference (at most 0.5% may)*"),
    ("shifted_threshold", "*pixels differ from the reference away from any decision*"),
]


@pytest.mark.parametrize("twin, message", TWINS, ids=[t for t, _ in TWINS])
def test_a_broken_twin_fails_the_reference_tests(gpu, monkeypatch, twin, message):
    if twin != "intact":
        patch_twin(monkeypatch, hatching, "hatch", broken(hatching.hatch, twin))
        patch_twin(monkeypatch, lookup, "lookup_hatch", broken(lookup.lookup_hatch, twin))
    hatch_test = reference_tests.test_gpu_matches_reference
    lookup_test = lookup_tests.test_lookup_pass_matches_reference
    if message is None:
        hatch_test(gpu, *HATCH_CASE, "exact")
        lookup_test(gpu, *LOOKUP_CASE)
        return
    fails_with(f"*teapot_side/hatch/exact: {message}", hatch_test, gpu, *HATCH_CASE, "exact")
    fails_with(f"*teapot_side/ink: {message}", lookup_test, gpu, *LOOKUP_CASE)


# -- the billboard-normals pass (tests/test_billboard.py) ----------------------------------------


def break_billboard_twin(monkeypatch, kind: str) -> None:
    if kind == "ellipsoid_normal":  # the gradient q / e instead of q / e^2: wrong off a sphere
        ellipsoid = billboard._ellipsoid

        def broken_ellipsoid(best, o, d, e, centre=(0.0, 0.0, 0.0), keep=None):
            inner = billboard._Best(best.s.shape)
            ellipsoid(inner, o, d, e, centre, keep)
            q = o + np.where(np.isfinite(inner.s), inner.s, 0.0)[..., None] * d
            best.offer(inner.s, np.isfinite(inner.s), (q - np.asarray(centre)) / e)

        monkeypatch.setitem(billboard.SHAPES, "ellipsoid", broken_ellipsoid)
    if kind == "farthest":  # the far side wins
        offer = billboard._Best.offer

        def far_offer(self, s, valid, normal):
            offer(self, -s, valid, -normal)

        monkeypatch.setattr(billboard._Best, "offer", far_offer)
    if kind == "all_unstable":  # every texel excused
        every_texel = lambda primitives, width, height, angle_deg, step=1e-5: np.ones((height, width), bool)  # noqa: E731
        patch_twin(monkeypatch, billboard, "unstable_texels", every_texel)


BILLBOARD_TWINS = [
    ("intact", None),
    ("ellipsoid_normal", "*texels differ from the reference away from any decision*"),
    ("farthest", "*texels differ from the reference (at most 0.5% may)*"),
    ("all_unstable", "*texels excused as ties (at most 2% may be)*"),
]


@pytest.mark.parametrize("twin, message", BILLBOARD_TWINS, ids=[t for t, _ in BILLBOARD_TWINS])
def test_a_broken_billboard_twin_fails_the_normals_test(gpu, monkeypatch, twin, message):
    break_billboard_twin(monkeypatch, twin)
    test = billboard_tests.test_the_normals_pass_matches_its_twin
    if message is None:
        test(gpu, "mixed")
        return
    fails_with(f"*mixed: {message}", test, gpu, "mixed")


# -- the cast shadows (tests/test_shadows.py) against broken ray-casting twins ----------------


def break_shadow_twin(monkeypatch, kind: str) -> None:
    cast = shadows.visibility
    if kind == "turned":  # the rays go toward a light turned by 20 degrees about the vertical

        def turned(points, light, triangles, offset):
            x, y, z = light.direction
            c, s = math.cos(math.radians(20.0)), math.sin(math.radians(20.0))
            light = dataclasses.replace(light, direction=(c * x + s * z, y, c * z - s * x))
            return cast(points, light, triangles, offset)

        patch_twin(monkeypatch, shadows, "visibility", turned)
    if kind == "every_other":  # every other point in shadow: all of them next to a shadow edge

        def every_other(points, light, triangles, offset):
            seen = cast(points, light, triangles, offset)
            seen[::2] = 0.0
            return seen

        patch_twin(monkeypatch, shadows, "visibility", every_other)


SHADOW_TWINS = [
    ("intact", None),
    ("turned", "*pixels differ from the ray-cast twin by more than 0.002 away from edges*"),
    ("every_other", "*pixels excused near shadow edges*"),
]


@pytest.fixture(scope="module")
def meshes():
    return shadow_tests.box_meshes()


@pytest.mark.parametrize("twin, message", SHADOW_TWINS, ids=[t for t, _ in SHADOW_TWINS])
def test_a_broken_shadow_twin_fails_the_shadow_test(gpu, meshes, monkeypatch, twin, message):
    break_shadow_twin(monkeypatch, twin)
    test = shadow_tests.test_shadows_match_the_ray_cast_twin
    if message is None:
        test(gpu, meshes)
        return
    fails_with(message, test, gpu, meshes)
