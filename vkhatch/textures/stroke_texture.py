"""Prioritized stroke textures for the thresholding scheme of Buchin & Walther.

Buchin & Walther ("Hatching, Stroke Styles & Pointillism", ShaderX² 2003,
"Our Thresholding Scheme") store each stroke's ink in RGB and its intensity
threshold in alpha; a pixel takes the ink where
``intensity < start + t * (end - start)``. That only works if strokes never
overlap (one threshold per texel) and if bilinear filtering never blends two
strokes' thresholds, so strokes here keep a gap of at least one texel.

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
directions. Stroke texels hold ``(ink, ink, ink, round(255 * t))`` with
``t`` in ``1..255``; all other texels are ``(255, 255, 255, 0)``. A high
threshold marks an important stroke: it shows first, at light tones.
"""

from __future__ import annotations

import functools
import math
import operator
import warnings
from dataclasses import dataclass

import numpy as np

__all__ = ["StrokeTexture", "make_stroke_texture"]

#: Tone steps M: thresholds fall into M equal bands, one per step.
TONE_STEPS = 32
#: Stroke length range, in units of the texture edge.
MIN_LENGTH = 0.25
MAX_LENGTH = 0.7
#: Largest |dv/du| of a stroke: a slight, hand-drawn tilt.
MAX_SLOPE = 0.02
#: Largest waviness amplitude, in units of the texture edge.
MAX_WAVE = 0.003
#: Waviness wavelength range, in units of the texture edge.
WAVELENGTH = (0.3, 1.0)
#: Ink grey values (inclusive) drawn for each stroke.
INK_RANGE = (0, 70)
#: Consecutive rejected candidates after which a level counts as full.
MAX_FAILURES = 100
#: Probability that a candidate is snapped next to a neighbouring stroke.
TIGHT = 0.5
TIGHT_RAMP = False
FIELD = 0.0
SPREAD = 0.75
CANDIDATES = 4
FLUSH = 0.0
MIN_FILL_LENGTH = 0.25
FILL_FROM = 0.5
DEAD_WEIGHT = 1.0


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
    size, n_levels, stroke_width, seed, max_coverage = _validate(
        size, n_levels, stroke_width, seed, max_coverage
    )
    return _make_cached(size, n_levels, stroke_width, seed, max_coverage)


def _validate(
    size: object, n_levels: object, stroke_width: object, seed: object, max_coverage: object
) -> tuple[int, int, float, int, float]:
    """Normalize the arguments, raising a one-line ValueError naming a bad one."""
    size = _as_int("size", size)
    if size < 16 or size & (size - 1):
        raise ValueError(f"size must be a power of two >= 16, got {size}")
    n_levels = _as_int("n_levels", n_levels)
    if n_levels < 1:
        raise ValueError(f"n_levels must be >= 1, got {n_levels}")
    if (size >> (n_levels - 1)) < 16:
        raise ValueError(
            f"n_levels={n_levels} makes the coarsest level of a size-{size} texture "
            f"narrower than 16 texels"
        )
    coarsest = size >> (n_levels - 1)
    stroke_width = _as_float("stroke_width", stroke_width)
    if not stroke_width > 0:
        raise ValueError(f"stroke_width must be > 0, got {stroke_width}")
    if stroke_width > coarsest / 8:
        raise ValueError(
            f"stroke_width {stroke_width} is too wide for a {coarsest}-texel coarsest "
            f"level (at most {coarsest / 8:g})"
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
def _make_cached(
    size: int, n_levels: int, stroke_width: float, seed: int, max_coverage: float
) -> StrokeTexture:
    """Cached core of :func:`make_stroke_texture` (arguments already normalized)."""
    builder = _Builder(size, n_levels, stroke_width, seed, max_coverage)
    builder.build()
    return StrokeTexture(levels=builder.rgba(), seed=seed, stroke_width=stroke_width)


class _Builder:
    """Places strokes coarse to fine over tone steps (tonal-art-map nesting).

    Per level it keeps the threshold, ink and stroke id of every texel and a
    ``blocked`` mask: the stroke texels dilated by one texel (8-neighbourhood,
    wrapping), so a new stroke that avoids ``blocked`` keeps the gap.
    """

    def __init__(
        self, size: int, n_levels: int, stroke_width: float, seed: int, max_coverage: float
    ) -> None:
        self.size = size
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
        self.n_strokes = 0
        # Slope field: neighbouring strokes are nearly parallel (as in a hand
        # drawing, where the hatching direction drifts slowly), which lets
        # them pack closely without converging.
        self.field = self.rng.uniform(-1, 1, 2), self.rng.uniform(0, 2 * np.pi, 2)
        self.min_len = math.ceil(MIN_LENGTH * size)  # in level-0 texels
        self.max_len = math.floor(MAX_LENGTH * size)

    # -- driver -----------------------------------------------------------------
    def build(self) -> None:
        """Fill levels coarsest first; within a level, tone step by tone step.

        A stroke of step ``m`` has its threshold in the band of step ``m``
        and is added to its level and every finer level. A level is filled
        until the strokes of steps ``<= m`` (its own and those inherited from
        coarser levels) cover ``m / M * max_coverage`` of its texels.
        """
        for lv in reversed(range(self.n_levels)):
            texels = self.sizes[lv] ** 2
            # Stop within half a shortest stroke of the target, so the error
            # is balanced (matters at coarse levels, where one stroke is a
            # few percent of the texels).
            full = False
            for m in range(1, TONE_STEPS + 1):
                min_len = self._min_length(m)
                slack = 0.5 * self.rows * min_len / (1 << lv)
                target = m / TONE_STEPS * self.max_coverage * texels
                failures = 0
                added = 0
                while (have := self.band_count[lv][: m + 1].sum()) < target - slack:
                    t = 1.0 - (m - 1 + self.rng.random()) / TONE_STEPS
                    if self._try_add(lv, m, t, target - have, min_len, TIGHT * m / TONE_STEPS):
                        failures = 0
                        added += 1
                    else:
                        failures += 1
                        if failures >= MAX_FAILURES:
                            # Jammed for this stroke length: go on to the next
                            # step (shorter strokes); give up if nothing fit.
                            full = added == 0 and min_len <= self._min_length(m + 1)
                            break
                if full:
                    break
            if full:
                achieved = self.band_count[lv].sum() / texels
                warnings.warn(
                    f"stroke texture level {lv} is full at coverage {achieved:.3f} "
                    f"(target {self.max_coverage:.3f})",
                    RuntimeWarning,
                    stacklevel=4,
                )

    def rgba(self) -> tuple[np.ndarray, ...]:
        """The levels as read-only ``(S_l, S_l, 4)`` uint8 RGBA arrays."""
        out = []
        for ink, alpha in zip(self.ink, self.alpha, strict=True):
            level = np.stack([ink, ink, ink, alpha], axis=-1)
            level.setflags(write=False)
            out.append(level)
        return tuple(out)

    # -- one candidate ------------------------------------------------------------
    def _path(
        self, lv: int, anchor: float, curve: tuple[float, float, float, float, float]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rasterize the candidate's centre line at level ``lv`` over a whole turn.

        Returns, per column of the level, the offset ``x`` (level-0 texels,
        in ``[-S/2, S/2)``) of the column centre from the anchor, the rows
        the stroke covers there (``rows`` texels, wrapped), and the column
        index. ``x`` is common to all levels: a stroke spans the columns
        whose ``x`` lies in its interval ``(lo, hi)``, at every level.
        """
        v0, slope, amp, wavelength, phase = curve
        s_l = self.sizes[lv]
        half = self.size / 2
        cols = np.arange(s_l)
        x = ((cols + 0.5) * (1 << lv) - anchor + half) % self.size - half
        wave = np.sin(2 * np.pi * x / wavelength + phase) - np.sin(phase)
        v = v0 + slope * x / self.size + amp * wave
        start = np.ceil(v * s_l - self.rows / 2 - 0.5).astype(np.int64)
        rows = (start[:, None] + np.arange(self.rows)) % s_l
        return x, rows, cols

    def _min_length(self, m: int) -> float:
        """Shortest stroke (level-0 texels) at tone step ``m``: shorter fill strokes at dark tones."""
        frac = min(1.0, max(0.0, (m / TONE_STEPS - FILL_FROM) / (1 - FILL_FROM)))
        return self.size * (MIN_LENGTH + frac * (MIN_FILL_LENGTH - MIN_LENGTH))

    def _slope(self, v: float) -> float:
        """Slope dv/du of a stroke through height ``v``: smooth field plus jitter."""
        amp, phase = self.field
        k = np.arange(1, 3)
        smooth = float(np.sum(amp * np.sin(2 * np.pi * k * v + phase))) / 2
        return MAX_SLOPE * (FIELD * smooth + (1 - FIELD) * float(self.rng.uniform(-1, 1)))

    def _candidate(self, lv: int, need: float, min_len: float, tight: float) -> tuple[float, tuple] | None:
        """Draw one random stroke for level ``lv`` and score it (or None if it cannot fit).

        A random column of the level is picked and the stroke's rows there are
        put into a free vertical gap (snapped next to a neighbour with
        probability ``TIGHT``). Along the centre line, the free stretch around
        that column bounds the stroke, which is trimmed to fit; a stretch
        shorter than the shortest stroke rejects the candidate. The score is
        the length, reduced where the stroke would leave a gap between it and
        a neighbour too narrow for any later stroke (a dead gap), since such
        gaps cap the reachable coverage.
        """
        rng = self.rng
        size = self.size
        s_l = self.sizes[lv]
        n = self.rows
        col = int(rng.integers(s_l))
        free = ~self.blocked[lv][:, col]
        fits = np.ones(s_l, bool)
        for k in range(n):
            fits &= np.roll(free, -k)
        starts = np.flatnonzero(fits)
        if starts.size == 0:
            return None
        walls = np.flatnonzero(~free)
        if walls.size:
            # Free rows between a start's stroke and the walls above / below.
            ext = np.concatenate((walls - s_l, walls, walls + s_l))
            above = starts - ext[np.searchsorted(ext, starts) - 1] - 1
            below = ext[np.searchsorted(ext, starts + n - 1)] - (starts + n - 1) - 1
            clearance = np.minimum(above, below)
            if rng.random() < tight:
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
        anchor = (col + 0.5) * (1 << lv)
        wanted = float(rng.uniform(MIN_LENGTH, MAX_LENGTH)) * size
        # Do not overshoot the level's target by much more than needed.
        wanted = min(wanted, max(min_len, need / n * (1 << lv)))

        x, rows, cols = self._path(lv, anchor, curve)
        blocked = self.blocked[lv]
        bad = blocked[rows, cols[:, None]].any(axis=1)
        bx = x[bad]
        # All x lie on the half-texel lattice; the ends lo, hi sit between.
        left = bx[bx < 0]
        right = bx[bx > 0]
        bl = float(left.max()) if left.size else -size / 2 - 0.5
        br = float(right.min()) if right.size else size / 2
        length = math.floor(2 * min(wanted, br - bl - 0.5, self.max_len)) / 2
        if length < min_len:
            return None
        # lo = bl + 0.25 + k/2 with lo < 0 < lo + length and lo + length < br.
        k_lo = max(0, math.floor(2 * (-length - bl - 0.25)) + 1)
        k_hi = min(math.floor(2 * (br - bl - 0.5 - length)), math.ceil(2 * (-bl - 0.25)) - 1)
        if rng.random() < FLUSH:
            k = k_lo if rng.random() < 0.5 else k_hi
        else:
            k = int(rng.integers(k_lo, k_hi + 1))
        lo = bl + 0.25 + k / 2
        hi = lo + length

        inside = (x > lo) & (x < hi)
        top = rows[inside, 0]
        bottom = rows[inside, -1]
        c = cols[inside]
        reach = np.arange(1, n + 2)
        up = blocked[(top[:, None] - reach) % s_l, c[:, None]]
        down = blocked[(bottom[:, None] + reach) % s_l, c[:, None]]
        # Free rows between the stroke and the next blocked row (n + 1 = plenty).
        gap_up = np.where(up.any(axis=1), up.argmax(axis=1), n + 1)
        gap_down = np.where(down.any(axis=1), down.argmax(axis=1), n + 1)
        dead = ((gap_up >= 2) & (gap_up <= n)).mean() + ((gap_down >= 2) & (gap_down <= n)).mean()
        score = length * (1.0 - DEAD_WEIGHT * dead / 2)
        return score, (anchor, curve, lo, hi)

    def _try_add(
        self, lv: int, m: int, t: float, need: float, min_len: float, tight: float
    ) -> bool:
        """Add the best of ``CANDIDATES`` random strokes to level ``lv`` and all finer levels.

        Returns False (a failed try) when no candidate fits.
        """
        best = None
        for _ in range(CANDIDATES):
            cand = self._candidate(lv, need, min_len, tight)
            if cand is not None and (best is None or cand[0] > best[0]):
                best = cand
        if best is None:
            return False
        anchor, curve, lo, hi = best[1]
        paths = []
        for level in range(lv + 1):
            x, rows, cols = self._path(level, anchor, curve)
            inside = (x > lo) & (x < hi)
            r = rows[inside]
            c = np.broadcast_to(cols[inside, None], r.shape)
            if level < lv and self.blocked[level][r, c].any():
                return False  # rounding at a finer level would break the gap
            paths.append((level, r, c))

        ink = int(self.rng.integers(INK_RANGE[0], INK_RANGE[1] + 1))
        alpha = int(np.clip(round(t * 255), 1, 255))
        sid = self.n_strokes
        self.n_strokes += 1
        for level, r, c in paths:
            self.alpha[level][r, c] = alpha
            self.ink[level][r, c] = ink
            self.ids[level][r, c] = sid
            self.band_count[level][m] += r.size
            s_l = self.sizes[level]
            blocked = self.blocked[level]
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    blocked[(r + dr) % s_l, (c + dc) % s_l] = True
        return True
