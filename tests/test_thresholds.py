"""The thresholding scheme's interval mapping, and which pixels get strokes."""

from __future__ import annotations

import numpy as np
import pytest

from vkhatch.errors import InputError
from vkhatch.model.light import Lighting
from vkhatch.model.style import DEFAULT_APPLICATIONS, Application, HatchingStyle
from vkhatch.reference.hatching import hatch
from vkhatch.textures import make_stroke_texture


@pytest.mark.parametrize("app", DEFAULT_APPLICATIONS + (Application(0.1, 0.9), Application(0.0, 1.0)))
def test_every_threshold_lands_inside_its_interval(app):
    t = np.linspace(0.0, 1.0, 1001)
    mapped = np.array([app.threshold(v) for v in t])
    assert mapped.min() == pytest.approx(app.start) and mapped.max() == pytest.approx(app.end)
    assert np.all((mapped >= app.start) & (mapped <= app.end))
    assert np.all(np.diff(mapped) > 0)  # priorities keep their order


def test_the_seeds_written_formula_would_leave_the_interval():
    """start + t / (end - start), as the seed's text writes it, escapes [start, end]."""
    app = DEFAULT_APPLICATIONS[0]  # [0.75, 1]
    seed_formula = app.start + 1.0 / (app.end - app.start)
    assert seed_formula > app.end
    assert app.threshold(1.0) == app.end


def test_bad_intervals_are_refused():
    for start, end in [(0.5, 0.5), (0.6, 0.2), (-0.1, 0.5), (0.0, 1.5), (float("nan"), 1.0)]:
        with pytest.raises(InputError):
            Application(start, end)


def _flat_gbuffer(size: int, normal) -> dict:
    """A plane facing the camera with UVs spanning one texture tile at one texel per pixel."""
    n = np.zeros((size, size, 4), np.float32)
    n[..., :3], n[..., 3] = normal, 1.0
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float32)
    uv = np.stack([(xs + 0.5) / size, (ys + 0.5) / size], axis=-1)
    deriv = np.zeros((size, size, 4), np.float32)
    deriv[..., 0], deriv[..., 3] = 1.0 / size, 1.0 / size
    return {"normal": n, "uv": uv, "uv_deriv": deriv, "depth": np.ones((size, size, 1), np.float32)}


def test_strokes_are_drawn_exactly_where_intensity_is_below_the_threshold():
    """At texel centres the filtered texture is the texel itself: a stroke texel inks its
    pixel exactly when intensity < start + t * (end - start) for its threshold t."""
    texture = make_stroke_texture(size=64, n_levels=2, seed=3)
    app = Application(0.2, 0.8)
    style = HatchingStyle(texture_size=64, texture_levels=2, applications=(app,))
    level = texture.levels[0]
    stroke = level[..., 3] > 0
    thresholds = app.threshold(level[..., 3] / 255.0)
    for intensity in (0.9, 0.8, 0.5, 0.2, 0.1):
        lighting = Lighting(np.array([[0.0, 0.0, 1.0, intensity - style.ambient, 0, 0, 0, 0]]))
        color = hatch(_flat_gbuffer(64, (0, 0, 1)), texture, style, lighting)
        inked = np.any(color < 1.0, axis=2)
        assert np.array_equal(inked, stroke & (intensity < thresholds))
        if intensity >= app.end:
            assert not inked.any()  # at or above the interval's end: no stroke
        if intensity <= app.start:
            assert np.array_equal(inked, stroke)  # below its start: every stroke
