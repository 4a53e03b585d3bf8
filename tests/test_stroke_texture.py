"""Prioritized stroke textures: layout, gap rule, stroke width, tone and nesting (no Vulkan)."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from vkhatch.textures import StrokeTexture, make_stroke_texture
from vkhatch.textures import stroke_texture as st

S_GRID = np.linspace(0.0, 1.0, 101)


@pytest.fixture(scope="module")
def tex() -> StrokeTexture:
    return make_stroke_texture()


@pytest.fixture(scope="module")
def builder() -> st._Builder:
    """The generator's internals for the default texture: per-level stroke ids."""
    b = st._Builder(256, 4, 2.0, 0, 0.45, weigh_ink=True)
    b.build()
    return b


def components(level: np.ndarray) -> list[np.ndarray]:
    """8-connected components of the stroke texels (alpha > 0), wrapping at the edges (BFS).

    Returns one ``(k, 2)`` array of ``(row, col)`` per component.
    """
    stroke = level[..., 3] > 0
    size = stroke.shape[0]
    seen = np.zeros_like(stroke)
    out = []
    for r0, c0 in zip(*np.nonzero(stroke), strict=True):
        if seen[r0, c0]:
            continue
        seen[r0, c0] = True
        queue = deque([(int(r0), int(c0))])
        texels = []
        while queue:
            r, c = queue.popleft()
            texels.append((r, c))
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = (r + dr) % size, (c + dc) % size
                    if stroke[rr, cc] and not seen[rr, cc]:
                        seen[rr, cc] = True
                        queue.append((rr, cc))
        out.append(np.array(texels))
    return out


_COMPONENTS: dict[tuple[int, int], list[np.ndarray]] = {}


def cached_components(texture: StrokeTexture, lv: int) -> list[np.ndarray]:
    key = (id(texture), lv)
    if key not in _COMPONENTS:
        _COMPONENTS[key] = components(texture.levels[lv])
    return _COMPONENTS[key]


def column_runs(comp: np.ndarray, size: int) -> dict[int, list[int]]:
    """Per column of a component, the lengths of its vertical runs (cyclic in the row)."""
    runs: dict[int, list[int]] = {}
    for col in np.unique(comp[:, 1]):
        rows = np.zeros(size, bool)
        rows[comp[comp[:, 1] == col, 0]] = True
        if rows.all():
            runs[int(col)] = [size]
            continue
        rows = np.roll(rows, -int(np.argmin(rows)))  # start on an empty row: no run wraps
        edges = np.diff(np.concatenate(([0], rows.astype(np.int8), [0])))
        runs[int(col)] = list(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1))
    return runs


def coverage_curves(texture: StrokeTexture) -> np.ndarray:
    return np.array([[texture.coverage(lv, s) for s in S_GRID] for lv in range(len(texture.levels))])


# -- determinism, shapes, layout -----------------------------------------------------------------


def test_deterministic_per_seed():
    args = {"size": 128, "n_levels": 3}
    a = make_stroke_texture(seed=7, **args)
    st._make_cached.cache_clear()
    b = make_stroke_texture(seed=7, **args)
    assert a is not b
    for la, lb in zip(a.levels, b.levels, strict=True):
        np.testing.assert_array_equal(la, lb)
    c = make_stroke_texture(seed=8, **args)
    assert not np.array_equal(a.levels[0], c.levels[0])
    assert make_stroke_texture(seed=7, **args) is b  # cached: textures are immutable


def test_shapes_dtypes_and_fields(tex: StrokeTexture):
    assert tex.size == 256 and tex.seed == 0 and tex.stroke_width == 2.0
    assert len(tex.levels) == 4
    for lv, level in enumerate(tex.levels):
        assert level.shape == (256 >> lv, 256 >> lv, 4)
        assert level.dtype == np.uint8
        assert not level.flags.writeable


def test_texel_values(tex: StrokeTexture):
    for level in tex.levels:
        alpha = level[..., 3]
        empty = level[alpha == 0]
        assert (empty == [255, 255, 255, 0]).all()
        ink = level[alpha > 0]
        assert ink.shape[0] > 0
        assert (ink[:, 0] == ink[:, 1]).all() and (ink[:, 1] == ink[:, 2]).all()
        assert ink[:, 0].max() <= st.INK_RANGE[1] and ink[:, 3].min() >= 1
    # Thresholds spread over (0, 1]: every sixteenth of the range holds strokes at level 0.
    alphas = tex.levels[0][..., 3]
    counts, _ = np.histogram(alphas[alphas > 0], bins=16, range=(0.5, 255.5))
    assert (counts > 0).all()


# -- one stroke per component, gap rule, width -----------------------------------------------------


def test_each_component_has_one_alpha_and_one_ink(tex: StrokeTexture):
    for lv, level in enumerate(tex.levels):
        comps = cached_components(tex, lv)
        assert len(comps) > 5
        for comp in comps:
            texels = level[comp[:, 0], comp[:, 1]]
            assert np.unique(texels[:, 3]).size == 1
            assert np.unique(texels[:, 0]).size == 1


def test_gap_rule_exact_with_stroke_ids(builder: st._Builder):
    """No two strokes touch, even diagonally (a one-texel gap), at any level, wrapping."""
    for ids in builder.ids:
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                other = np.roll(ids, (dr, dc), axis=(0, 1))
                touching = (ids >= 0) & (other >= 0)
                assert (ids[touching] == other[touching]).all()
    # The builder is what make_stroke_texture packs.
    levels = make_stroke_texture().levels
    for alpha, level in zip(builder.alpha, levels, strict=True):
        np.testing.assert_array_equal(alpha, level[..., 3])


def test_gap_rule_in_the_texture(tex: StrokeTexture):
    """Two merged strokes would show as a column with two runs or a run too long, or a too-long component."""
    for lv in range(len(tex.levels)):
        size = tex.size >> lv
        for comp in cached_components(tex, lv):
            runs = column_runs(comp, size)
            assert all(len(r) == 1 and r[0] == 2 for r in runs.values())
            assert len(runs) <= math.ceil(st.MAX_LENGTH * size) + 1


def test_small_levels_touch_to_reach_their_tone():
    """A 16-texel coarsest level (the default's) jams under the gap rule short of its target
    tone; its strokes may then touch there, and it reaches the target, while every finer
    level keeps the one-texel gap."""

    def build(touch_small: bool) -> st._Builder:
        b = st._Builder(256, 5, 2.0, 0, 0.48, weigh_ink=True, touch_small=touch_small)
        b.build()
        return b

    def tone(b: st._Builder, lv: int) -> float:
        return b.band_tone[lv].sum() / (b.max_coverage * b.mean_darkening * b.sizes[lv] ** 2)

    assert tone(build(False), 4) < 0.92  # the gap rule alone leaves the 16-texel level light
    b = build(True)
    assert b.sizes[4] == st.DENSE_FROM and abs(tone(b, 4) - 1.0) <= 0.03
    for ids in b.ids[:4]:
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                other = np.roll(ids, (dr, dc), axis=(0, 1))
                touching = (ids >= 0) & (other >= 0)
                assert (ids[touching] == other[touching]).all()
    np.testing.assert_array_equal(b.alpha[4], make_stroke_texture(256, 5, 2.0, 0, 0.48).levels[4][..., 3])


@pytest.mark.parametrize(
    ("size", "n_levels", "width"),
    [(256, 4, 2.0), (128, 3, 3.0), (128, 3, 1.0), (64, 2, 1.6)],
)
def test_stroke_width_in_texels_is_the_same_at_every_level(tex: StrokeTexture, size: int, n_levels: int, width: float):
    if (size, n_levels, width) == (tex.size, len(tex.levels), tex.stroke_width):
        texture = tex  # the default texture; its components are cached
    else:
        texture = make_stroke_texture(size=size, n_levels=n_levels, stroke_width=width, max_coverage=0.3)
    for lv in range(n_levels):
        comps = cached_components(texture, lv)
        per_stroke = [np.median([r for rs in column_runs(c, size >> lv).values() for r in rs]) for c in comps]
        assert abs(np.median(per_stroke) - width) <= 0.5, (lv, np.median(per_stroke))


def test_strokes_are_long_and_horizontal(tex: StrokeTexture):
    size = tex.size
    comps = cached_components(tex, 0)
    extent_u = np.array([np.unique(c[:, 1]).size for c in comps]) / size
    extent_v = np.array([np.unique(c[:, 0]).size for c in comps])
    assert np.median(extent_u) > 0.25
    assert extent_u.max() <= st.MAX_LENGTH + 1 / size
    assert np.median(extent_v) <= 6  # 2 texels wide, drifting a few texels at most


# -- tone -----------------------------------------------------------------------------------------


def test_coverage_tone_curve(tex: StrokeTexture):
    cov = coverage_curves(tex)
    assert (np.diff(cov, axis=1) <= 0).all()
    assert (cov[:, -1] == 0).all()
    assert (np.abs(cov[:, 0] - 0.45) < 0.05).all(), cov[:, 0]
    assert (np.abs(cov - cov[0]).max(axis=1) < 0.04).all()
    assert (np.abs(cov - 0.45 * st.filtered_share(S_GRID, 2)).max(axis=1) < 0.05).all()


@pytest.mark.parametrize(
    ("size", "n_levels", "seed", "max_coverage"),
    [(256, 4, 1, 0.45), (256, 4, 2, 0.2), (512, 6, 0, 0.35)],  # the last: vkhatch.style's default texture
)
def test_coverage_other_seeds_and_tones(size: int, n_levels: int, seed: int, max_coverage: float):
    texture = make_stroke_texture(size=size, n_levels=n_levels, seed=seed, max_coverage=max_coverage)
    cov = coverage_curves(texture)
    assert (np.abs(cov[:, 0] - max_coverage) < 0.05).all()
    assert (np.abs(cov - cov[0]).max(axis=1) < 0.04).all()
    assert (np.abs(cov - max_coverage * st.filtered_share(S_GRID, 2)).max(axis=1) < 0.05).all()


def test_unreachable_coverage_warns():
    with pytest.warns(RuntimeWarning, match="coverage"):
        make_stroke_texture(size=32, n_levels=1, stroke_width=1.0, max_coverage=0.8)


# -- nesting --------------------------------------------------------------------------------------


def _nested_fraction(fine: np.ndarray, coarse: np.ndarray, half: int) -> float:
    """Fraction of stroke texels of level l+1 (``coarse``) with a same-valued texel of level l (``fine``)
    in the window of the same place: columns 2c..2c+1, rows 2r-half..2r+1+half (wrapping).

    A coarse texel of a ``w``-texel stroke lies up to ``w`` fine texels from the centre line, while the
    fine-level stroke is ``w`` fine texels wide around it, hence the vertical reach ``half``.
    """
    size = fine.shape[0]
    rows, cols = np.nonzero(coarse > 0)
    found = np.zeros(rows.size, bool)
    for dr in range(-half, 2 + half):
        for dc in (0, 1):
            found |= fine[(2 * rows + dr) % size, (2 * cols + dc) % size] == coarse[rows, cols]
    return float(found.mean())


def test_nesting_thresholds(tex: StrokeTexture):
    """Every stroke of level l+1 is in level l, at the same place with the same threshold (and ink)."""
    half = math.ceil(tex.stroke_width / 2)
    for lv in range(len(tex.levels) - 1):
        fine, coarse = tex.levels[lv], tex.levels[lv + 1]
        assert _nested_fraction(fine[..., 3], coarse[..., 3], half) > 0.9
        # Same with alpha and ink packed together.
        key_f = fine[..., 3].astype(np.int32) * 256 + fine[..., 0]
        key_c = coarse[..., 3].astype(np.int32) * 256 + coarse[..., 0]
        key_c[coarse[..., 3] == 0] = 0
        assert _nested_fraction(key_f, key_c, half) > 0.9


def test_nesting_exact_with_stroke_ids(builder: st._Builder):
    for lv in range(builder.n_levels - 1):
        fine, coarse = builder.ids[lv] + 1, builder.ids[lv + 1] + 1
        assert _nested_fraction(fine, coarse, 1) == 1.0
        # A level holds its coarser levels' strokes: ids only ever get added going finer.
        assert set(np.unique(coarse)) <= set(np.unique(fine))


# -- arguments ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"size": 100}, "size"),
        ({"size": 8, "n_levels": 1}, "size"),
        ({"size": 256.0}, "size"),
        ({"n_levels": 0}, "n_levels"),
        ({"size": 64, "n_levels": 4}, "n_levels"),
        ({"stroke_width": 0.0}, "stroke_width"),
        ({"stroke_width": -1.0}, "stroke_width"),
        ({"stroke_width": 20.0}, "stroke_width"),
        ({"stroke_width": float("nan")}, "stroke_width"),
        ({"max_coverage": 0.0}, "max_coverage"),
        ({"max_coverage": 0.9}, "max_coverage"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
    ],
)
def test_bad_arguments(kwargs: dict, name: str):
    with pytest.raises(ValueError, match=name) as info:
        make_stroke_texture(**kwargs)
    assert "\n" not in str(info.value)
