"""Stroke-lookup textures: layout, stencil regions and gaps, linear lookups, nesting, tone, indices (no Vulkan)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_stroke_texture import _nested_fraction

from vkhatch.textures import StrokeLookupTexture, make_stroke_lookup_texture, make_stroke_texture
from vkhatch.textures import stroke_lookup as sl
from vkhatch.textures import stroke_texture as st

S_GRID = np.linspace(0.0, 1.0, 101)
#: Decoding tolerance for float32 lookups.
EPS = 1e-5


@pytest.fixture(scope="module")
def tex() -> StrokeLookupTexture:
    return make_stroke_lookup_texture(kinds=5)


def decode(level: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lookups (s, t) of a level, as the shader decodes them, in float64."""
    lookup = (level[..., :2].astype(np.float64) - 0.25) * 2
    return lookup[..., 0], lookup[..., 1]


def label(mask: np.ndarray) -> np.ndarray:
    """8-connected components of ``mask``, wrapping at the edges: a label per texel (-1 outside).

    Union-find by hooking roots to the smaller root along every 8-neighbour pair, with path halving.
    """
    idx = np.arange(mask.size).reshape(mask.shape)
    a, b = [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        other = np.roll(idx, (-dr, -dc), axis=(0, 1))  # other[r, c] = idx[r + dr, c + dc]
        both = mask & np.roll(mask, (-dr, -dc), axis=(0, 1))
        a.append(idx[both])
        b.append(other[both])
    a, b = np.concatenate(a), np.concatenate(b)
    parent = np.arange(mask.size)
    while True:
        while not np.array_equal(parent[parent], parent):
            parent = parent[parent]
        pa, pb = parent[a], parent[b]
        differ = pa != pb
        if not differ.any():
            break
        np.minimum.at(parent, np.maximum(pa, pb)[differ], np.minimum(pa, pb)[differ])
    return np.where(mask, parent[idx], -1)


def test_label_helper():
    mask = np.zeros((8, 8), bool)
    mask[0, 0] = mask[7, 7] = True  # diagonal neighbours across the wrapping corner
    mask[3, 3:6] = True
    mask[5, 2] = True  # two rows below the run: separate
    labels = label(mask)
    assert labels[0, 0] == labels[7, 7] and np.unique(labels[mask]).size == 3


_LABELS: dict[tuple[int, int], np.ndarray] = {}


def regions(texture: StrokeLookupTexture, lv: int) -> np.ndarray:
    key = (id(texture), lv)
    if key not in _LABELS:
        _LABELS[key] = label(texture.levels[lv][..., 3] > 0.5)
    return _LABELS[key]


def per_region_unique(labels: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Number of distinct ``values`` (integers >= -1) in each region (one entry per region)."""
    inside = labels >= 0
    key = labels[inside].astype(np.int64) << 32 | (values[inside].astype(np.int64) + 1)
    return np.unique(np.unique(key) >> 32, return_counts=True)[1]


def coverage_curves(texture: StrokeLookupTexture) -> np.ndarray:
    """texture.coverage(lv, s) over S_GRID for every level (computed once per level)."""
    out = []
    for lv, level in enumerate(texture.levels):
        b = np.sort(level[..., 2][texture.nominal(lv)])
        out.append((b.size - np.searchsorted(b, S_GRID, side="right")) / level[..., 2].size)
        assert out[-1][0] == texture.coverage(lv) and out[-1][50] == texture.coverage(lv, S_GRID[50])
    return np.array(out)


# -- shapes, values, determinism ------------------------------------------------------------------


def test_shapes_dtypes_and_fields(tex: StrokeLookupTexture):
    assert tex.size == 512 and tex.seed == 0 and tex.stroke_width == 2.0 and tex.kinds == 5
    assert len(tex.levels) == len(tex.index_levels) == 6
    for lv, (level, index) in enumerate(zip(tex.levels, tex.index_levels, strict=True)):
        assert level.shape == (512 >> lv, 512 >> lv, 4) and level.dtype == np.float32
        assert index.shape == (512 >> lv, 512 >> lv) and index.dtype == np.uint8
        assert not level.flags.writeable and not index.flags.writeable
        assert level.min() >= 0.0 and level.max() <= 1.0
        assert set(np.unique(level[..., 3])) == {0.0, 1.0}
        outside = level[..., 3] == 0
        assert (level[outside] == 0).all() and (index[outside] == 0).all()
        assert index.max() < tex.kinds


def test_deterministic_and_cached():
    args = {"size": 128, "n_levels": 3, "kinds": 3}
    a = make_stroke_lookup_texture(seed=7, **args)
    assert make_stroke_lookup_texture(seed=7, **args) is a
    sl._make_cached.cache_clear()
    sl._layout_cached.cache_clear()
    b = make_stroke_lookup_texture(seed=7, **args)
    assert a is not b
    for x, y in zip(a.levels + a.index_levels, b.levels + b.index_levels, strict=True):
        np.testing.assert_array_equal(x, y)
    c = make_stroke_lookup_texture(seed=8, **args)
    assert not np.array_equal(a.levels[0], c.levels[0])
    # The layout does not depend on the number of single-stroke kinds.
    d = make_stroke_lookup_texture(seed=7, size=128, n_levels=3, kinds=1)
    for x, y in zip(a.levels, d.levels, strict=True):
        np.testing.assert_array_equal(x, y)
    assert all((index == 0).all() for index in d.index_levels)


def test_builder_defaults_are_the_prioritized_texture():
    """The builder with gap 1 and weighed ink is the prioritized texture's layout, and its
    per-level stroke paths rasterize to exactly its strokes."""
    texture = make_stroke_texture(size=128, n_levels=3, seed=5)
    builder = st._Builder(128, 3, 2.0, 5, 0.45, gap=1, overshoot=st.OVERSHOOT, weigh_ink=True)
    builder.build()
    for lv, level in enumerate(texture.levels):
        np.testing.assert_array_equal(builder.alpha[lv], level[..., 3])
        ids = np.full(level.shape[:2], -1)
        for path in builder.paths(lv):
            rows = (path.top[:, None] + np.arange(path.width)) % level.shape[0]
            ids[rows, np.broadcast_to(path.cols[:, None], rows.shape)] = path.sid
            assert (level[rows, path.cols[:, None], 3] == path.alpha).all()
        np.testing.assert_array_equal(ids, builder.ids[lv])


# -- regions: one stroke each, gap, width -----------------------------------------------------------


@pytest.mark.parametrize("lv", range(6))
def test_each_region_is_one_stroke(tex: StrokeLookupTexture, lv: int):
    """Every 8-connected stencil region (wrapping) holds one threshold and one index, and is one
    stroke of the builder: two strokes merged into one region would mean no stencil-0 texel between them."""
    labels = regions(tex, lv)
    level = tex.levels[lv]
    assert (per_region_unique(labels, np.round(level[..., 2] * 255).astype(np.int32)) == 1).all()
    assert (per_region_unique(labels, tex.index_levels[lv].astype(np.int32)) == 1).all()
    _, sids, _ = sl._layout_cached(tex.size, len(tex.levels), tex.stroke_width, tex.seed, 0.35)
    sid = sids[lv]
    assert ((labels >= 0) == (sid >= 0)).all()
    assert (per_region_unique(labels, sid) == 1).all()  # one stroke per region ...
    assert (per_region_unique(sid, labels) == 1).all()  # ... and one region per stroke
    assert np.unique(labels[labels >= 0]).size > (5 if labels.shape[0] >= 32 else 2)


@pytest.mark.parametrize("lv", range(6))
def test_region_columns_are_band_plus_margins(tex: StrokeLookupTexture, lv: int):
    """In every column of a region: one run of ``width + 2`` stencil texels, ``width`` of them in the
    nominal band (0 <= t <= 1), one margin texel above (t < 0) and one below (t > 1)."""
    labels = regions(tex, lv)
    _, t = decode(tex.levels[lv])
    n = round(tex.stroke_width)
    cols = np.broadcast_to(np.arange(labels.shape[1]), labels.shape)
    inside = labels >= 0
    key = labels[inside].astype(np.int64) * labels.shape[1] + cols[inside]  # one group per (region, column)
    groups, group = np.unique(key, return_inverse=True)
    tv = t[inside]
    assert (np.bincount(group) == n + 2).all()
    assert (np.bincount(group, weights=(tv >= 0) & (tv <= 1)) == n).all()
    assert (np.bincount(group, weights=tv < 0) == 1).all() and (np.bincount(group, weights=tv > 1) == 1).all()
    # One run: n + 1 vertical neighbour pairs of the same region in each (region, column), wrapping.
    pair = (np.roll(labels, -1, axis=0) == labels)[inside]
    assert (np.bincount(group, weights=pair) == n + 1).all()
    assert groups.size > 0


def test_gap_between_regions_exact(tex: StrokeLookupTexture):
    """Two different strokes' regions never touch, even diagonally, wrapping (builder ids)."""
    _, sids, _ = sl._layout_cached(tex.size, len(tex.levels), tex.stroke_width, tex.seed, 0.35)
    for sid in sids:
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                other = np.roll(sid, (dr, dc), axis=(0, 1))
                touching = (sid >= 0) & (other >= 0)
                assert (sid[touching] == other[touching]).all()


# -- linear lookups --------------------------------------------------------------------------------


@pytest.mark.parametrize("lv", [0, 2, 4])
def test_lookups_are_linear(tex: StrokeLookupTexture, lv: int):
    """Within a region, s rises by the same step from column to column (1 / length in texels), t by
    1 / width from row to row; s < 0 in the first column, > 1 in the last; t follows the centre line."""
    labels = regions(tex, lv)
    level = tex.levels[lv]
    s, t = decode(level)
    n = round(tex.stroke_width)
    size = labels.shape[0]
    # Across (down a column): t steps by 1 / n wherever both texels are in the same region.
    below = np.roll(labels, -1, axis=0)
    same = (labels >= 0) & (below == labels)
    dt = np.roll(t, -1, axis=0)[same] - t[same]
    np.testing.assert_allclose(dt, 1.0 / n, atol=EPS)
    # Along (a row): within a region, one step everywhere (unless clipped to [-0.5, 1.5]).
    right = np.roll(labels, -1, axis=1)
    s_right = np.roll(s, -1, axis=1)
    same = (labels >= 0) & (right == labels) & (np.abs(s - 0.5) < 1 - EPS) & (np.abs(s_right - 0.5) < 1 - EPS)
    ds = (s_right - s)[same]
    group = np.unique(labels[same], return_inverse=True)[1]
    lo = np.full(group.max() + 1, np.inf)
    hi = np.full(group.max() + 1, -np.inf)
    np.minimum.at(lo, group, ds)
    np.maximum.at(hi, group, ds)
    assert lo.min() > 0 and (hi - lo).max() < EPS
    # Per region: one column before the start (s < 0) and one after the end (s > 1); s is constant
    # down a column of a region, and the top texel of a column has -1/n <= t < 0 (t follows the centre line).
    inside = labels >= 0
    cols = np.broadcast_to(np.arange(size), labels.shape)[inside]
    lab = labels[inside]
    for sel in (s[inside] < 0, s[inside] > 1):
        per_region = np.unique(np.stack([lab[sel], cols[sel]]), axis=1)[0]
        assert np.array_equal(np.unique(per_region, return_counts=True)[1], np.ones(np.unique(lab).size))
    key = lab.astype(np.int64) * size + cols
    _, group = np.unique(key, return_inverse=True)
    s_lo = np.full(group.max() + 1, np.inf)
    s_hi = np.full(group.max() + 1, -np.inf)
    t_top = np.full(group.max() + 1, np.inf)
    np.minimum.at(s_lo, group, s[inside])
    np.maximum.at(s_hi, group, s[inside])
    np.minimum.at(t_top, group, t[inside])
    assert (s_hi - s_lo).max() < EPS
    assert (t_top >= -1.0 / n - EPS).all() and (t_top < 0).all()


def test_nominal_band_width_in_texels_at_every_level():
    for width in (1.0, 2.0, 3.0):
        texture = make_stroke_lookup_texture(size=128, n_levels=3, stroke_width=width, max_coverage=0.2)
        for lv, level in enumerate(texture.levels):
            s, t = decode(level)
            band = texture.nominal(lv)
            per_col = [band[:, c].sum() for c in range(level.shape[1])]
            # Every column of the band: a multiple of the width (one band per stroke crossing the column).
            assert all(k % round(width) == 0 for k in per_col), (width, lv)
            assert band.any()
            if width >= 2:  # no clipping of t at this width
                assert (t[band] >= 0).all() and (t[band] <= 1).all() and (s[band] >= 0).all()


def bilinear(level: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Bilinear, wrapping lookup at continuous texel positions p = (..., (row, col)), texel centres at +0.5."""
    size = level.shape[0]
    q = p - 0.5
    cell = np.floor(q).astype(np.int64)
    f = q - cell
    r0, c0 = cell[..., 0] % size, cell[..., 1] % size
    r1, c1 = (r0 + 1) % size, (c0 + 1) % size
    fy, fx = f[..., :1], f[..., 1:]
    top = level[r0, c0] * (1 - fx) + level[r0, c1] * fx
    bottom = level[r1, c0] * (1 - fx) + level[r1, c1] * fx
    return top * (1 - fy) + bottom * fy


@pytest.mark.parametrize("lv", [0, 2])
def test_bilinear_filtering_inside_the_band_sees_one_stroke(tex: StrokeLookupTexture, lv: int):
    """A point well inside a stroke's nominal band (here: 0.15 texel inside) filters to stencil 1,
    with the stroke's own threshold and its lookups continued linearly; the margins make this so."""
    level = tex.levels[lv].astype(np.float64)
    s, t = decode(tex.levels[lv])
    n = round(tex.stroke_width)
    band = tex.nominal(lv)
    rows, cols = np.nonzero(band)
    rng = np.random.default_rng(1)
    pick = rng.integers(rows.size, size=20000)
    r, c = rows[pick], cols[pick]
    d = rng.uniform(-0.5, 0.5, (pick.size, 2))
    size = band.shape[0]
    ds = (s[r, (c + 1) % size] - s[r, (c - 1) % size]) / 2
    t_true = t[r, c] + d[:, 0] / n
    s_true = s[r, c] + d[:, 1] * ds
    inside = (t_true > 0.15 / n) & (t_true < 1 - 0.15 / n) & (s_true > 0.15 * ds) & (s_true < 1 - 0.15 * ds)
    assert inside.mean() > 0.5
    sample = bilinear(level, np.stack([r + 0.5 + d[:, 0], c + 0.5 + d[:, 1]], axis=-1)[inside])
    assert (sample[:, 3] > 0.99).all()
    np.testing.assert_allclose(sample[:, 2], level[r[inside], c[inside], 2], atol=EPS)
    np.testing.assert_allclose((sample[:, 1] - 0.25) * 2, t_true[inside], atol=0.05)
    np.testing.assert_allclose((sample[:, 0] - 0.25) * 2, s_true[inside], atol=1e-4)  # s is linear in the column


# -- nesting ---------------------------------------------------------------------------------------


def test_nesting_threshold_and_index(tex: StrokeLookupTexture):
    """Every stroke of level l+1 is on level l at the same place, with the same threshold and index."""
    half = math.ceil(tex.stroke_width / 2) + sl.MARGIN
    for lv in range(len(tex.levels) - 1):
        keys = []
        for level, index in ((tex.levels[lv], tex.index_levels[lv]), (tex.levels[lv + 1], tex.index_levels[lv + 1])):
            key = np.round(level[..., 2].astype(np.float64) * 255).astype(np.int64) * 256 + index + 1
            key[level[..., 3] == 0] = 0
            keys.append(key)
        assert _nested_fraction(keys[0], keys[1], half) > 0.9


def test_nesting_same_normalized_position(tex: StrokeLookupTexture):
    """A stroke's s at a coarse column is the mean of its s at the two fine columns below (same x)."""
    _, sids, _ = sl._layout_cached(tex.size, len(tex.levels), tex.stroke_width, tex.seed, 0.35)
    for lv in range(len(tex.levels) - 1):
        s_fine, _ = decode(tex.levels[lv])
        s_coarse, _ = decode(tex.levels[lv + 1])
        size = s_fine.shape[0]
        # s per (stroke, column) of the fine level (s is constant down a column of a stroke).
        fine_s = {}
        rows, cols = np.nonzero(sids[lv] >= 0)
        for sid, col, value in zip(sids[lv][rows, cols], cols, s_fine[rows, cols], strict=True):
            fine_s[int(sid), int(col)] = value
        assert set(np.unique(sids[lv + 1])) <= set(np.unique(sids[lv]))
        checked = 0
        rows, cols = np.nonzero(sids[lv + 1] >= 0)
        for sid, col, value in zip(sids[lv + 1][rows, cols], cols, s_coarse[rows, cols], strict=True):
            a, b = fine_s.get((int(sid), 2 * int(col))), fine_s.get((int(sid), (2 * int(col) + 1) % size))
            if a is None or b is None or max(abs(a - 0.5), abs(b - 0.5), abs(value - 0.5)) >= 1 - EPS:
                continue
            assert abs(value - (a + b) / 2) < 1e-4
            checked += 1
        assert checked > 0.8 * rows.size


# -- tone ------------------------------------------------------------------------------------------


def test_coverage_tone_curve_defaults(tex: StrokeLookupTexture):
    """The nominal bands cover ~0.30 (the 3-texel gap caps it below max_coverage 0.35): the tone follows
    0.35 * (1 - s) down to where a level is full, the same at every level but the two coarsest."""
    cov = coverage_curves(tex)
    assert (np.diff(cov, axis=1) <= 0).all() and (cov[:, -1] == 0).all()
    clipped = np.minimum(0.35 * (1 - S_GRID), cov[:, :1])
    for lv in range(len(tex.levels)):
        size = tex.size >> lv
        if size >= 64:
            assert cov[lv, 0] > 0.27, (lv, cov[lv, 0])
            assert np.abs(cov[lv] - cov[0]).max() < 0.04
            assert np.abs(cov[lv] - 0.35 * (1 - S_GRID)).max() < 0.08
            assert np.abs(cov[lv] - clipped[lv]).max() < 0.03
        elif size >= 32:
            assert cov[lv, 0] > 0.2
            assert np.abs(cov[lv] - clipped[lv]).max() < 0.07
        else:
            assert cov[lv, 0] > 0.1
            assert np.abs(cov[lv] - clipped[lv]).max() < 0.08


@pytest.mark.parametrize(
    ("kwargs", "max_coverage"),
    [
        ({"size": 256, "n_levels": 4, "seed": 2, "max_coverage": 0.2}, 0.2),
        ({"size": 256, "n_levels": 4, "stroke_width": 3.0, "max_coverage": 0.3}, 0.3),
    ],
)
def test_coverage_reachable_targets(kwargs: dict, max_coverage: float):
    """Where the gap leaves room, the tolerances of the prioritized texture's tests hold."""
    cov = coverage_curves(make_stroke_lookup_texture(**kwargs))
    assert (np.abs(cov[:, 0] - max_coverage) < 0.05).all(), cov[:, 0]
    assert (np.abs(cov - cov[0]).max(axis=1) < 0.05).all()
    assert (np.abs(cov - max_coverage * (1 - S_GRID)).max(axis=1) < 0.08).all()


def test_thresholds_spread(tex: StrokeLookupTexture):
    b = tex.levels[0][..., 2][tex.levels[0][..., 3] > 0]
    assert b.min() > 0 and b.max() <= 1
    counts, _ = np.histogram(b, bins=16, range=(0.0, 1.0))
    assert (counts > 0).all()


# -- single-stroke indices -------------------------------------------------------------------------


def test_indices_cover_all_kinds(tex: StrokeLookupTexture):
    labels = regions(tex, 0)
    inside = labels >= 0
    pairs = np.unique(np.stack([labels[inside], tex.index_levels[0][inside].astype(np.int64)]), axis=1)
    per_kind = np.bincount(pairs[1], minlength=tex.kinds)
    assert per_kind.size == tex.kinds and (per_kind > 0).all()
    assert (per_kind > 0.5 * pairs.shape[1] / tex.kinds).all()  # roughly uniform over the strokes
    for lv in range(1, 4):
        assert set(np.unique(tex.index_levels[lv][tex.levels[lv][..., 3] > 0])) == set(range(tex.kinds))


# -- arguments -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"size": 100}, "size"),
        ({"size": 256.0}, "size"),
        ({"n_levels": 0}, "n_levels"),
        ({"size": 64, "n_levels": 4}, "n_levels"),
        ({"stroke_width": 0.0}, "stroke_width"),
        ({"stroke_width": 20.0}, "stroke_width"),
        ({"stroke_width": float("nan")}, "stroke_width"),
        ({"max_coverage": 0.0}, "max_coverage"),
        ({"max_coverage": 0.9}, "max_coverage"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"kinds": 0}, "kinds"),
        ({"kinds": 257}, "kinds"),
        ({"kinds": 2.0}, "kinds"),
        ({"kinds": True}, "kinds"),
    ],
)
def test_bad_arguments(kwargs: dict, name: str):
    with pytest.raises(ValueError, match=name) as info:
        make_stroke_lookup_texture(**kwargs)
    assert "\n" not in str(info.value)


def test_too_dense_warns():
    with pytest.warns(RuntimeWarning, match="coverage"):
        make_stroke_lookup_texture(size=32, n_levels=1, stroke_width=1.0, max_coverage=0.8)
