"""Tone fidelity: the hatched tone on a lit plane against each style's target.

Measured by vkhatch/app/tone.py at 0.5 to 16 texels per pixel over 21 intensities (one light
along the normal, ambient 0). Goals for every preset that hatches (brush-only presets,
pointillism, mosaic and oil, paint shaded colours without thresholding and are not held to
a tone curve), on the plane whose blocks meet the texels at a spread of sub-texel phases
(averaged over phases): mean absolute error <= 0.03 and maximum <= 0.08 against the style's
target, monotone in the intensity, continuous in the level of detail (<= 0.03 per tenth of
a level), and a darkest tone of at most 0.15 (hatch, ink, charcoal) or 0.35 (the others),
which no preset may dodge by declaring a lighter floor. With the whole plane at one phase,
the worst of tone.PHASES, (0, 0) and (1/2, 1/2): the same error goals, and the numbers
docs/styles.md (Tone) shows for it, within DOC_MARGIN, for the cells measured here (the
16-texel column, hatch at 1 texel per pixel, the level-of-detail table)."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
from reference_bounds import EPSILON

from vkhatch.app.tone import (
    DENSITIES,
    INTENSITIES,
    MAGNIFIED,
    PHASES,
    lod_steps,
    lod_sweep,
    measure_stroke_widths,
    phase_report,
    ramp_gbuffer,
    stroke_widths,
    tone_report,
    width_style,
)
from vkhatch.errors import InputError
from vkhatch.io.style_file import load_style_file
from vkhatch.model.presets import PRESETS, darkest_goal
from vkhatch.model.style import DEFAULT_APPLICATIONS, HatchingStyle, tone_intervals
from vkhatch.model.tone import needed_coverage, target_tone
from vkhatch.textures import stroke_texture as st
from vkhatch.textures.stroke_lookup import LOOKUP_GAP, LOOKUP_OVERSHOOT

TONED = [name for name, style in PRESETS.items() if style.draws_hatching]
GOALS = {name: darkest_goal(name) for name in TONED}
MAE, MAX_ERROR, LOD_STEP = 0.03, 0.08, 0.03
#: Largest plane measured here (pixels): whole tiles from 1 texel per pixel on; at 0.5 a
#: stratified quarter of the tile (its sampling error is about 0.01; tools/tone_figure.py
#: measures the whole tile there too).
PLANE = 512
STYLES_DOC = Path(__file__).resolve().parents[1] / "docs" / "styles.md"
#: How far a measured number may be from the one docs/styles.md shows for it.
DOC_MARGIN = 0.005
#: The cells of the per-phase table measured here: every preset at 16 texels per pixel (the
#: lookup presets' worst), and hatch at 1 (256- and 512-pixel planes: whole tiles).
PHASE_CELLS = {name: (16.0,) for name in TONED} | {"hatch": (1.0, 16.0)}


def doc_table(header: str) -> dict[str, list[float]]:
    """The numbers of each preset's row in the docs/styles.md table whose header row starts
    with `header`."""
    lines = STYLES_DOC.read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    rows = {}
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0].strip("`")] = [float(c) for c in cells[1:]]
    return rows


PHASE_TABLE = "| preset | 0.5 texels/px |"
LOD_TABLE = "| preset | averaged over phases |"


@pytest.fixture(scope="module")
def reports(gpu):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # coarse levels full: what the tone shows
        return {name: tone_report(PRESETS[name], context=gpu, most=PLANE) for name in TONED}


def _print(name, report):
    for density, mae, worst, darkest in zip(DENSITIES, report.mae, report.max_error, report.darkest, strict=True):
        print(f"{name:9s} {density:5g} texels/px: MAE {mae:.3f}  max {worst:.3f}  darkest {darkest:.3f}")


@pytest.mark.parametrize("name", TONED)
def test_tone_follows_the_target(reports, name):
    report = reports[name]
    _print(name, report)
    assert (report.mae <= MAE).all(), f"{name}: MAE {np.round(report.mae, 3)}"
    assert (report.max_error <= MAX_ERROR).all(), f"{name}: max {np.round(report.max_error, 3)}"
    assert report.monotone.all(), f"{name}: tone falls as the intensity rises"
    assert (report.measured[:, -1] > 0.99).all()  # fully lit: paper


@pytest.mark.parametrize("name", TONED)
def test_darkest_tone_reaches_the_goal(reports, name):
    """Every preset reaches its goal at every density, and declares no lighter floor for it."""
    assert PRESETS[name].tone_floor <= GOALS[name]
    darkest = reports[name].darkest
    assert darkest.max() <= GOALS[name], f"{name}: darkest {np.round(darkest, 3)}"


@pytest.mark.parametrize("name", TONED)
def test_tone_at_one_phase_is_what_the_docs_say(gpu, name):
    """The whole plane at (0, 0), then at (1/2, 1/2): the worst of the two meets the error
    goals, and is docs/styles.md's per-phase table at the cells measured (PHASE_CELLS)."""
    densities = PHASE_CELLS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        report = phase_report(PRESETS[name], densities, phases=PHASES, context=gpu, most=PLANE)
    documented = doc_table(PHASE_TABLE)[name]
    for density, worst, mae, phase in zip(densities, report.max_error, report.mae, report.worst_phase, strict=True):
        shown = documented[DENSITIES.index(density)]
        print(f"{name} {density:g} texels/px, worst phase {phase}: max {worst:.3f} (docs {shown}), MAE {mae:.3f}")
        assert abs(worst - shown) <= DOC_MARGIN, f"{name} at {density:g} texels/px: {worst:.3f}, docs say {shown}"
        assert mae <= min(MAE, documented[-1] + DOC_MARGIN)
    assert (report.max_error <= MAX_ERROR).all()


@pytest.mark.parametrize("name", TONED)
def test_tone_is_continuous_in_the_level_of_detail(gpu, name):
    """Swept through four levels in tenths of a level (across the integers), at three
    intensities (tone.lod_steps): averaged over phases the tone changes by at most 0.03 per
    step; averaged and at each phase, by what docs/styles.md's table shows."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        tones = lod_sweep(PRESETS[name], (None, *PHASES), context=gpu)
    steps = lod_steps(tones)
    documented = doc_table(LOD_TABLE)[name]
    print(f"{name}: largest change per tenth of a level, averaged and at {PHASES}: {np.round(steps, 3)}"
          f" (docs {documented})")  # fmt: skip
    assert steps[0] <= LOD_STEP
    assert np.abs(steps - documented).max() <= DOC_MARGIN
    assert (tones[:, :, 0] < 0.9).all()  # strokes are drawn at all


def test_a_declared_curve_is_measured_and_met(gpu, tmp_path):
    """A style file's tone_floor and tone_curve rebuild its applications for that target."""
    path = tmp_path / "gamma.toml"
    path.write_text('base = "hatch"\ntone_floor = 0.25\ntone_curve = 1.6\n')
    style = load_style_file(path)
    assert (style.tone_floor, style.tone_curve) == (0.25, 1.6)
    assert style.applications != PRESETS["hatch"].applications
    assert target_tone(style, 0.5) == pytest.approx(0.25 + 0.75 * 0.5**1.6)
    report = tone_report(style, densities=(1.0, 4.0), context=gpu)
    print("gamma 1.6:", np.round(report.mae, 3), np.round(report.max_error, 3))
    assert (report.mae <= MAE).all() and (report.max_error <= MAX_ERROR).all()
    linear = tone_report(PRESETS["hatch"], densities=(4.0,), context=gpu)
    assert np.abs(linear.measured[0] - report.target).mean() > 0.05  # the curves differ measurably


def test_bad_tone_keys(tmp_path):
    for text, words in (
        ('tone_curve = "steep"', "tone_curve"),
        ("tone_curve = [1, 2]", "tone_curve"),
        ("tone_floor = 0.95", "tone_floor"),
        ("tone_curve = 0.0", "tone_curve"),
    ):
        path = tmp_path / "bad.toml"
        path.write_text(text + "\n")
        with pytest.raises(InputError, match=words):
            load_style_file(path)
    with pytest.raises(InputError, match="tone_floor"):
        HatchingStyle(tone_floor=-0.1)


def test_intervals_split_the_tone_geometrically():
    intervals = tone_intervals(4, 0.1)
    assert intervals[0][1] == 1.0 and intervals[-1][0] == 0.0
    ends = np.array([end for _, end in intervals] + [0.0])
    assert np.allclose(target_tone(HatchingStyle(tone_floor=0.1), ends), 0.1 ** (np.arange(5) / 4))
    assert [(a.start, a.end) for a in DEFAULT_APPLICATIONS] == list(tone_intervals(4, 0.12))
    # The default coverage is what the default tone needs.
    assert HatchingStyle().coverage == pytest.approx(needed_coverage(HatchingStyle()), abs=0.005)


# -- stroke ends ---------------------------------------------------------------------------------

#: Columns and rows are counted in bands (16 a level, fewer where there are under 10 ends
#: per band: counting noise alone then exceeds twice the mean), on levels with at least
#: MIN_ENDS stroke ends.
MIN_ENDS = 40


def _end_counts(builder: st._Builder, level: int) -> tuple[np.ndarray, np.ndarray]:
    size = builder.sizes[level]
    paths = builder.paths(level)
    bands = int(np.clip(2 * len(paths) // 10, 4, 16))
    cols, rows = np.zeros(bands), np.zeros(bands)
    for path in paths:
        for j in (0, -1):
            cols[path.cols[j] * bands // size] += 1
            rows[(int(path.top[j]) + path.width // 2) % size * bands // size] += 1
    return cols, rows


@pytest.mark.parametrize("scheme", TONED)
def test_stroke_ends_are_spread_evenly(scheme):
    style = PRESETS[scheme]
    gap, overshoot = (1, st.OVERSHOOT) if style.scheme == "threshold" else (LOOKUP_GAP, LOOKUP_OVERSHOOT)
    builder = st._Builder(
        style.texture_size, style.texture_levels, style.stroke_width, style.seed, style.coverage,
        gap=gap, overshoot=overshoot, weigh_ink=style.scheme == "threshold",
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        builder.build()
    checked = 0
    for level in range(style.texture_levels):
        cols, rows = _end_counts(builder, level)
        if cols.sum() < MIN_ENDS:
            continue
        checked += 1
        print(f"{scheme} level {level}: {int(cols.sum())} ends, columns max/mean {cols.max() / cols.mean():.2f}, "
              f"rows {rows.max() / rows.mean():.2f}")  # fmt: skip
        assert cols.max() <= 2 * cols.mean() and rows.max() <= 2 * rows.mean()
    assert checked >= 2


def test_planes_side_by_side_measure_what_they_measure_alone(gpu, monkeypatch):
    """tone.side_by_side: two densities at two phases drawn in one frame give the tones they
    give each in a frame of its own, exactly (the passes work per pixel)."""
    import vkhatch.app.tone as tone

    def measure():
        return tone.measure_phase_tones(PRESETS["pencil"], (1.0, 4.0), (0.2, 0.6), PHASES, context=gpu, edge=64)

    together = measure()
    monkeypatch.setattr(tone, "MOSAIC_EDGE", 64)
    assert np.array_equal(together, measure())


def test_measurement_sees_a_broken_texture(gpu):
    """The measurement can fail: the hatch preset with half its coverage misses the target."""
    style = dataclasses.replace(PRESETS["hatch"], coverage=PRESETS["hatch"].coverage / 2)
    report = tone_report(style, densities=(4.0,), context=gpu)
    assert report.max_error.max() > MAX_ERROR


# -- magnified: the levels below level 0 -------------------------------------------------------

#: Magnified (MAGNIFIED: 0.02 to 0.25 texels per pixel, 0.5 is in DENSITIES) the tone is held
#: within MAGNIFIED_MAX of the target at every intensity (the issue's goal), on a 256-pixel
#: plane: a stratified sample of the two levels' tiles (tone.plane_gbuffer).
MAGNIFIED_MAX = 0.03
MAGNIFIED_PLANE = 256
#: The stroke-width densities: 1 texel per pixel, the magnified ones, 0.35 (between two
#: levels below 0: strokes of both, mixed) and 0.5.
WIDTH_DENSITIES = (1.0, *MAGNIFIED, 0.35, 0.5)
WIDTH_RATIO = 1.5


def _within_ratio(widths: np.ndarray, stroke_width: float) -> np.ndarray:
    return (widths >= stroke_width / WIDTH_RATIO) & (widths <= stroke_width * WIDTH_RATIO)


@pytest.mark.parametrize("name", TONED)
def test_magnified_strokes_keep_their_width(gpu, name):
    """The drawn width of the strokes (tone.measure_stroke_widths: the mean full width at half
    ink of their cross-sections, one application of horizontal strokes, half of them drawn)
    from 1 down to 0.02 texels per pixel stays within 1.5x of stroke_width pixels, the same
    measure for both schemes (a lookup style's band is the one its single strokes are drawn
    stroke_width wide in: vkhatch.model.tone.lookup_band)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        widths = measure_stroke_widths(PRESETS[name], WIDTH_DENSITIES, context=gpu)
    stroke_width = PRESETS[name].texture.stroke_width
    print(f"{name}: drawn {np.round(widths, 2)} px at {WIDTH_DENSITIES} texels/px (stroke_width {stroke_width:g})")
    assert _within_ratio(widths, stroke_width).all()


@pytest.mark.parametrize("name, old_width", [("brush", 4.0), ("dots", 3.0)])
def test_width_check_fails_on_bands_of_stroke_width_texels(gpu, monkeypatch, name, old_width):
    """The check can fail: with the band stroke_width texels wide (the rule before, and the
    presets' widths then) the dry brush's and the dots' strokes are drawn narrower than
    stroke_width / 1.5."""
    import vkhatch.passes.lookup as lookup

    monkeypatch.setattr(lookup, "lookup_band", lambda style: round(style.texture.stroke_width))
    style = dataclasses.replace(PRESETS[name], stroke_width=old_width)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        widths = measure_stroke_widths(style, (1.0, 0.1), context=gpu)
    print(f"{name} with a {old_width:g}-texel band: drawn {np.round(widths, 2)} px at 1 and 0.1 texels/px")
    assert not _within_ratio(widths, old_width).all()


def test_width_measurement_sees_strokes_clamped_at_level_0(monkeypatch):
    """The measurement can fail: the twin with the level of detail clamped at level 0 (the rule
    before the levels below it) draws strokes at 0.1 texels per pixel far wider than 1.5x."""
    import vkhatch.reference.surface as surface
    from vkhatch.model.light import Lighting
    from vkhatch.model.tone import LUMINANCE
    from vkhatch.passes.hatching import stroke_texture_for
    from vkhatch.reference.hatching import hatch
    from vkhatch.reference.sampling import across_lod

    style = width_style(PRESETS["hatch"])
    texture = stroke_texture_for(style)
    paper = float(np.dot(style.colours.paper, LUMINANCE))
    lighting = Lighting(np.array([[0.0, 0.0, 1.0, 0.5, 0, 0, 0, 0]]))

    def runs(density: float) -> float:
        gbuffer = ramp_gbuffer(style.texture.size, style.uv_scale, density, edge=128)
        return float(stroke_widths(hatch(gbuffer, texture, style, lighting), paper).mean())

    base, magnified = runs(1.0), runs(0.1)
    monkeypatch.setattr(surface, "across_lod", lambda *args: np.maximum(across_lod(*args), 0.0))
    clamped = runs(0.1)
    print(f"mean drawn widths: {base:.2f} px at 1 texel/px, at 0.1 {magnified:.2f}, clamped at level 0 {clamped:.2f}")
    assert base / WIDTH_RATIO <= magnified <= base * WIDTH_RATIO
    assert clamped > 3 * WIDTH_RATIO * base


@pytest.mark.parametrize("name", ["ink", "dots"])
def test_twin_draws_lookup_strokes_stroke_width_wide(name):
    """The float64 lookup twin draws the same widths (the band lookup_texture_for picks for
    stroke_width): within 1.5x of stroke_width at 1 and 0.1 texels per pixel, as the GPU."""
    from vkhatch.model.light import Lighting
    from vkhatch.model.tone import LUMINANCE
    from vkhatch.passes.lookup import lookup_texture_for, single_strokes_for
    from vkhatch.reference.lookup import lookup_hatch

    style = width_style(PRESETS[name])
    texture, singles = lookup_texture_for(style), single_strokes_for(style)
    paper = float(np.dot(style.colours.paper, LUMINANCE))
    lighting = Lighting(np.array([[0.0, 0.0, 1.0, 0.5, 0, 0, 0, 0]]))
    widths = []
    for density in (1.0, 0.1):
        gbuffer = ramp_gbuffer(style.texture.size, style.uv_scale, density, edge=128)
        widths.append(float(stroke_widths(lookup_hatch(gbuffer, texture, singles, style, lighting), paper).mean()))
    stroke_width = style.texture.stroke_width
    print(f"{name} twin: drawn {np.round(widths, 2)} px at 1 and 0.1 texels/px (stroke_width {stroke_width:g})")
    assert _within_ratio(np.array(widths), stroke_width).all()


def _print_rows(name, report):
    for density, mae, worst, darkest in zip(report.densities, report.mae, report.max_error, report.darkest,
                                            strict=True):  # fmt: skip
        print(f"{name:9s} {density:5g} texels/px: MAE {mae:.3f}  max {worst:.3f}  darkest {darkest:.3f}")


def test_intensities_are_the_issues():
    assert len(INTENSITIES) == 21 and DENSITIES == (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)


@pytest.mark.parametrize("name", TONED)
def test_no_interval_bound_sits_on_the_ambient(name):
    """Every shadowed pixel's intensity is the ambient term exactly: an application's bound
    there would put all of them on a decision that float32 and float64 may take differently,
    which the twin tests excuse only within EPSILON and for 2 % of the pixels (pencil with
    its floor 0.02 below the goal had one at 0.1000, 4e-5 off: 5.9 % of the teapot)."""
    style = PRESETS[name]
    bounds = np.array([bound for app in style.applications for bound in (app.start, app.end)])
    assert np.abs(bounds - style.ambient).min() > 2 * EPSILON


def test_the_tone_offsets_keep_layers_of_one_direction_apart():
    """Every application a style can have gets its own offset, and layers of strokes in one
    direction lie at least 0.09 apart across their strokes (v, circularly), so that they
    darken different texels rather than the same ones."""
    from vkhatch.model.style import MAX_APPLICATIONS, TONE_OFFSETS

    assert len(TONE_OFFSETS) == MAX_APPLICATIONS
    for parity in (0, 1):
        across = np.array([v for k, (_, v) in enumerate(TONE_OFFSETS) if k % 2 == parity])
        gaps = np.abs(across[:, None] - across[None, :]) % 1.0
        gaps = np.minimum(gaps, 1.0 - gaps) + np.eye(len(across))
        assert gaps.min() >= 0.09 - 1e-9, (parity, gaps.min())
