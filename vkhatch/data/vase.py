"""A hand-drawn-looking vase of our own making (the stand-in for the seed's Figure 6 (a)),
and its approximation by primitives (Figure 6 (b)). Everything is computed here: a smooth
profile, traced in ink two or three times with a wobbling pen (each pass displaced by slow
noise along the line, starting and stopping a little off the last), plus a few inner lines
(the mouth, a band, the foot), drawn supersampled on warm paper and filtered down.

The drawing is ink on paper (`PAPER`): a Billboard made from it with `paper=PAPER` covers
the inside of the outline. Coordinates are the drawing's frame (vkhatch/model/billboard.py):
origin at the centre, y up, units of the drawing's height.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from vkhatch.model.billboard import Primitive

PAPER = (0.97, 0.95, 0.90)
INK = (0.13, 0.11, 0.10)
ASPECT = 0.75  # width / height
# (y, radius) of the profile, bottom to top
PROFILE = ((-0.46, 0.12), (-0.40, 0.13), (-0.30, 0.22), (-0.15, 0.27), (0.00, 0.24), (0.12, 0.15),
           (0.22, 0.075), (0.32, 0.07), (0.40, 0.10), (0.44, 0.115))  # fmt: skip

PRIMITIVES = (
    Primitive("ellipsoid", (0.0, -0.13, 0.0), (0.27, 0.3, 0.27)),  # the body
    Primitive("cone", (0.0, 0.2, 0.0), (0.22, 0.3)),  # the shoulder
    Primitive("cylinder", (0.0, 0.27, 0.0), (0.075, 0.1)),  # the neck
    Primitive("capsule", (0.0, 0.42, 0.0), (0.03, 0.085), (0.0, 0.0, 90.0)),  # the lip, a roll along x
    Primitive("cylinder", (0.0, -0.41, 0.0), (0.13, 0.05)),  # the foot
)


def _profile(y: np.ndarray) -> np.ndarray:
    from scipy.interpolate import PchipInterpolator

    ys, rs = np.array(PROFILE).T
    return PchipInterpolator(ys, rs)(y)


def _outline() -> np.ndarray:
    """(N, 2) closed outline: up the right side, across the mouth, down the left, across the foot."""
    y = np.linspace(PROFILE[0][0], PROFILE[-1][0], 200)
    r = _profile(y)
    right = np.stack([r, y], axis=1)
    left = right[::-1] * (-1.0, 1.0)
    return np.concatenate([right, left, right[:1]])


def _ellipse_arc(y0: float, rx: float, ry: float, t0: float, t1: float) -> np.ndarray:
    t = np.linspace(t0, t1, 80)
    return np.stack([rx * np.cos(t), y0 + ry * np.sin(t)], axis=1)


def _wobble(points: np.ndarray, rng: np.random.Generator, amplitude: float) -> np.ndarray:
    """Displace a polyline normal to itself by slow noise along its length (a few random sines)."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    offset = np.zeros(len(points))
    for wavelength in (0.35, 0.12, 0.05):
        phase = rng.uniform(0, 2 * math.pi)
        offset += amplitude * (wavelength / 0.35) ** 0.5 * np.sin(2 * math.pi * s / wavelength + phase)
    tangent = np.gradient(points, axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    return points + offset[:, None] * normal


def _strokes(rng: np.random.Generator) -> list[tuple[np.ndarray, float]]:
    """Pen strokes as (polyline, width in drawing units)."""
    strokes = []
    outline = _outline()
    n = len(outline)
    for k in range(3):  # the outline, traced three times, each starting a little elsewhere
        start = int(rng.integers(0, n))
        extra = int(rng.integers(5, 25))
        path = np.concatenate([outline[start:], outline[1:], outline[1 : start + extra]])[: n + extra]
        strokes.append((_wobble(path, rng, 0.004 if k else 0.002), 0.006 - 0.0015 * k))
    mouth_y, mouth_r = PROFILE[-1][0], PROFILE[-1][1]
    details = [
        _ellipse_arc(mouth_y, mouth_r, 0.022, 0.0, 2 * math.pi),  # the mouth
        _ellipse_arc(mouth_y, 0.07, 0.012, math.pi * 1.05, math.pi * 1.95),  # the neck inside it
        _ellipse_arc(-0.05, float(_profile(np.array([-0.05]))[0]) - 0.004, 0.035, math.pi * 1.02, math.pi * 1.98),
        _ellipse_arc(-0.09, float(_profile(np.array([-0.09]))[0]) - 0.004, 0.04, math.pi * 1.02, math.pi * 1.98),
        _ellipse_arc(0.22, 0.072, 0.012, math.pi * 1.05, math.pi * 1.95),  # where the neck starts
        _ellipse_arc(-0.38, 0.125, 0.02, math.pi * 1.05, math.pi * 1.95),  # the foot's rim
    ]
    for path in details:
        for k in range(2):
            strokes.append((_wobble(path, rng, 0.002), 0.0045 - 0.001 * k))
    return strokes


def vase_drawing(height: int = 512, seed: int = 3) -> np.ndarray:
    """(height, round(height * ASPECT), 3) uint8: the vase in ink on paper (a fresh copy)."""
    return _vase_drawing(height, seed).copy()


@functools.lru_cache(maxsize=4)
def _vase_drawing(height: int, seed: int) -> np.ndarray:
    from PIL import Image, ImageDraw

    rng = np.random.default_rng(seed)
    width = round(height * ASPECT)
    scale = 3  # supersampling
    big = Image.new("RGB", (width * scale, height * scale), tuple(round(255 * c) for c in PAPER))
    draw = ImageDraw.Draw(big)
    ink = tuple(round(255 * c) for c in INK)
    px = height * scale
    for path, line_width in _strokes(rng):
        cols = (path[:, 0] + ASPECT / 2.0) * px
        rows = (0.5 - path[:, 1]) * px
        pen = max(1, round(line_width * px))
        draw.line(list(zip(cols.tolist(), rows.tolist(), strict=True)), fill=ink, width=pen, joint="curve")
    return np.asarray(big.resize((width, height), Image.Resampling.BOX))
