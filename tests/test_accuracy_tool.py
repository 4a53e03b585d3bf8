"""tools/accuracy.py's machinery on a tiny size, so the study cannot rot: ground truth,
errors, timings, the Pareto front, the tables and the plot."""

from __future__ import annotations

import sys

import numpy as np
from conftest import TESTS

sys.path.insert(0, str(TESTS.parent / "tools"))
import accuracy  # noqa: E402

SIZE = (24, 18)


def test_the_study_runs_and_orders_its_configurations(gpu, tmp_path):
    configs = [
        accuracy.Config(1, "nearest", "none"),
        accuracy.Config(1, "exact", "smooth"),
        accuracy.Config(4, "exact", "none"),
    ]
    rows, floor, names = accuracy.study(gpu, SIZE, configs, frames=2, repeats=1, scene_list=accuracy.scenes()[:1],
                                        log=lambda _: None)  # fmt: skip
    assert names == ["teapot"] and len(rows) == 3 and all(f > 0 for f in floor)
    by = {r.config: r for r in rows}
    for r in rows:
        assert r.ms > 0 and np.isfinite([r.mae, r.tone, r.flicker]).all() and 0 < r.mae < 1
        assert r.tone <= r.mae  # blurring both never adds error on these
    assert [r.ms for r in rows] == sorted(r.ms for r in rows)
    assert any(r.front for r in rows)
    # 4x4 supersampling comes closer to the 8x8 ground truth than one nearest-texel sample.
    assert by[configs[2]].mae < by[configs[0]].mae
    text = accuracy.markdown(rows, floor, "header", names)
    assert text.count("\n| 1x1 ") + text.count("\n| 4x4 ") == 3  # one row per configuration
    assert "| default | 1x1 exact |" not in text  # the default preset (hard step) was not measured
    out = tmp_path / "plot.png"
    accuracy.plot(rows, out, "test")
    assert out.stat().st_size > 1000


def test_the_ground_truth_is_the_twin_box_filtered(gpu):
    """Equal views give equal ground truths; it is luminance in [0, 1] with grey levels
    between ink and paper (the box filter), and the teapot is there."""
    scene = accuracy.scenes()[0]
    views = accuracy.cameras(scene, SIZE, 2)
    truths = accuracy.ground_truth(gpu, scene, SIZE, [views[0], views[0]])
    assert truths[0].shape == (SIZE[1], SIZE[0]) and np.array_equal(truths[0], truths[1])
    assert 0 <= truths[0].min() and truths[0].max() <= 1
    assert len(np.unique(np.round(truths[0], 3))) > 20
    assert np.mean(truths[0] < 0.99) > 0.1


def test_errors_measure_what_they_say():
    truth = [np.zeros((8, 8)), np.zeros((8, 8))]
    same = [np.zeros((8, 8, 3), np.uint8)] * 2
    assert accuracy.errors(same, truth) == {"mae": 0.0, "tone": 0.0, "flicker": 0.0}
    flicker = [np.zeros((8, 8, 3), np.uint8), np.full((8, 8, 3), 255, np.uint8)]
    measured = accuracy.errors(flicker, truth)
    assert measured["mae"] == 0.0 and abs(measured["flicker"] - 1.0) < 1e-9


def test_the_command_line_writes_the_table(tmp_path, monkeypatch):
    monkeypatch.setattr(accuracy, "all_configs", lambda quick: [accuracy.Config(1, "exact", "none")])
    monkeypatch.setattr(accuracy, "scenes", lambda: [accuracy.StudyScene("teapot", None, accuracy.HatchingStyle())])
    assert accuracy.main(["--quick", "--size", "16x12", "--out", str(tmp_path), "--no-plot"]) == 0
    text = (tmp_path / "accuracy.md").read_text()
    assert "| 1x1 exact |" in text and "| default | 1x1 exact |" in text
