"""Prioritized stroke textures for the thresholding scheme of Buchin & Walther.

Buchin & Walther ("Hatching, Stroke Styles & Pointillism", ShaderX² 2003,
"Our Thresholding Scheme") store each stroke's ink in RGB and its intensity
threshold in alpha; a pixel takes the ink where
``intensity < start + t * (end - start)``. That only works if strokes never
overlap (one threshold per texel) and if bilinear filtering never blends two
strokes' thresholds, so strokes here keep a gap of at least one texel (but on a
level of ``DENSE_FROM`` texels once the gap rule jams it, see there).

The mip levels are generated, not box-filtered, in the manner of the tonal
art maps of Praun et al. (2001): every level holds its strokes at the same
texel width (so strokes keep their screen width under minification), a stroke
placed at a coarse level reappears at the same normalized place in every
finer level, and for every threshold ``s`` the fraction of texels with
``t > s`` is nearly the same at every level (the tone does not change with
the mip level).

Layout of a level array ``L[row, col]``: ``col`` runs along u (x), ``row``
along v (y); texel ``(row, col)`` has its centre at
``uv = ((col + 0.5) / S_l, (row + 0.5) / S_l)``; the texture wraps in both
directions. Stroke texels hold ``(ink, ink, ink, alpha)``, ``ink`` a dark
grey and ``alpha = round(255 * t)`` in ``1..255``; all other texels are
``(255, 255, 255, 0)`` (white multiplies the paper by one; alpha 0 never
draws). A high threshold marks an important stroke: it shows first, at
light tones.
"""

from __future__ import annotations

import functools
import math
import operator
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vkhatch.textures.disk_cache import cached_arrays

__all__ = ["StrokePath", "StrokeTexture", "make_stroke_texture"]

#: Texture edge bounds: the generator's time grows about 5x per doubling (a 2048 texture
#: takes about 8 s on a 2-core machine, 4096 about 40 s), so larger ones are refused.
MIN_TEXTURE_SIZE = 16
MAX_TEXTURE_SIZE = 2048
#: Levels this narrow (texels) pack every stroke one texel from a neighbour (16-texel levels
#: placed evenly jammed at 0.36 of the default 0.48, packed at 0.43), and once a tone step
#: jams there, strokes may touch their neighbours (no gap on that level; the finer levels,
#: where the same strokes lie further apart, keep it): the default's 16-texel level then
#: reaches its target tone (0.43 -> 0.48) instead of lightening the 16x minified tone.
DENSE_FROM = 16
#: Narrowest level (texels) whose coverage falling short of max_coverage is warned about.
WARN_FROM = 64
#: Tone steps M: thresholds fall into M equal bands, one per step.
TONE_STEPS = 32
#: Stroke length range, in units of the texture edge.
MIN_LENGTH = 0.25
MAX_LENGTH = 0.7
#: Shortest fill stroke at the darkest step: from step ``FILL_FROM * M`` on,
#: the shortest length falls linearly to this, so dark tones can fill the
#: pockets that long strokes leave (as a hand-drawn dark hatching does).
MIN_FILL_LENGTH = 0.1
FILL_FROM = 0.5
#: Largest |dv/du| of a stroke: a slight, hand-drawn tilt.
MAX_SLOPE = 0.02
#: Share of the slope that follows a smooth field over v (the rest is
#: per-stroke jitter): neighbours stay nearly parallel and pack closely.
SLOPE_FIELD = 0.8
#: Largest waviness amplitude, in units of the texture edge.
MAX_WAVE = 0.003
#: Waviness wavelength range, in units of the texture edge.
WAVELENGTH = (0.3, 1.0)
#: Ink grey values (inclusive) drawn for each stroke.
INK_RANGE = (0, 70)
MEAN_INK_DARKENING = 1.0 - (INK_RANGE[0] + INK_RANGE[1]) / 2 / 255  # of a texel of a stroke, on average
#: Consecutive rejected candidates after which a tone step gives up at a level.
MAX_FAILURES = 100
#: Tone steps in a row that jam without adding a stroke before a level is full.
MAX_STUCK_STEPS = 3
#: Placement in the candidate's column: with probability m/M (step m) the
#: stroke is snapped one texel from a neighbour (dense packing at dark
#: tones), otherwise put where its clearance to the neighbours is at least
#: ``SPREAD`` of the column's best (even spacing at light tones).
SPREAD = 0.5
#: Probability that a stroke is pushed to an end of its free stretch rather
#: than placed at random in it (fewer unusable pockets between stroke ends).
FLUSH = 0.5
#: Stroke ends are counted in this many column bins per level; of ``END_CHOICES``
#: placements of a stroke in its free stretch, the one whose ends fall in the least
#: crowded bins wins (ends spread evenly instead of lining up).
END_BINS = 32
END_CHOICES = 16
#: A stroke whose end would fall in a bin already holding this many times the mean is
#: rejected (where the free stretches leave no choice, ends otherwise line up at walls),
#: unless its tone step has failed MAX_FAILURES / 4 times in a row (a level nearly full).
END_CROWD = 1.6
#: How far (fraction of a level's texels) one stroke may overshoot its tone
#: step's coverage target: lets coarse levels keep long strokes while the
#: tone stays within this of the other levels.
OVERSHOOT = 0.01
#: An end run (columns at constant rows before the first / after the last
#: step of a sloped stroke) shorter than this is cut off on every level: it
#: would read as a hook.
END_RUN = 4


def filtered_share(s: np.ndarray, width: int) -> np.ndarray:
    """Share of a level's darkening held by strokes of threshold above ``s`` such that,
    filtered bilinearly, the thresholding darkens linearly: ``1 - s`` of the full level.

    Sampled at any phase, a ``width``-texel stroke of threshold ``t`` reads its threshold
    as ``t * w`` with ``w`` its trapezoid profile across the stroke (1 over ``width - 1``
    texels, falling to 0 over one texel on each side) and its ink as the same mix with the
    paper; at ``s < t`` it is drawn where ``w > s / t`` and darkens ``1 - (s / t)^2 / width``
    of what it darkens unfiltered. Thresholds whose density is
    ``p(s) = (1 - c (1 - s^(k+1))) / a`` (``a = 1 - 1 / width``, ``k = 2 / (width - 1)``,
    ``c = 2 / (width a (k + 1))``) make the filtered darkening ``1 - s`` exactly; this is
    ``P(s) = integral of p from s to 1`` (``P(0) = 1``). Width 1 (no flat top) keeps ``1 - s``.
    """
    s = np.asarray(s, dtype=np.float64)
    if width < 2:
        return 1.0 - s
    a = 1.0 - 1.0 / width
    k = 2.0 / (width - 1)
    c = 2.0 / (width * a * (k + 1))
    return ((1.0 - c) * (1.0 - s) + c * (1.0 - s ** (k + 2)) / (k + 2)) / a


@dataclass(frozen=True, eq=False)
class StrokePath:
    """One stroke as the builder rasterized it on one level (see :meth:`_Builder.paths`).

    The stroke covers, in column ``cols[j]`` of the level, the ``width`` rows
    ``top[j] .. top[j] + width - 1`` (modulo the level size; ``top`` is not
    wrapped). ``x[j]`` is the offset in level-0 texels of that column's centre
    from the stroke's anchor (increasing along the stroke, which runs from
    ``lo`` to ``hi`` in the same units: ``lo < x[j] < hi``), ``v[j]`` the
    centre line (normalized v) there. ``sid`` identifies the stroke on every
    level; it exists on levels ``0 .. coarsest``.
    """

    sid: int
    level: int
    coarsest: int
    alpha: int
    ink: int
    width: int
    lo: float
    hi: float
    cols: np.ndarray
    x: np.ndarray
    v: np.ndarray
    top: np.ndarray

    @property
    def threshold(self) -> float:
        """The stroke's threshold ``alpha / 255`` (high: drawn first)."""
        return self.alpha / 255.0


@dataclass(frozen=True)
class _StrokeRecord:
    """What :meth:`_Builder.paths` needs to rasterize a placed stroke again on any level."""

    sid: int
    coarsest: int
    anchor: float
    curve: tuple[float, float, float, float, float]
    lo: float
    hi: float
    alpha: int
    ink: int


@dataclass(frozen=True, eq=False)
class StrokeTexture:
    """A tiling RGBA stroke texture with generated (not filtered) mip levels.

    ``levels[l]`` has shape ``(S >> l, S >> l, 4)``, dtype ``uint8``; the
    arrays are read-only because textures are cached and shared. Equality is
    identity (comparing arrays element-wise has no single truth value).
    """

    levels: tuple[np.ndarray, ...]
    seed: int
    stroke_width: float

    @property
    def size(self) -> int:
        """Edge ``S`` of level 0 in texels (a power of two)."""
        return int(self.levels[0].shape[0])

    def coverage(self, level: int = 0, s: float = 0.0) -> float:
        """Fraction of texels of ``level`` whose threshold ``alpha/255`` exceeds ``s``.

        This is the ink coverage the renderer produces at that level when the
        intensity sits at ``start + s * (end - start)``.
        """
        alpha = self.levels[level][..., 3]
        return float(np.count_nonzero(alpha / 255.0 > s)) / alpha.size


def make_stroke_texture(
    size: int = 256,
    n_levels: int = 4,
    stroke_width: float = 2.0,
    seed: int = 0,
    max_coverage: float = 0.45,
) -> StrokeTexture:
    """Build (or fetch from a cache) a deterministic prioritized stroke texture.

    ``size`` is the edge of level 0 (a power of two, at least 16); there are
    ``n_levels`` levels, the coarsest at least 16 texels wide. Every stroke
    is ``stroke_width`` texels wide (rounded to whole texels) at every level.
    ``max_coverage`` is the fraction of texels covered by strokes at each
    level (the tone at intensity ``start``). Textures are immutable, so equal
    arguments return the same cached object. A level that cannot reach the
    coverage (too dense for the gap rule) stops early with a warning that
    reports the coverage achieved.
    """
    size, n_levels, stroke_width, seed, max_coverage = check_stroke_arguments(
        size, n_levels, stroke_width, seed, max_coverage
    )
    return _make_cached(size, n_levels, stroke_width, seed, max_coverage)


def check_stroke_arguments(
    size: object, n_levels: object, stroke_width: object, seed: object, max_coverage: object
) -> tuple[int, int, float, int, float]:
    """Normalize the arguments, raising a one-line ValueError naming a bad one."""
    size = _as_int("size", size)
    if not MIN_TEXTURE_SIZE <= size <= MAX_TEXTURE_SIZE or size & (size - 1):
        raise ValueError(f"size must be a power of two from {MIN_TEXTURE_SIZE} to {MAX_TEXTURE_SIZE}, got {size}")
    n_levels = _as_int("n_levels", n_levels)
    if n_levels < 1:
        raise ValueError(f"n_levels must be >= 1, got {n_levels}")
    if (size >> (n_levels - 1)) < 16:
        raise ValueError(
            f"n_levels={n_levels} makes the coarsest level of a size-{size} texture narrower than 16 texels"
        )
    coarsest = size >> (n_levels - 1)
    stroke_width = _as_float("stroke_width", stroke_width)
    if not stroke_width > 0:
        raise ValueError(f"stroke_width must be > 0, got {stroke_width}")
    if stroke_width > coarsest / 8:
        raise ValueError(
            f"stroke_width {stroke_width} is too wide for a {coarsest}-texel coarsest level (at most {coarsest / 8:g})"
        )
    seed = _as_int("seed", seed)
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    max_coverage = _as_float("max_coverage", max_coverage)
    if not 0 < max_coverage <= 0.8:
        raise ValueError(f"max_coverage must be in (0, 0.8], got {max_coverage}")
    return size, n_levels, stroke_width, seed, max_coverage


def _as_int(name: str, value: object) -> int:
    """Accept Python and NumPy integers (not bools, not floats)."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise ValueError(f"{name} must be an integer, got {value!r}") from None


def _as_float(name: str, value: object) -> float:
    """Accept finite real numbers."""
    try:
        result = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(result):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return result


@functools.lru_cache(maxsize=16)
def _make_cached(size: int, n_levels: int, stroke_width: float, seed: int, max_coverage: float) -> StrokeTexture:
    """Cached core of :func:`make_stroke_texture` (arguments already normalized), kept on
    disk between processes too (vkhatch.textures.disk_cache)."""

    def build() -> list[np.ndarray]:
        builder = _Builder(size, n_levels, stroke_width, seed, max_coverage, weigh_ink=True, touch_small=True)
        builder.build()
        for lv, achieved in enumerate(builder.coverage()):
            # Levels under WARN_FROM texels (but level 0) are exempt: their few strokes jam first,
            # and they serve only surfaces seen at 16 or more texels per pixel.
            if achieved < max_coverage - 0.02 and (lv == 0 or builder.sizes[lv] >= WARN_FROM):
                warnings.warn(
                    f"stroke texture level {lv} is full at coverage {achieved:.3f} "
                    f"(max_coverage {max_coverage:.3f}); use thinner gaps: a larger "
                    f"stroke_width or a smaller max_coverage",
                    RuntimeWarning,
                    stacklevel=5,
                )
        return list(builder.rgba())

    arguments = (size, n_levels, stroke_width, seed, max_coverage)
    levels = cached_arrays("stroke-texture", arguments, (Path(__file__),), build, stacklevel=3)
    return StrokeTexture(levels=tuple(levels), seed=seed, stroke_width=stroke_width)


class _Builder:
    """Places strokes coarsest level first, tone step by tone step.

    Per level it keeps the threshold, ink and stroke id of every texel, the
    texels covered per tone step, and a ``blocked`` mask: the stroke texels
    dilated by ``gap`` texels (a square neighbourhood, wrapping), so a new
    stroke whose texels avoid ``blocked`` keeps at least a ``gap``-texel gap
    to all others, also diagonally. The prioritized texture uses ``gap=1``
    and ``overshoot=OVERSHOOT``; the stroke-lookup texture a wider gap (room
    for its stencil margins) and a larger overshoot (see :meth:`_try_add`).

    Tone steps are measured on the generated texels: with ``weigh_ink`` (the
    prioritized texture) a stroke texel darkens by ``1 - ink / 255``, so a step
    is complete when the level's darkening reaches its share of
    ``max_coverage`` times the mean darkening of the ink range; without it (the
    lookup texture, whose ink comes from the single strokes at run time) every
    stroke texel counts as one. A stroke's threshold is the tone it completes:
    with ``x = (darkening after it) / (darkening of the full level)``, ``t = 1 - x``
    (lookup), or for the prioritized texture, whose thresholds the pass filters
    bilinearly, the ``t`` with ``filtered_share(t) = x`` (the filtered tone is then
    linear in the threshold); kept in its step's band.

    Positions are shared by all levels through the level-0 column
    coordinate: a stroke is a centre line ``v(x)`` (normalized v) over an
    interval ``(lo, hi)`` of ``x``, the offset in level-0 texels of a column
    centre from the stroke's anchor; each level rasterizes it at its own
    resolution, ``rows`` texels tall in every column.
    """

    def __init__(
        self,
        size: int,
        n_levels: int,
        stroke_width: float,
        seed: int,
        max_coverage: float,
        gap: int = 1,
        overshoot: float = OVERSHOOT,
        weigh_ink: bool = False,
        touch_small: bool = False,
    ) -> None:
        self.size = size
        self.touch_small = touch_small
        self.weigh_ink = weigh_ink
        # Mean darkening of a stroke texel (the ink is drawn uniformly from INK_RANGE).
        self.mean_darkening = MEAN_INK_DARKENING if weigh_ink else 1.0
        # Threshold of the stroke completing share x of a level's darkening: t(x) on a grid.
        grid = np.linspace(0.0, 1.0, 4097)
        share = filtered_share(grid, max(1, math.floor(stroke_width + 0.5))) if weigh_ink else 1.0 - grid
        self._share, self._grid = share[::-1].copy(), grid[::-1].copy()
        self.gap = gap
        self.overshoot = overshoot
        self.strokes: list[_StrokeRecord] = []
        self.n_levels = n_levels
        self.rows = max(1, math.floor(stroke_width + 0.5))  # texel width at every level
        self.max_coverage = max_coverage
        self.rng = np.random.default_rng(seed)
        self.sizes = [size >> lv for lv in range(n_levels)]
        self.alpha = [np.zeros((s, s), np.uint8) for s in self.sizes]
        self.ink = [np.full((s, s), 255, np.uint8) for s in self.sizes]
        self.ids = [np.full((s, s), -1, np.int32) for s in self.sizes]
        self.blocked = [np.zeros((s, s), bool) for s in self.sizes]
        self.band_count = [np.zeros(TONE_STEPS + 1, np.int64) for _ in self.sizes]
        self.band_tone = [np.zeros(TONE_STEPS + 1) for _ in self.sizes]  # darkening per step
        self.ends = [np.zeros(END_BINS, np.int64) for _ in self.sizes]  # stroke ends per column bin
        self.n_strokes = 0
        # Smooth slope field over v: two harmonics with random weights/phases.
        self.field = self.rng.uniform(-1, 1, 2), self.rng.uniform(0, 2 * np.pi, 2)
        self.max_len = MAX_LENGTH * size  # in level-0 texels

    def build(self) -> None:
        """Fill the levels, coarsest first; within a level, tone step by tone step.

        A stroke of step ``m`` gets a threshold in the band of step ``m`` and
        goes into its level and every finer level. Level ``l`` is filled
        until the strokes of steps ``<= m`` (its own and those inherited from
        coarser levels) cover ``m / M * max_coverage`` of its texels, so the
        tone at every threshold is the same at every level. (Filling level by
        level rather than step by step gives the same nesting and tone, but a
        coarse stroke then never has to squeeze between the finer levels'
        strokes, which would jam the coarse levels far below the target.)
        """
        for lv in reversed(range(self.n_levels)):
            texels = self.sizes[lv] ** 2
            stuck = 0  # consecutive tone steps that jammed without adding a stroke
            touch = False  # whether strokes may touch on this level (see DENSE_FROM)
            for m in range(1, TONE_STEPS + 1):
                if stuck >= MAX_STUCK_STEPS:
                    break  # the level is full; do not spend more tries on it
                min_len = self._min_length(m)
                # Stop within half a shortest stroke of the target, so the
                # error is balanced (one stroke is a few percent of a coarse
                # level).
                full = self.max_coverage * self.mean_darkening * texels
                target = m / TONE_STEPS * full
                slack = 0.5 * self.rows * min_len / (1 << lv) * self.mean_darkening
                failures = added = 0
                while (have := self.band_tone[lv][: m + 1].sum()) < target - slack:
                    # Crowded stroke ends are refused until the step struggles to place strokes.
                    if self._try_add(lv, m, target - have, min_len, full, failures < MAX_FAILURES // 4, touch):
                        failures = 0
                        added += 1
                    else:
                        failures += 1
                        if failures >= MAX_FAILURES and self.touch_small and not touch and self.sizes[lv] <= DENSE_FROM:
                            touch, failures = True, 0  # a small level jammed: let strokes touch
                        elif failures >= MAX_FAILURES:
                            break  # jammed at this length; later steps allow shorter strokes
                stuck = stuck + 1 if failures >= MAX_FAILURES and not added else 0

    def coverage(self) -> list[float]:
        """Fraction of texels covered by strokes, per level."""
        return [float(c.sum()) / s**2 for c, s in zip(self.band_count, self.sizes, strict=True)]

    def rgba(self) -> tuple[np.ndarray, ...]:
        """The levels as read-only ``(S_l, S_l, 4)`` uint8 RGBA arrays."""
        out = []
        for ink, alpha in zip(self.ink, self.alpha, strict=True):
            level = np.stack([ink, ink, ink, alpha], axis=-1)
            level.setflags(write=False)
            out.append(level)
        return tuple(out)

    def _min_length(self, m: int) -> float:
        """Shortest stroke (level-0 texels) at tone step ``m``."""
        frac = min(1.0, max(0.0, (m / TONE_STEPS - FILL_FROM) / (1 - FILL_FROM)))
        return self.size * (MIN_LENGTH + frac * (MIN_FILL_LENGTH - MIN_LENGTH))

    def _slope(self, v: float) -> float:
        """Slope dv/du of a stroke through height ``v``: smooth field plus jitter."""
        weight, phase = self.field
        harmonics = np.arange(1, 3)
        smooth = float(np.sum(weight * np.sin(2 * np.pi * harmonics * v + phase))) / 2
        jitter = float(self.rng.uniform(-1, 1))
        return MAX_SLOPE * (SLOPE_FIELD * smooth + (1 - SLOPE_FIELD) * jitter)

    def paths(self, lv: int) -> list[StrokePath]:
        """The strokes of level ``lv`` (after :meth:`build`), in placement order."""
        out = []
        for rec in self.strokes:
            if rec.coarsest < lv:
                continue
            x, v, top, cols = self._centre(lv, rec.anchor, rec.curve)
            inside = (x > rec.lo) & (x < rec.hi)
            order = np.argsort(x[inside], kind="stable")
            out.append(
                StrokePath(
                    sid=rec.sid,
                    level=lv,
                    coarsest=rec.coarsest,
                    alpha=rec.alpha,
                    ink=rec.ink,
                    width=self.rows,
                    lo=rec.lo,
                    hi=rec.hi,
                    cols=cols[inside][order],
                    x=x[inside][order],
                    v=v[inside][order],
                    top=top[inside][order],
                )
            )
        return out

    def _path(
        self, lv: int, anchor: float, curve: tuple[float, float, float, float, float]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rasterize a centre line at level ``lv`` over a whole turn of the texture.

        Returns, per column of the level, the offset ``x`` (level-0 texels,
        in ``[-S/2, S/2)``) of the column centre from ``anchor``, the rows
        the stroke covers there (wrapped), and the column index.
        """
        x, _, start, cols = self._centre(lv, anchor, curve)
        rows = (start[:, None] + np.arange(self.rows)) % self.sizes[lv]
        return x, rows, cols

    def _centre(
        self, lv: int, anchor: float, curve: tuple[float, float, float, float, float]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The centre line at level ``lv``: per column, ``x`` (as in :meth:`_path`), ``v``,
        the first (unwrapped) row of the stroke and the column index."""
        v0, slope, amp, wavelength, phase = curve
        s_l = self.sizes[lv]
        half = self.size / 2
        cols = np.arange(s_l)
        x = ((cols + 0.5) * (1 << lv) - anchor + half) % self.size - half
        wave = np.sin(2 * np.pi * x / wavelength + phase) - np.sin(phase)
        v = v0 + slope * x / self.size + amp * wave
        # The rows whose centres lie within rows/2 texels of v.
        start = np.ceil(v * s_l - self.rows / 2 - 0.5).astype(np.int64)
        return x, v, start, cols

    def _threshold_of(self, x: float) -> float:
        """The threshold of the stroke that completes share ``x`` of a level's darkening."""
        return float(np.interp(x, self._share, self._grid))

    def _end_bin(self, x: float) -> int:
        """Column bin of a stroke end at level-0 offset ``x`` (wrapped)."""
        return int((x % self.size) * END_BINS // self.size) % END_BINS

    def _end_crowding(self, lv: int, anchor: float, lo: float, length: float) -> int:
        """Ends already in the bins this stroke's two ends would fall in, over its levels."""
        bins = (self._end_bin(anchor + lo), self._end_bin(anchor + lo + length))
        return sum(int(self.ends[level][b]) for level in range(lv + 1) for b in bins)

    def _crowded(self, lv: int, anchor: float, lo: float, length: float) -> bool:
        """Whether an end would fall in a column bin of level ``lv`` holding ``END_CROWD``
        times the mean number of ends per bin (and at least 4)."""
        ends = self.ends[lv]
        limit = max(4.0, END_CROWD * ends.sum() / END_BINS)
        return any(ends[self._end_bin(anchor + x)] >= limit for x in (lo, lo + length))

    def _trim_hooks(
        self, path: tuple[np.ndarray, np.ndarray, np.ndarray], lo: float, hi: float, min_len: float
    ) -> tuple[float, float]:
        """Cut a short end run off the stroke as rasterized on one level.

        A sloped line rasterizes as steps; a step within ``END_RUN`` columns
        of an end reads as a hook, worst on coarse levels where strokes are
        few columns long, so that end piece is dropped if the stroke stays at
        least ``min_len`` long. Cutting only shortens the stroke, so the gap
        rule still holds.
        """
        x, rows, _ = path
        inside = np.flatnonzero((x > lo) & (x < hi))
        xs = x[inside]
        order = np.argsort(xs)
        xs = xs[order]
        change = np.flatnonzero(np.diff(rows[inside[order], 0]) != 0)
        if change.size == 0:
            return lo, hi
        if change[0] + 1 < END_RUN and hi - (xs[change[0] + 1] - 0.25) >= min_len:
            lo = float(xs[change[0] + 1]) - 0.25
        if xs.size - 1 - change[-1] < END_RUN and (float(xs[change[-1]]) + 0.25) - lo >= min_len:
            hi = float(xs[change[-1]]) + 0.25
        return lo, hi

    def _try_add(
        self, lv: int, m: int, need: float, min_len: float, full: float, spread: bool = True, touch: bool = False
    ) -> bool:
        """Try one random stroke of step ``m`` at level ``lv`` (and all finer levels).

        A random column of the level is picked and the stroke's rows there are
        put into a free vertical gap. Along the centre line, the free stretch
        around that column bounds the stroke, which is trimmed to fit; a
        stretch shorter than ``min_len`` rejects the candidate. The length is
        also capped so that the stroke darkens at most ``need`` (darkening still
        missing at this level for step ``m``; ``full``: the whole level's) plus
        ``overshoot`` of the level,
        which keeps a coarse level's tone close to the finer levels'. With
        ``touch`` the stroke need only avoid the stroke texels of level ``lv`` (no
        gap there; the finer levels keep theirs). Returns whether a stroke was added.
        """
        rng = self.rng
        size = self.size
        s_l = self.sizes[lv]
        n = self.rows
        scale = 1 << lv

        col = int(rng.integers(s_l))
        taken = [self.ids[lv] >= 0 if touch and level == lv else self.blocked[level] for level in range(lv + 1)]
        free = ~taken[lv][:, col]
        fits = np.ones(s_l, bool)
        for k in range(n):
            fits &= np.roll(free, -k)
        starts = np.flatnonzero(fits)
        if starts.size == 0:
            return False
        walls = np.flatnonzero(~free)
        if walls.size:
            # Free rows between a start's stroke and the walls above / below.
            ext = np.concatenate((walls - s_l, walls, walls + s_l))
            above = starts - ext[np.searchsorted(ext, starts) - 1] - 1
            below = ext[np.searchsorted(ext, starts + n - 1)] - (starts + n - 1) - 1
            clearance = np.minimum(above, below)
            if s_l <= DENSE_FROM or rng.random() < m / TONE_STEPS:
                starts = starts[clearance == 0]
            else:
                starts = starts[clearance >= SPREAD * clearance.max()]
        start = int(starts[rng.integers(starts.size)])
        v0 = (start + n / 2 + 0.5 - rng.uniform(0.25, 0.75)) / s_l
        curve = (
            v0,
            self._slope(v0),
            float(rng.uniform(0.0, MAX_WAVE)),
            float(rng.uniform(*WAVELENGTH)) * size,
            float(rng.uniform(0.0, 2 * np.pi)),
        )
        anchor = (col + 0.5) * scale
        ink = int(rng.integers(INK_RANGE[0], INK_RANGE[1] + 1))
        darkening = 1.0 - ink / 255.0 if self.weigh_ink else 1.0
        wanted = float(rng.uniform(MIN_LENGTH, MAX_LENGTH)) * size
        allowed = (need + self.overshoot * s_l * s_l * self.mean_darkening) / darkening  # texels here
        wanted = min(wanted, max(min_len, allowed / n * scale))

        # Free stretch (bl, br) around x = 0, over this level and all finer ones.
        paths = []
        walls_x = []
        for level in range(lv + 1):
            x, rows, cols = self._path(level, anchor, curve)
            hit = taken[level][rows, cols[:, None]].any(axis=1)
            walls_x.append(x[hit])
            paths.append((x, rows, cols))
        bx = np.concatenate(walls_x)
        if (bx == 0).any():
            return False
        # Every x lies on the half-texel lattice; the ends lo, hi sit between.
        left = bx[bx < 0]
        right = bx[bx > 0]
        bl = float(left.max()) if left.size else -size / 2 - 0.5
        br = float(right.min()) if right.size else size / 2
        length = math.floor(2 * min(wanted, br - bl - 0.5, self.max_len)) / 2
        if length < min_len:
            return False
        # lo = bl + 0.25 + k/2 with lo < 0 < lo + length <= br - 0.25.
        k_lo = max(0, math.floor(2 * (-length - bl - 0.25)) + 1)
        k_hi = min(math.floor(2 * (br - bl - 0.5 - length)), math.ceil(2 * (-bl - 0.25)) - 1)
        choices = []
        for _ in range(END_CHOICES):
            if rng.random() < FLUSH:
                choices.append(k_lo if rng.random() < 0.5 else k_hi)
            else:
                choices.append(int(rng.integers(k_lo, k_hi + 1)))
        k = min(choices, key=lambda c: self._end_crowding(lv, anchor, bl + 0.25 + c / 2, length))
        if spread and self._crowded(lv, anchor, bl + 0.25 + k / 2, length):
            return False  # both ends' columns already hold their share: try elsewhere
        lo = bl + 0.25 + k / 2
        hi = lo + length
        for path in paths:  # finest first: the coarse levels' cuts are the larger
            lo, hi = self._trim_hooks(path, lo, hi, min_len)

        covered = paths[lv][1][(paths[lv][0] > lo) & (paths[lv][0] < hi)].size
        reached = self.band_tone[lv].sum() + covered * darkening
        band = self._threshold_of(m / TONE_STEPS), self._threshold_of((m - 1) / TONE_STEPS)
        t = min(band[1], max(band[0], self._threshold_of(reached / full)))
        alpha = min(255, max(1, round(t * 255)))
        sid = self.n_strokes
        self.n_strokes += 1
        self.strokes.append(_StrokeRecord(sid, lv, anchor, curve, lo, hi, alpha, ink))
        reach = np.arange(-self.gap, self.gap + 1)
        for level, (x, rows, cols) in enumerate(paths):
            inside = (x > lo) & (x < hi)
            r = rows[inside]
            c = np.broadcast_to(cols[inside, None], r.shape)
            self.alpha[level][r, c] = alpha
            self.ink[level][r, c] = ink
            self.ids[level][r, c] = sid
            self.band_count[level][m] += r.size
            self.band_tone[level][m] += r.size * darkening
            for end in (lo, hi):
                self.ends[level][self._end_bin(anchor + end)] += 1
            s_l = self.sizes[level]
            # Dilate by ``gap`` texels: every (dr, dc) in reach x reach at once.
            self.blocked[level][(r[..., None, None] + reach[:, None]) % s_l, (c[..., None, None] + reach) % s_l] = True
        return True
