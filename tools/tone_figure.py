"""Tone ramps of every hatching preset: docs/tone.png (target against measured) and the tables.

    .venv/bin/python tools/tone_figure.py [--out docs/tone.png] [--grid]
    .venv/bin/python tools/tone_figure.py --magnified

Measures each preset that hatches with vkhatch.app.tone (a lit plane at 0.5 to 16 texels per
pixel, 21 intensities) and prints Markdown tables (docs/styles.md, Tone): per preset, the
worst over the densities of the mean absolute error, the largest error and the darkest tone
with the plane's blocks at a spread of sub-texel phases (averaged over phases); the largest
error with the whole plane at one phase, the worst of `tone.PHASES` (with --grid: of the 16
`tone.GRID_PHASES`, about 8 times as long), per density; and the level-of-detail sweep's
largest step per tenth of a level, averaged and at each phase. Needs matplotlib
(`pip install -e '.[tools]'`). `--magnified` prints only the magnified table (no figure, no
matplotlib): at `tone.MAGNIFIED` texels per pixel and 0.5 (levels below 0), a 256-pixel plane
as tests/test_tone.py measures it (0.5: the whole tile), the largest error averaged over
phases and at the worst of `tone.PHASES`, and the drawn stroke width (`measure_stroke_widths`).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

from vkhatch.app import tone
from vkhatch.app.tone import lod_steps, lod_sweep, phase_report, tone_report
from vkhatch.gpu.context import GpuContext
from vkhatch.model.presets import PRESETS, darkest_goal

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "tone.png")
    parser.add_argument("--grid", action="store_true", help="the worst of 16 phases, not of tone.PHASES")
    parser.add_argument("--magnified", action="store_true", help="only the table below level 0 (0.02-0.5 texels/px)")
    args = parser.parse_args()
    phases = tone.GRID_PHASES if args.grid else tone.PHASES
    if args.magnified:
        magnified_table(phases)
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [name for name, style in PRESETS.items() if style.draws_hatching]
    with GpuContext() as ctx, warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # full coarse levels: what the tone shows
        reports = {name: tone_report(PRESETS[name], context=ctx) for name in names}
        by_phase = {name: phase_report(PRESETS[name], phases=phases, context=ctx) for name in names}
        steps = {name: lod_steps(lod_sweep(PRESETS[name], (None, *phases), context=ctx)) for name in names}

    cols = 3
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.6 * rows), sharex=True, sharey=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(reports[names[0]].densities)))
    for ax, name in zip(axes.flat, names, strict=False):
        report = reports[name]
        ax.plot(report.intensities, report.target, "k--", lw=2, label="target")
        for colour, density, tones in zip(colours, report.densities, report.measured, strict=True):
            ax.plot(report.intensities, tones, color=colour, lw=1, label=f"{density:g} texels/px")
        goal = darkest_goal(name)
        ax.axhline(goal, color="tab:red", lw=0.8, ls=":", label="darkest goal")
        ax.set_title(f"{name}: MAE {report.mae.max():.3f}, darkest {report.darkest.max():.3f}")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(names) :]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("intensity I")
    for ax in axes[:, 0]:
        ax.set_ylabel("tone (luminance / paper)")
    axes.flat[0].legend(fontsize=7, loc="upper left")
    fig.suptitle("Hatched tone on a lit plane: target (dashed) against measured, per density")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=80)
    print(f"wrote {args.out}")

    print(
        "| preset | target floor | applications | MAE (worst density) | max error (worst density) | darkest tone | goal |"
    )
    print("|---|---|---|---|---|---|---|")
    for name in names:
        report, style = reports[name], PRESETS[name]
        goal = darkest_goal(name)
        darkest = report.darkest.max()
        print(
            f"| `{name}` | {style.tone.floor:.2f} | {len(style.tone.applications)} | {report.mae.max():.3f} | "
            f"{report.max_error.max():.3f} | {darkest:.3f} | {goal:.2f} {'met' if darkest <= goal else 'missed'} |"
        )
    label = "16 phases (i/4, j/4)" if args.grid else " and ".join(f"({u:g}, {v:g})" for u, v in phases)
    print(f"\nThe whole plane at one phase, the worst of {label}: the largest error by density, the worst MAE\n")
    print("| preset | " + " | ".join(f"{d:g} texels/px" for d in tone.DENSITIES) + " | MAE (worst density) |")
    print("|---|" + "---:|" * (len(tone.DENSITIES) + 1))
    for name in names:
        report = by_phase[name]
        cells = " | ".join(f"{e:.3f}" for e in report.max_error)
        print(f"| `{name}` | {cells} | {report.mae.max():.3f} |")
    print("\nThe level-of-detail sweep: the largest change of tone per tenth of a level\n")
    print("| preset | averaged over phases | " + " | ".join(f"at ({u:g}, {v:g})" for u, v in phases) + " |")
    print("|---|" + "---:|" * (len(phases) + 1))
    for name in names:
        print(f"| `{name}` | " + " | ".join(f"{step:.3f}" for step in steps[name]) + " |")


def magnified_table(phases) -> None:
    """Below level 0: per preset and density, the largest tone error averaged over phases / at
    the worst phase, and the drawn stroke width (`measure_stroke_widths`: the mean full width
    at half ink of the strokes' cross-sections)."""
    names = [name for name, style in PRESETS.items() if style.draws_hatching]
    densities = (*tone.MAGNIFIED, 0.5)
    rows = {}
    with GpuContext() as ctx, warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for name in names:
            style = PRESETS[name]
            most = [256] * len(tone.MAGNIFIED) + [tone.MAX_EDGE]
            averaged = [
                tone_report(style, (d,), context=ctx, most=m).max_error[0] for d, m in zip(densities, most, strict=True)
            ]
            at_phase = [phase_report(style, (d,), phases=phases, context=ctx, most=m).max_error[0]
                        for d, m in zip(densities, most, strict=True)]  # fmt: skip
            runs = tone.measure_stroke_widths(style, (1.0, *densities), context=ctx)
            rows[name] = (averaged, at_phase, runs[1:])
    print("| preset | " + " | ".join(f"{d:g} texels/px" for d in densities) + " | stroke_width |")
    print("|---|" + "---:|" * (len(densities) + 1))
    for name, (averaged, at_phase, drawn) in rows.items():
        cells = " | ".join(f"{a:.3f} / {p:.3f} / {w:.1f} px" for a, p, w in zip(averaged, at_phase, drawn, strict=True))
        print(f"| `{name}` | {cells} | {PRESETS[name].texture.stroke_width:g} px |")


if __name__ == "__main__":
    main()
