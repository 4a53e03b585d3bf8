"""Offset brush textures (Buchin & Walther, "Stroke Colors & Pointillism", Figure 7).

Strokes of one or more brushes (vkhatch/textures/brushes.py) are placed over a tiling
texture in priority order. Every texel of a stroke stores its offset to the stroke's
**anchor**, a point of the stroke, so that a shader reading the base colour at

    offset = (offset_texture(Tex * scale).xy - 0.5) * offset_scale.xy / scale
    newTex = Tex + offset

reads the same colour for every texel of the stroke. Channels of each texel (float32):

* R, G: ``0.5 + (anchor - texel centre) / offset_scale`` along u (columns) and v (rows):
  the seed's encoding, black (0) to white (1) across the brush's maximal relative width and
  height ``offset_scale``. A stroke of relative size ``s`` (of ``sizes``) reaches at most
  ``s * offset_scale / 2`` from its anchor, so its values lie in ``[0.5 - s/2, 0.5 + s/2]``:
  smaller brushes use a smaller interval, as the seed prescribes;
* B: the stroke's threshold (priority) in (0, 1]: the first stroke placed has 1, later ones
  less, in proportion to the coverage placed before them (a tone: strokes whose threshold
  exceeds an intensity cover about ``1 - intensity`` of what all strokes cover);
* A: the mask, 1 on a stroke's texels, 0 in the gaps between strokes.

A texel belongs to one stroke only: a stroke placed later goes *under* the earlier ones and
keeps only the texels still free, and it is kept only if it gets its own anchor texel and
at least ``1 - overlap`` of its area. So every anchor lies inside its own stroke.

**Mip levels are generated, not filtered**: a filtered offset is a wrong offset (the mean
of two strokes' offsets points to neither anchor). Every level is rasterized from the same
strokes, in the same order, at its own resolution, each texel holding the exact offset from
its own centre to its stroke's anchor; the anchors are the same points on every level (the
centres of level-0 texels), so a stroke has one colour at any level of detail. A stroke
that does not get its anchor texel on a coarser level (an earlier stroke took it) is absent
from that level.

Layouts: ``"scatter"`` places strokes at random points (larger sizes first, each size up to
its share of ``coverage``); ``"grid"`` places one tile per cell of a jittered grid of pitch
``offset_scale`` (a cell may hold 2x2 or more smaller tiles when ``sizes`` has smaller
entries), which with the ``tile`` brush gives a mosaic with grout. Strokes are rotated by
up to ``angle`` degrees, following a smooth periodic flow field plus a little noise.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from vkhatch.checks import finite, integer, vector
from vkhatch.errors import InputError
from vkhatch.textures.brushes import Brush, brush

LAYOUTS = ("scatter", "grid")
MAX_SIZES = 4
MIN_STROKE_TEXELS = 3.0  # the smallest stroke spans at least this many level-0 texels
_MAX_FAILURES = 600  # scatter: consecutive rejected candidates before a size gives up


@dataclass(frozen=True, eq=False)
class BrushTexture:
    """A tiling offset brush texture with generated (not filtered) mip levels.

    ``levels[l]``: (S >> l, S >> l, 4) float32, channels as in the module docstring;
    ``ids[l]``: (S >> l, S >> l) int32, the stroke of each texel (-1 in the gaps);
    per stroke (in priority order): ``anchors`` (n, 2) in texture units [0, 1) as (u, v),
    ``thresholds`` (n,), ``sizes`` (n,) relative sizes, ``brushes`` (n,) brush indices.
    Arrays are read-only (textures are cached and shared); equality is identity."""

    levels: tuple[np.ndarray, ...]
    ids: tuple[np.ndarray, ...]
    anchors: np.ndarray
    thresholds: np.ndarray
    sizes: np.ndarray
    brushes: np.ndarray
    offset_scale: tuple[float, float]
    seed: int

    @property
    def size(self) -> int:
        return int(self.levels[0].shape[0])

    @property
    def stroke_count(self) -> int:
        return len(self.anchors)

    def coverage(self, level: int = 0) -> float:
        """Fraction of the texels of a level that belong to a stroke."""
        return float(np.mean(self.ids[level] >= 0))

    def decoded_anchors(self, level: int = 0) -> np.ndarray:
        """(S, S, 2): the anchor each texel's offset points to, in texture units, wrapped
        into [0, 1) (NaN in the gaps): what a shader gets from the offsets."""
        texels = self.levels[level].astype(np.float64)
        s = texels.shape[0]
        ys, xs = np.mgrid[0:s, 0:s]
        centre = np.stack([(xs + 0.5) / s, (ys + 0.5) / s], axis=-1)
        anchor = centre + (texels[..., :2] - 0.5) * np.asarray(self.offset_scale)
        anchor = anchor - np.floor(anchor)
        anchor[texels[..., 3] < 0.5] = np.nan
        return anchor


def check_brush_arguments(
    size, n_levels, sizes, offset_scale, layout, coverage, overlap, angle, seed
) -> tuple[int, int, tuple[float, ...], tuple[float, float], str, float, float, float, int]:
    size, n_levels, seed = (
        integer("brush texture_size", size),
        integer("brush texture_levels", n_levels),
        integer("brush seed", seed),
    )
    if not 64 <= size <= 2048 or size & (size - 1):
        raise InputError(f"brush texture_size must be a power of two from 64 to 2048, got {size}")
    most = (size // 16).bit_length()  # the coarsest level keeps 16 texels
    if not 1 <= n_levels <= most:
        raise InputError(f"brush texture_levels must be 1 to {most} for texture_size {size}, got {n_levels}")
    if isinstance(sizes, (int, float)):
        sizes = (sizes,)
    if not isinstance(sizes, (tuple, list)) or not 1 <= len(sizes) <= MAX_SIZES:
        raise InputError(f"brush sizes must be 1 to {MAX_SIZES} numbers in (0, 1], got {sizes!r}")
    sizes = tuple(sorted((finite("brush size", s, 0.0, 1.0) for s in sizes), reverse=True))
    if sizes[-1] <= 0.0:
        raise InputError(f"brush sizes must be in (0, 1], got {sizes!r}")
    offset_scale = vector("brush offset_scale", offset_scale, 2)
    if not all(0.0 < v <= 0.5 for v in offset_scale):
        raise InputError(f"brush offset_scale must be two numbers in (0, 0.5], got {offset_scale!r}")
    coarsest = size >> (n_levels - 1)
    if min(offset_scale) * coarsest < 1.0:
        raise InputError(
            f"brush offset_scale {min(offset_scale):g} is under one texel of the coarsest level "
            f"({coarsest} texels): use fewer texture_levels or a larger offset_scale"
        )
    if sizes[-1] * min(offset_scale) * size < MIN_STROKE_TEXELS:
        raise InputError(
            f"the smallest brush ({sizes[-1]:g} x offset_scale {min(offset_scale):g}) spans under "
            f"{MIN_STROKE_TEXELS:g} texels of a {size}-texel texture"
        )
    if layout not in LAYOUTS:
        raise InputError(f"brush layout must be one of {', '.join(LAYOUTS)}, got {layout!r}")
    coverage = finite("brush coverage", coverage, 0.0, 1.0)
    if coverage <= 0.0:
        raise InputError(f"brush coverage must be in (0, 1], got {coverage!r}")
    overlap = finite("brush overlap", overlap, 0.0, 0.95)
    angle = finite("brush angle", angle, 0.0, 90.0)
    return size, n_levels, sizes, offset_scale, layout, coverage, overlap, angle, seed


def make_brush_texture(
    shapes: tuple[str, ...] = ("dot",),
    sizes: tuple[float, ...] = (1.0,),
    offset_scale: tuple[float, float] = (0.08, 0.08),
    size: int = 512,
    n_levels: int = 5,
    layout: str = "scatter",
    coverage: float = 0.6,
    overlap: float = 0.2,
    angle: float = 0.0,
    seed: int = 0,
) -> BrushTexture:
    """Build (or fetch from a cache) a deterministic offset brush texture.

    `shapes`: brush entries (built-in names, ``"text:WORD"``, PNG paths); each stroke draws
    one at random. `sizes`: relative sizes in (0, 1] of ``offset_scale`` (the brush's
    maximal relative width and height, in texture repeats). `coverage`: the fraction of the
    texture the strokes cover (scatter; the grid's is its tiles'). `overlap`: how much of a
    stroke may lie under earlier ones. `angle`: largest rotation in degrees."""
    if isinstance(shapes, str):
        shapes = (shapes,)
    if not isinstance(shapes, (tuple, list)) or not shapes:
        raise InputError(f"a brush texture needs at least one brush, got {shapes!r}")
    loaded = tuple(brush(entry) for entry in shapes)  # bad entries fail here, one line each
    args = check_brush_arguments(size, n_levels, sizes, offset_scale, layout, coverage, overlap, angle, seed)
    return _make_cached(loaded, *args)


@functools.lru_cache(maxsize=8)
def _make_cached(brushes_, size, n_levels, sizes, offset_scale, layout, coverage, overlap, angle, seed) -> BrushTexture:
    builder = _Builder(brushes_, size, n_levels, sizes, offset_scale, overlap, angle, seed)
    if layout == "grid":
        builder.place_grid()
    else:
        builder.place_scatter(coverage)
    return builder.finish()


@dataclass
class _Stroke:
    centre: np.ndarray  # (u, v) in texture units, a level-0 texel centre
    size: float
    angle: float  # radians
    brush: int


class _Builder:
    def __init__(self, brushes_: tuple[Brush, ...], size, n_levels, sizes, offset_scale, overlap, angle, seed):
        self.brushes, self.size, self.n_levels = brushes_, size, n_levels
        self.sizes, self.offset_scale = sizes, np.asarray(offset_scale, np.float64)
        self.overlap, self.max_angle = overlap, math.radians(angle)
        self.rng = np.random.default_rng((seed, 0xB125))
        self.phase = self.rng.random(2) * 2 * math.pi  # of the flow field the strokes' angles follow
        self.seed = seed
        self.strokes: list[_Stroke] = []
        self.claimed: list[int] = []  # level-0 texels each accepted stroke got
        self.ids0 = np.full((size, size), -1, np.int32)
        self.offsets0 = np.zeros((size, size, 2), np.float64)

    # -- geometry -------------------------------------------------------------------------------

    def _angle(self, centre: np.ndarray) -> float:
        if self.max_angle == 0.0:
            return 0.0
        u, v = 2 * math.pi * centre
        flow = math.sin(u + self.phase[0]) * math.cos(v + self.phase[1])  # smooth and periodic
        return self.max_angle * (0.7 * flow + 0.3 * (2.0 * self.rng.random() - 1.0))

    def footprint(self, stroke: _Stroke, s: int):
        """The texels of `stroke` at a level of `s` texels: (rows, cols) wrapped, and their
        offsets anchor - texel centre (unwrapped); the anchor's own texel comes first."""
        b = self.brushes[stroke.brush]
        half_box = stroke.size * self.offset_scale / 2.0
        ex, ey = b.half_extent
        k = min(half_box[0] / ex, half_box[1] / ey)  # texture units per brush pixel
        c = stroke.centre
        lo = np.ceil((c - half_box) * s - 0.5).astype(np.int64)
        hi = np.floor((c + half_box) * s - 0.5).astype(np.int64)
        xs, ys = np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1)
        du, dv = np.meshgrid((xs + 0.5) / s - c[0], (ys + 0.5) / s - c[1])
        cos, sin = math.cos(stroke.angle), math.sin(stroke.angle)
        bu, bv = cos * du + sin * dv, -sin * du + cos * dv  # into the brush's frame
        ax, ay = b.anchor
        px = np.floor(ax + bu / k + 0.5).astype(np.int64)
        py = np.floor(ay - bv / k + 0.5).astype(np.int64)  # brush rows run down, v runs up
        height, width = b.mask.shape
        inside = (px >= 0) & (px < width) & (py >= 0) & (py < height)
        inside[inside] = b.mask[py[inside], px[inside]]
        cols = np.broadcast_to(xs, du.shape)[inside]
        rows = np.broadcast_to(ys[:, None], du.shape)[inside]
        offsets = -np.stack([du[inside], dv[inside]], axis=-1)
        anchor_col, anchor_row = int(math.floor(c[0] * s)), int(math.floor(c[1] * s))
        own = (cols == anchor_col) & (rows == anchor_row)
        anchor_offset = c - (np.array([anchor_col, anchor_row]) + 0.5) / s
        cols = np.concatenate(([anchor_col], cols[~own]))
        rows = np.concatenate(([anchor_row], rows[~own]))
        offsets = np.concatenate((anchor_offset[None], offsets[~own]))
        return rows % s, cols % s, offsets

    # -- placement at level 0 -------------------------------------------------------------------

    def try_place(self, stroke: _Stroke) -> bool:
        col, row = np.floor(stroke.centre * self.size).astype(np.int64)
        if self.ids0[row, col] >= 0:
            return False  # its anchor is taken
        rows, cols, offsets = self.footprint(stroke, self.size)
        free = self.ids0[rows, cols] < 0
        if np.count_nonzero(free) < (1.0 - self.overlap) * len(rows):
            return False
        index = len(self.strokes)
        self.ids0[rows[free], cols[free]] = index
        self.offsets0[rows[free], cols[free]] = offsets[free]
        self.strokes.append(stroke)
        self.claimed.append(int(np.count_nonzero(free)))
        return True

    def _random_centre(self) -> np.ndarray:
        return (self.rng.integers(0, self.size, 2) + 0.5) / self.size

    def place_scatter(self, coverage: float) -> None:
        total = self.size * self.size
        for i, s in enumerate(self.sizes):
            goal = coverage * (i + 1) / len(self.sizes)
            failures = 0
            while sum(self.claimed) < goal * total and failures < _MAX_FAILURES:
                centre = self._random_centre()
                stroke = _Stroke(centre, s, self._angle(centre), int(self.rng.integers(len(self.brushes))))
                failures = 0 if self.try_place(stroke) else failures + 1

    def place_grid(self) -> None:
        """One tile per cell of a jittered grid of pitch offset_scale; a cell may instead hold
        m x m smaller tiles (m = round(1 / size)) for the smaller sizes."""
        cells = np.maximum(1, np.round(1.0 / self.offset_scale)).astype(int)
        pitch = 1.0 / cells
        candidates = []
        for cy in range(cells[1]):
            for cx in range(cells[0]):
                s = self.sizes[int(self.rng.integers(len(self.sizes)))]
                m = max(1, round(1.0 / s))
                sub = pitch / m
                for sy in range(m):
                    for sx in range(m):
                        jitter = (self.rng.random(2) - 0.5) * 0.12 * sub
                        centre = np.array([cx, cy]) * pitch + (np.array([sx, sy]) + 0.5) * sub + jitter
                        centre = (np.floor(np.mod(centre, 1.0) * self.size) + 0.5) / self.size
                        candidates.append((centre, s))
        for j in self.rng.permutation(len(candidates)):  # the priorities: a random order
            centre, s = candidates[j]
            self.try_place(_Stroke(centre, s, self._angle(centre), int(self.rng.integers(len(self.brushes)))))

    # -- levels -----------------------------------------------------------------------------------

    def finish(self) -> BrushTexture:
        n = len(self.strokes)
        if n == 0:
            raise InputError("the brush texture holds no stroke: the brushes are too large to place")
        claimed = np.asarray(self.claimed, np.float64)
        thresholds = 1.0 - (np.cumsum(claimed) - claimed) / claimed.sum()  # 1 for the first stroke
        levels, ids = [], []
        for level in range(self.n_levels):
            s = self.size >> level
            if level == 0:
                id_level, offsets = self.ids0, self.offsets0
            else:
                id_level = np.full((s, s), -1, np.int32)
                offsets = np.zeros((s, s, 2), np.float64)
                for index, stroke in enumerate(self.strokes):
                    rows, cols, off = self.footprint(stroke, s)
                    if id_level[rows[0], cols[0]] >= 0:
                        continue  # an earlier stroke holds its anchor here: absent from this level
                    free = id_level[rows, cols] < 0
                    id_level[rows[free], cols[free]] = index
                    offsets[rows[free], cols[free]] = off[free]
            texels = np.zeros((s, s, 4), np.float32)
            mask = id_level >= 0
            texels[..., :2] = np.where(mask[..., None], 0.5 + offsets / self.offset_scale, 0.0)
            texels[..., 2] = np.where(mask, thresholds[np.maximum(id_level, 0)], 0.0)
            texels[..., 3] = mask
            texels.setflags(write=False)
            id_level = id_level.copy()
            id_level.setflags(write=False)
            levels.append(texels)
            ids.append(id_level)
        arrays = (
            np.array([st.centre for st in self.strokes]),
            thresholds,
            np.array([st.size for st in self.strokes]),
            np.array([st.brush for st in self.strokes]),
        )
        for a in arrays:
            a.setflags(write=False)
        return BrushTexture(
            levels=tuple(levels), ids=tuple(ids), anchors=arrays[0], thresholds=arrays[1], sizes=arrays[2],
            brushes=arrays[3], offset_scale=tuple(float(v) for v in self.offset_scale), seed=self.seed,
        )  # fmt: skip
