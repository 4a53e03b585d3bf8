"""Twin of glsl/brush.comp: uni-coloured strokes from an offset brush texture, in float64.

Besides the picture it can return, per pixel, how far the shader's decisions are from
flipping (the margin, for the bounded-tie check of tests/reference_bounds.py) and which
stroke painted it (for the colour-constancy tests). Decisions and their margins:

- the texel under ``Tex * scale`` (a texel boundary between two different strokes, or a
  stroke and a gap): float32 rounds ``Tex * scale`` by up to an ulp, so these margins are
  scaled to TIE units: a margin of TIE (1e-4) is TIE_ULPS float32 ulps of the coordinate;
- the level (``lod`` against ``k + 0.5``, where the two levels hold different strokes);
- the anchor's pixel (``pixel + J^-1 offset`` against pixel boundaries, the reach limit),
  where the colour or the light is read there;
- with `tone`, the anchor's intensity against the stroke's threshold.
A decision that cannot change the picture (both sides the same stroke) has no margin.
"""

from __future__ import annotations

import numpy as np

from vkhatch.model.effects import ANCHOR_STEPS, MAX_ANCHOR_REACH, SOURCE_SCREEN, colour_source
from vkhatch.model.light import Lighting
from vkhatch.reference.lighting import unclamped_light_surface, view_position
from vkhatch.reference.outline import lattice_value
from vkhatch.reference.sampling import stroke_lod
from vkhatch.textures.brush_texture import BrushTexture

TIE = 1e-4  # the tests' tie threshold (tests/reference_bounds.py EPSILON)
TIE_ULPS = 4.0  # float32 ulps of the brush coordinate a texel decision may be off by
WHITE = np.full((1, 1, 4), 255, np.uint8)


def mesh_color(texture: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear, wrapping read of the mesh's texture (H, W, 4 uint8) at uv (N, 2): (N, 3)."""
    height, width = texture.shape[:2]
    texels = texture[..., :3].astype(np.float64) / 255.0
    p = (uv - np.floor(uv)) * np.array([width, height]) - 0.5
    cell = np.floor(p)
    f = p - cell
    i = cell.astype(np.int64)
    x0, x1 = i[:, 0] % width, (i[:, 0] + 1) % width
    y0, y1 = i[:, 1] % height, (i[:, 1] + 1) % height
    fx, fy = f[:, :1], f[:, 1:]
    top = texels[y0, x0] * (1 - fx) + texels[y0, x1] * fx
    bottom = texels[y1, x0] * (1 - fx) + texels[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def _ulp32(x: np.ndarray) -> np.ndarray:
    return np.spacing(np.maximum(np.abs(x), 1.0).astype(np.float32)).astype(np.float64)


def _texel_margin(ids: np.ndarray, texel: np.ndarray, p: np.ndarray, s: int) -> np.ndarray:
    """Distance (texels) of p to the nearest boundary across which the stroke changes (inf if none)."""
    frac = p - np.floor(p)
    step = np.where(frac < 0.5, -1, 1)
    dist = np.minimum(frac, 1.0 - frac)
    own = ids[texel[:, 1], texel[:, 0]]
    nx = (texel[:, 0] + step[:, 0]) & (s - 1)
    ny = (texel[:, 1] + step[:, 1]) & (s - 1)
    margin = np.full(len(p), np.inf)
    margin = np.where(ids[texel[:, 1], nx] != own, np.minimum(margin, dist[:, 0]), margin)
    margin = np.where(ids[ny, texel[:, 0]] != own, np.minimum(margin, dist[:, 1]), margin)
    return np.where(ids[ny, nx] != own, np.minimum(margin, dist.max(axis=1)), margin)


def _shade(base: np.ndarray, intensity: np.ndarray, highlight: np.ndarray, light: float) -> np.ndarray:
    lit = np.clip(base, 0.0, 1.0) * (1.0 + (np.clip(intensity, 0, 1) - 1.0) * light)[:, None]
    return np.clip(lit + light * np.clip(highlight, 0, 1)[:, None], 0.0, 1.0)


def brush_lookup(texture: BrushTexture, uv: np.ndarray, deriv: np.ndarray, scale: float) -> dict:
    """The shader's brush-texture lookup at UVs (N, 2) with derivatives (N, 4): the level
    (the nearest to the level of detail), the texel under Tex * scale, its values and
    stroke id, and the seed's offset as written,
        offset = (offset_texture(Tex * scale).xy - 0.5) * offset_scale / scale,
    the lookup continued linearly inside the stroke from the texel's centre (its value
    there is the texel's). Also the texel and level margins (module docstring)."""
    os_ = np.asarray(texture.offset_scale, np.float64)
    size, levels = texture.size, len(texture.levels)
    n = len(uv)
    lod = stroke_lod(deriv * scale, size, levels)
    level = np.minimum(np.floor(lod + 0.5).astype(np.int64), levels - 1)
    t = uv * scale
    f = t - np.floor(t)
    texel = np.zeros((n, 2), np.int64)
    values = np.zeros((n, 4))
    ids = np.full(n, -1, np.int64)
    margin = np.full(n, np.inf)
    for lv in range(levels):
        m = level == lv
        if not m.any():
            continue
        s = size >> lv
        p = f[m] * s
        texel[m] = np.floor(p).astype(np.int64) & (s - 1)
        values[m] = texture.levels[lv][texel[m, 1], texel[m, 0]]
        ids[m] = texture.ids[lv][texel[m, 1], texel[m, 0]]
        tol = TIE_ULPS * _ulp32(t[m]).max(axis=1) * s
        margin[m] = np.minimum(margin[m], TIE * _texel_margin(texture.ids[lv], texel[m], p, s) / tol)

    def stroke_at(lv_array: np.ndarray) -> np.ndarray:
        out = np.full(n, -1, np.int64)
        for lv in range(levels):
            m = lv_array == lv
            s = size >> lv
            q = np.floor(f[m] * s).astype(np.int64) & (s - 1)
            out[m] = texture.ids[lv][q[:, 1], q[:, 0]]
        return out

    # The level decision matters where the two levels around lod give different strokes.
    lo = np.floor(lod).astype(np.int64)
    hi = np.minimum(lo + 1, levels - 1)
    differs = (hi != lo) & (stroke_at(lo) != stroke_at(hi))
    margin = np.where(differs, np.minimum(margin, np.abs(lod - lo - 0.5)), margin)
    centre = (texel + 0.5) / (size >> level).astype(np.float64)[:, None]
    lookup = values[:, :2] - (f - centre) / os_
    offset = (lookup - 0.5) * os_ / scale
    return {"level": level, "texel": texel, "values": values, "ids": ids, "offset": offset, "centre": centre,
            "margin": margin}  # fmt: skip


def anchor_pixels(gbuffer: dict[str, np.ndarray], rows: np.ndarray, cols: np.ndarray, new_tex: np.ndarray):
    """Twin of the shader's anchor_pixel(): Newton steps q += J(q)^-1 (newTex - uv(q)) from
    each pixel (rows, cols) to the pixel whose UV is nearest to its newTex; of the settling
    pixels of the 2x2 around the anchor, the one whose own step is shortest (ties by row
    order); of two pixels stepping
    to each other the first in row order; the pixel itself where a step fails or the steps
    do not settle. Returns (x, y, margin): the margin is the smallest distance of any
    rounding, reach test or comparison from flipping, in pixels."""
    normal, uv_all = gbuffer["normal"], gbuffer["uv"][..., :2].astype(np.float64)
    deriv_all = gbuffer["uv_deriv"].astype(np.float64)
    height, width = normal.shape[:2]

    def on_mesh(x, y):
        inside = (x >= 0) & (x < width) & (y >= 0) & (y < height)
        out = np.zeros(len(x), bool)
        out[inside] = normal[y[inside], x[inside], 3] > 0.5
        return out

    def step_toward(x, y, target):
        d = deriv_all[y, x]
        o = target - uv_all[y, x]
        det = d[:, 0] * d[:, 3] - d[:, 2] * d[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            dp = (
                np.stack([d[:, 3] * o[:, 0] - d[:, 2] * o[:, 1], d[:, 0] * o[:, 1] - d[:, 1] * o[:, 0]], 1)
                / det[:, None]
            )
            reach = np.abs(dp).max(axis=1)
            ok = (np.abs(det) >= 1e-30) & (reach <= MAX_ANCHOR_REACH)
        dp = np.where(ok[:, None], dp, 0.0)
        frac = dp + 0.5 - np.floor(dp + 0.5)
        margin = np.minimum(np.minimum(frac, 1.0 - frac).min(axis=1), np.abs(reach - MAX_ANCHOR_REACH))
        return dp, ok, np.where(np.isfinite(margin), margin, np.inf)

    def first_in_rows(ax, ay, bx, by):
        return (ay < by) | ((ay == by) & (ax < bx))

    n = len(rows)
    qx, qy = cols.copy(), rows.copy()
    px, py = np.full(n, -1), np.full(n, -1)  # the previous pixel
    result_x, result_y = cols.copy(), rows.copy()
    active = np.ones(n, bool)
    margin = np.full(n, np.inf)
    for _ in range(ANCHOR_STEPS):
        idx = np.nonzero(active)[0]
        if not len(idx):
            break
        x, y, target = qx[idx], qy[idx], new_tex[idx]
        dp, ok, m = step_toward(x, y, target)
        margin[idx] = np.minimum(margin[idx], m)
        step = np.floor(dp + 0.5).astype(np.int64)
        settled = ok & (step == 0).all(axis=1)
        # Settled: of the 2x2 pixels around the anchor, the settling one with the shortest own step.
        chosen_x, chosen_y = x.copy(), y.copy()
        shortest = np.abs(dp).max(axis=1)
        block = np.floor(dp).astype(np.int64)
        for j in range(4):
            bx, by = x + block[:, 0] + (j & 1), y + block[:, 1] + (j >> 1)
            c = np.nonzero(settled & ((bx != x) | (by != y)) & on_mesh(bx, by))[0]
            if not len(c):
                continue
            db, ok_b, m_b = step_toward(bx[c], by[c], target[c])
            also = ok_b & (np.floor(db + 0.5) == 0).all(axis=1)
            length = np.abs(db).max(axis=1)
            margin[idx[c]] = np.minimum(
                margin[idx[c]], np.where(also, np.minimum(m_b, np.abs(length - shortest[c])), m_b)
            )
            wins = also & (
                (length < shortest[c])
                | ((length == shortest[c]) & first_in_rows(bx[c], by[c], chosen_x[c], chosen_y[c]))
            )
            w = c[wins]
            chosen_x[w], chosen_y[w], shortest[w] = bx[w], by[w], length[wins]
        result_x[idx[settled]], result_y[idx[settled]] = chosen_x[settled], chosen_y[settled]
        # Two pixels stepping to each other: the first in row order.
        sx, sy = x + step[:, 0], y + step[:, 1]
        back = ok & ~settled & (sx == px[idx]) & (sy == py[idx])
        first = first_in_rows(x, y, px[idx], py[idx])
        result_x[idx[back]] = np.where(first, x, px[idx])[back]
        result_y[idx[back]] = np.where(first, y, py[idx])[back]
        moving = ok & ~settled & ~back & on_mesh(sx, sy)
        px[idx[moving]], py[idx[moving]] = x[moving], y[moving]
        qx[idx[moving]], qy[idx[moving]] = sx[moving], sy[moving]
        active[idx[~moving]] = False  # settled, or failed (then the pixel itself)
    return result_x, result_y, margin


def brush(
    gbuffer: dict[str, np.ndarray],
    picture: np.ndarray,
    texture: BrushTexture,
    style,
    lighting: Lighting,
    mesh_texture: np.ndarray | None = None,
    return_margin: bool = False,
    return_strokes: bool = False,
):
    """The picture (float64 RGB in [0, 1], what the passes before wrote) with the brush pass
    drawn over it. `mesh_texture`: the mesh's own texture (None: the 1x1 white the raster
    pass binds without one; "auto" colours then come from the screen). Returns the picture,
    plus the margins (H, W; inf where no decision) with `return_margin`, plus with
    `return_strokes` a dict: "id" (H, W) the stroke of each painted pixel (-1 elsewhere) and
    "tile" (H, W, 2) the repeat of the brush texture its anchor lies in (with the id, a
    stroke on the surface)."""
    b = style.brush
    tex = WHITE if mesh_texture is None else np.asarray(mesh_texture)
    source = colour_source(b, mesh_texture is not None)
    os_ = np.asarray(texture.offset_scale, np.float64)
    size = texture.size
    normal = gbuffer["normal"].astype(np.float64)
    height, width = normal.shape[:2]
    covered = normal[..., 3] > 0.5
    rows, cols = np.nonzero(covered)
    uv = gbuffer["uv"][covered][:, :2].astype(np.float64)
    deriv = gbuffer["uv_deriv"][covered].astype(np.float64)
    depth = gbuffer["depth"][..., 0].astype(np.float64)

    look = brush_lookup(texture, uv, deriv, b.scale)
    level, texel, values, ids, offset, centre = (
        look[k] for k in ("level", "texel", "values", "ids", "offset", "centre")
    )
    margin = look["margin"]
    in_stroke = values[:, 3] > 0.5
    new_tex = uv + offset

    qx, qy, anchor_margin = anchor_pixels(gbuffer, rows, cols, new_tex)
    if source == SOURCE_SCREEN or b.light > 0.0 or b.tone:  # the anchor's pixel is read
        margin = np.where(in_stroke, np.minimum(margin, anchor_margin), margin)

    def lit(px, py):
        positions = view_position(np.stack([px, py], 1).astype(np.float64), (width, height), depth[py, px],
                                  lighting.view_tan)  # fmt: skip
        return unclamped_light_surface(normal[py, px, :3], positions, style.ambient, lighting)

    intensity, highlight = lit(qx, qy)
    painted = in_stroke.copy()
    if b.tone:
        painted &= np.clip(intensity, 0, 1) < values[:, 2]
        margin = np.where(in_stroke, np.minimum(margin, np.abs(intensity - values[:, 2])), margin)

    base_color = gbuffer["base_color"].astype(np.float64) / 255.0 if source == SOURCE_SCREEN else None
    material = np.asarray(lighting.material.color, np.float64)
    if source == SOURCE_SCREEN:
        base = base_color[qy, qx, :3]
    else:
        base = material * mesh_color(tex, new_tex)
    if b.jitter > 0.0:
        a = centre + (values[:, :2] - 0.5) * os_
        a = a - np.floor(a)
        j = np.floor(a * size).astype(np.int64) & (size - 1)
        noise = np.stack([lattice_value(j[:, 0] + dx, j[:, 1] + dy) for dx, dy in ((0, 0), (7717, 3371), (15434, 6742))],
                         axis=1)  # fmt: skip
        base = base + b.jitter * (noise - 0.5)
    paint = _shade(base, intensity, highlight, b.light)

    out = np.asarray(picture, np.float64).copy()
    before = out[rows, cols]
    result = before.copy()
    result[painted] = paint[painted] * (before[painted] if b.hatching else 1.0)
    if b.ground == "surface":
        ground = ~painted
        own = base_color[rows, cols, :3] if source == SOURCE_SCREEN else material * mesh_color(tex, uv)
        gi, gh = lit(cols, rows)
        ground_paint = _shade(own, gi, gh, b.light)
        result[ground] = ground_paint[ground] * (before[ground] if b.hatching else 1.0)
    out[rows, cols] = result
    extras = []
    if return_margin:
        full = np.full((height, width), np.inf)
        full[rows, cols] = margin
        extras.append(full)
    if return_strokes:
        stroke = np.full((height, width), -1, np.int64)
        stroke[rows[painted], cols[painted]] = ids[painted]
        tile = np.zeros((height, width, 2), np.int64)
        tile[rows, cols] = np.floor(new_tex * b.scale).astype(np.int64)
        extras.append({"id": stroke, "tile": tile})
    return (out, *extras) if extras else out
