"""Stroke-lookup textures of Buchin & Walther ("Varying The Line Style", Figures 3-4).

Instead of a stroke's ink, every texel of a stroke-lookup texture holds where
it lies on its stroke, so the shader can fetch the colour from a
single-stroke texture (:mod:`vkhatch.textures.single_strokes`) chosen at run
time:

* R: ``s`` along the stroke (u, the column direction): 0 at the stroke's
  nominal start, 1 at its nominal end, linear in texels;
* G: ``t`` across it (v, the row direction): 0 at the nominal top edge, 1 at
  the nominal bottom edge of the ``width``-texel band, measured from the
  stroke's centre line in each column (it follows the slope and waviness);
* B: the stroke's threshold ``alpha / 255`` of the prioritized texture
  (high: drawn first, at light tones);
* A: a stencil, 1 on the stroke's region, 0 elsewhere.

R and G are stored as ``lookup / 2 + 0.25``, the paper's scaling of the
lookups from ``[-0.5, 1.5]`` to ``[0, 1]``; the shader undoes it with
``lookup = (value - 0.25) * 2``. The region is the nominal band plus a
margin of one texel on every side (above, below, before the start, after the
end) in which ``s`` and ``t`` go on linearly past ``[0, 1]`` (clipped to
``[-0.5, 1.5]``), so bilinear filtering anywhere inside the nominal band
blends only texels of the same stroke with exact lookups; the shader keeps a
sample only where the filtered stencil is ``> 0.99``. The margin columns
before the start and after the end take the rows (and the centre line) of
the stroke's first and last column. Outside every region all channels are 0.

The layout is the prioritized texture's (:mod:`vkhatch.textures.stroke_texture`):
the same placement, tone steps, thresholds and nesting (a stroke placed on a
coarse level reappears at the same normalized place, with the same threshold
and single-stroke index, on every finer level), each level generated at its
resolution with strokes of the same texel width, not box-filtered. The
builder runs with a gap of :data:`LOOKUP_GAP` texels between nominal bands
(margin, one empty texel, margin), so two regions never touch, not even
diagonally, also across the wrapping edges.

Because of the wider gap the nominal bands cover less than the prioritized
texture's strokes: at most ``w / (w + 3)`` of a level for ``w``-texel
strokes (0.4 for ``w = 2``), in practice about 0.30 for the defaults. A level
that is full keeps the tone curve ``max_coverage * (1 - s)`` for the
thresholds it reached and is flat (at its coverage) below them; the coarsest
levels (16 and 32 texels) hold fewer strokes still (see :meth:`coverage`).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vkhatch.textures import stroke_texture as _st
from vkhatch.textures.disk_cache import cached_arrays

__all__ = ["LOOKUP_GAP", "StrokeLookupTexture", "make_stroke_lookup_texture"]

#: A lookup counts only where the filtered stencil exceeds this (the seed's a > 0.99).
STENCIL_MIN = 0.99
#: Empty texels in the stencil margin around a stroke's nominal band.
MARGIN = 1
#: Texels between two strokes' nominal bands: margin, one texel of stencil 0, margin.
LOOKUP_GAP = 2 * MARGIN + 1
#: Overshoot (fraction of a level's texels) the builder allows one stroke:
#: larger than the prioritized texture's, since with the wide gap the
#: coarse levels jam on short strokes long before their target.
LOOKUP_OVERSHOOT = 0.06
#: Keeps the centre line's offset from the rows off exact texel boundaries,
#: so a band texel never decodes to a ``t`` a rounding error outside [0, 1].
_FRAC_EPS = 1e-4
#: Largest number of single-stroke indices (they are stored as uint8).
MAX_KINDS = 256


@dataclass(frozen=True, eq=False)
class StrokeLookupTexture:
    """A tiling stroke-lookup texture with generated (not filtered) mip levels.

    ``levels[l]`` has shape ``(S >> l, S >> l, 4)``, dtype ``float32``, values
    in ``[0, 1]`` (channels as in the module docstring); ``index_levels[l]``
    has shape ``(S >> l, S >> l)``, dtype ``uint8``: the single-stroke index
    (``0 .. kinds - 1``) of the stroke whose region holds the texel, 0
    elsewhere. Arrays are read-only (textures are cached and shared);
    equality is identity.
    """

    levels: tuple[np.ndarray, ...]
    index_levels: tuple[np.ndarray, ...]
    seed: int
    stroke_width: float
    kinds: int

    @property
    def size(self) -> int:
        """Edge ``S`` of level 0 in texels (a power of two)."""
        return int(self.levels[0].shape[0])

    def nominal(self, level: int = 0) -> np.ndarray:
        """Boolean mask of the texels of ``level`` in a stroke's nominal band (stencil, ``0 <= s, t <= 1``)."""
        texels = self.levels[level]
        lookup = (texels[..., :2] - 0.25) * 2
        return (texels[..., 3] > 0.5) & ((lookup >= 0) & (lookup <= 1)).all(axis=-1)

    def coverage(self, level: int = 0, s: float = 0.0) -> float:
        """Fraction of texels of ``level`` in a nominal band whose threshold exceeds ``s``.

        This is the ink coverage at that level when the intensity sits at
        ``start + s * (end - start)`` and the single stroke fills its band.
        """
        band = self.nominal(level)
        return float(np.count_nonzero(band & (self.levels[level][..., 2] > s))) / band.size


def make_stroke_lookup_texture(
    size: int = 512,
    n_levels: int = 6,
    stroke_width: float = 2.0,
    seed: int = 0,
    max_coverage: float = 0.35,
    kinds: int = 1,
) -> StrokeLookupTexture:
    """Build (or fetch from a cache) a deterministic stroke-lookup texture.

    The arguments are those of :func:`~vkhatch.textures.make_stroke_texture`
    (same checks), plus ``kinds``: the number of single-stroke textures the
    strokes choose from (``1 .. 256``); each stroke draws its index uniformly
    from ``0 .. kinds - 1``, deterministically from ``seed`` and independently
    of the layout (the layout is the same for every ``kinds``). Every stroke
    is ``round(stroke_width)`` texels wide (at least 1) on every level, and
    ``t`` spans that many texels. Warns if level 0 stays below 80 % of
    ``max_coverage`` (too dense for the gap).
    """
    size, n_levels, stroke_width, seed, max_coverage = _st.check_stroke_arguments(
        size, n_levels, stroke_width, seed, max_coverage
    )
    kinds = _st._as_int("kinds", kinds)
    if not 1 <= kinds <= MAX_KINDS:
        raise ValueError(f"kinds must be in 1..{MAX_KINDS}, got {kinds}")
    return _make_cached(size, n_levels, stroke_width, seed, max_coverage, kinds)


@functools.lru_cache(maxsize=16)
def _make_cached(
    size: int, n_levels: int, stroke_width: float, seed: int, max_coverage: float, kinds: int
) -> StrokeLookupTexture:
    """Cached core of :func:`make_stroke_lookup_texture`: the layout plus the indices."""
    levels, sids, n_strokes = _layout_cached(size, n_levels, stroke_width, seed, max_coverage)
    # Indices from their own stream: the layout does not depend on ``kinds``.
    table = np.random.default_rng((seed, 0x57E0CE)).integers(kinds, size=n_strokes + 1).astype(np.uint8)
    table[-1] = 0  # sid -1: outside every region
    index_levels = []
    for sid in sids:
        index = table[sid]
        index.setflags(write=False)
        index_levels.append(index)
    return StrokeLookupTexture(
        levels=levels, index_levels=tuple(index_levels), seed=seed, stroke_width=stroke_width, kinds=kinds
    )


@functools.lru_cache(maxsize=8)
def _layout_cached(
    size: int, n_levels: int, stroke_width: float, seed: int, max_coverage: float
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], int]:
    """The lookup levels, per-level stroke ids of the regions (-1 outside) and the stroke
    count; kept on disk between processes too (vkhatch.textures.disk_cache)."""

    def build() -> list[np.ndarray]:
        builder = _st._Builder(
            size, n_levels, stroke_width, seed, max_coverage, gap=LOOKUP_GAP, overshoot=LOOKUP_OVERSHOOT
        )
        builder.build()
        achieved = builder.coverage()[0]
        if achieved < 0.8 * max_coverage:
            warnings.warn(
                f"stroke-lookup texture level 0 is full at coverage {achieved:.3f} (max_coverage "
                f"{max_coverage:.3f}); the {LOOKUP_GAP}-texel gap allows about "
                f"{builder.rows / (builder.rows + LOOKUP_GAP):.2f} at best: use a larger stroke_width "
                f"or a smaller max_coverage",
                RuntimeWarning,
                stacklevel=6,
            )
        rasterized = [_rasterize(builder, lv) for lv in range(n_levels)]
        return [*(t for t, _ in rasterized), *(sid for _, sid in rasterized), np.array(builder.n_strokes)]

    arguments = (size, n_levels, stroke_width, seed, max_coverage)
    sources = (Path(__file__), Path(_st.__file__))
    arrays = cached_arrays("stroke-lookup-layout", arguments, sources, build, stacklevel=4)
    return tuple(arrays[:n_levels]), tuple(arrays[n_levels : 2 * n_levels]), int(arrays[-1])


def _rasterize(builder: _st._Builder, lv: int) -> tuple[np.ndarray, np.ndarray]:
    """Write the regions of level ``lv``'s strokes: (S, S, 4) float32 lookups and (S, S) int32 ids."""
    s_l = builder.sizes[lv]
    n = builder.rows
    step = float(1 << lv)  # a level-lv column in level-0 texels
    cols, xs, tops, fracs, los, lens, alphas, ids = [], [], [], [], [], [], [], []
    for path in builder.paths(lv):
        k = path.cols.size
        # One margin column before the first and after the last, on the end columns' rows.
        cols.append(np.concatenate(([path.cols[0] - 1], path.cols, [path.cols[-1] + 1])) % s_l)
        xs.append(np.concatenate(([path.x[0] - step], path.x, [path.x[-1] + step])))
        top = np.concatenate(([path.top[0]], path.top, [path.top[-1]]))
        v = np.concatenate(([path.v[0]], path.v, [path.v[-1]]))
        tops.append(top)
        # Row ``top`` has its centre ``frac`` texels below the nominal top edge v * S - n / 2.
        fracs.append(top + 0.5 - (v * s_l - n / 2))
        for out, value in ((los, path.lo), (lens, path.hi - path.lo), (alphas, path.alpha), (ids, path.sid)):
            out.append(np.full(k + 2, value))
    texels = np.zeros((s_l, s_l, 4), np.float32)
    sid = np.full((s_l, s_l), -1, np.int32)
    if not cols:
        return texels, sid
    col = np.concatenate(cols)
    s = (np.concatenate(xs) - np.concatenate(los)) / np.concatenate(lens)
    frac = np.clip(np.concatenate(fracs), _FRAC_EPS, 1 - _FRAC_EPS)
    offsets = np.arange(-MARGIN, n + MARGIN)  # rows of the region relative to ``top``
    rows = (np.concatenate(tops)[:, None] + offsets) % s_l
    t = (offsets + frac[:, None]) / n
    c = np.broadcast_to(col[:, None], rows.shape)
    texels[rows, c, 0] = np.broadcast_to(np.clip(s, -0.5, 1.5)[:, None] / 2 + 0.25, rows.shape)
    texels[rows, c, 1] = np.clip(t, -0.5, 1.5) / 2 + 0.25
    texels[rows, c, 2] = np.broadcast_to((np.concatenate(alphas) / 255.0)[:, None], rows.shape)
    texels[rows, c, 3] = 1.0
    sid[rows, c] = np.broadcast_to(np.concatenate(ids)[:, None], rows.shape)
    return texels, sid
