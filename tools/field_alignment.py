#!/usr/bin/env python3
"""How well drawn strokes follow the direction field: `uv = "field"` against mesh UVs and the
box projection, measured from the pictures.

    .venv/bin/python tools/field_alignment.py [MESH ...] [--size 640x480] [--save DIR]

Without meshes: the shared research meshes (../shared/meshes/*.obj) where the folder exists.
Each mesh is drawn, framed by the default camera and lit evenly (ambient only, so every
pixel asks for the same tone), with a single-application style (one layer of strokes along
u, no outlines), once per parametrization. From each picture the image structure tensor
(gradients of the picture smoothed over 1 px, their outer products over 3 px) gives the
strokes' direction at each pixel (across the dominant gradient). The field is projected
independently: each pixel's object-space position (the G-buffer's object_position) finds
its nearest face, whose field direction and its crossing partner are each projected through
the camera (on a foreshortened surface they are not at right angles on screen). The angle
between the strokes and the nearer of the two (either of the field's crossing directions
counts), 0 to 45 where they are at right angles (22.5 for strokes that ignore the field), and
its median is
printed over the pixels where the field's anisotropy is high (the curvature itself asks for
a direction coherently: the quarter of the mesh's faces where the smoothed field's magnitude
is largest) and the structure is clear (coherence >= 0.5), well
inside the silhouette.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
from bench import parse_size  # tools/bench.py, beside this script
from scipy import ndimage
from scipy.spatial import cKDTree

from vkhatch.geometry.field_mesh import field_data
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.light import Light
from vkhatch.model.mesh import MeshData, box_frame
from vkhatch.model.style import Application, HatchingStyle
from vkhatch.rendering.renderer import Renderer

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "meshes"
STYLE = HatchingStyle(applications=(Application(0.0, 1.0),), ambient=0.5)
HIGH_ANISOTROPY = 75  # percentile of the mesh's faces by the smoothed field's magnitude
CLEAR = 0.5


def stroke_angles(picture: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(angle in radians of the strokes in image coordinates, x right and y down; coherence)."""
    grey = picture[..., :3].astype(np.float64).mean(axis=2) / 255.0
    smooth = ndimage.gaussian_filter(grey, 1.0)
    gy, gx = np.gradient(smooth)
    jxx = ndimage.gaussian_filter(gx * gx, 3.0)
    jxy = ndimage.gaussian_filter(gx * gy, 3.0)
    jyy = ndimage.gaussian_filter(gy * gy, 3.0)
    gradient_angle = 0.5 * np.arctan2(2 * jxy, jxx - jyy)
    coherence = np.sqrt((jxx - jyy) ** 2 + 4 * jxy**2) / np.maximum(jxx + jyy, 1e-12)
    return gradient_angle + np.pi / 2, coherence


def projected_field(mesh: MeshData, gbuffer: dict, renderer: Renderer) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(covered pixels (N, 2) rows and columns, the angles in image coordinates of the field's
    two crossing directions (N, 2), each projected on its own (on a foreshortened surface they
    are not at right angles on screen), whether the pixel's face is among the mesh's most
    anisotropic quarter (N,))."""
    data = field_data(mesh)
    covered = gbuffer["normal"][..., 3] > 0.5
    inner = ndimage.binary_erosion(covered, iterations=4)
    rows, cols = np.nonzero(inner)
    corner, scale = box_frame(mesh.bounds)
    local = gbuffer["object_position"][rows, cols, :3].astype(np.float64) / scale + corner  # world (identity transform)
    centroids = mesh.world_positions.reshape(-1, 3, 3).mean(axis=1)
    _, face = cKDTree(centroids).query(local)
    direction = data.direction[face].astype(np.float64)
    triangles = mesh.world_positions.reshape(-1, 3, 3)[face]
    normal = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
    camera = renderer.scene_plan.camera
    view = camera.view_matrix()
    projection = camera.projection_matrix(renderer.width / renderer.height)
    size = 1e-3 * mesh.radius

    def to_pixels(points: np.ndarray) -> np.ndarray:
        clip = np.c_[points, np.ones(len(points))] @ (projection @ view).T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.stack([(ndc[:, 0] + 1) / 2 * renderer.width, (ndc[:, 1] + 1) / 2 * renderer.height], axis=1)

    angles = []
    for along in (direction, np.cross(normal, direction)):
        step = to_pixels(local + size * along) - to_pixels(local - size * along)
        angles.append(np.arctan2(step[:, 1], step[:, 0]))
    keep = np.linalg.norm(direction, axis=1) > 0
    angle = np.stack(angles, axis=1)
    high = data.anisotropy[face] >= np.percentile(data.anisotropy[data.patch >= 0], HIGH_ANISOTROPY)
    return np.stack([rows, cols], axis=1)[keep], angle[keep], high[keep]


def quarter_turn_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between two direction angles modulo 90: 0 to 45."""
    d = np.degrees(a - b) % 90.0
    return np.minimum(d, 90.0 - d)


def field_difference(a: np.ndarray, field: np.ndarray) -> np.ndarray:
    """Degrees between stroke angles (N,) and the nearer of the field's two projected
    directions (N, 2), each modulo 180 (a line's two ends): 0 to 90; 0 to 45 where the two
    are at right angles on screen."""
    d = np.degrees(a[:, None] - field) % 180.0
    return np.minimum(d, 180.0 - d).min(axis=1)


def measure(mesh: MeshData, mode: str, size: tuple[int, int], save: Path | None) -> tuple[float, float, float, int]:
    style = dataclasses.replace(STYLE, uv=mode, outline=False)
    with Renderer(size, style=style, extra_channels=("object_position",)) as renderer:
        renderer.set_mesh(mesh)
        renderer.set_lights([Light(direction=(0.0, 0.0, 1.0), intensity=0.0)])
        picture = renderer.render()
        gbuffer = renderer.gbuffer_arrays()
        pixels, field_angle, anisotropic = projected_field(mesh, gbuffer, renderer)
    if save is not None:
        from PIL import Image

        save.mkdir(parents=True, exist_ok=True)
        Image.fromarray(picture[..., :3].mean(axis=2).astype(np.uint8)).save(save / f"{mesh.name}-{mode}.png")
    strokes, coherence = stroke_angles(picture)
    at = strokes[pixels[:, 0], pixels[:, 1]]
    clear = coherence[pixels[:, 0], pixels[:, 1]] >= CLEAR
    difference = field_difference(at, field_angle)
    high = clear & anisotropic
    overall = float(np.median(difference[clear])) if clear.any() else float("nan")
    own = float("nan")  # against the UVs' own stroke direction: what the measure itself misses
    if "uv_deriv" in gbuffer:
        d = gbuffer["uv_deriv"][pixels[:, 0], pixels[:, 1]].astype(np.float64)
        along_u = np.arctan2(d[:, 1], -d[:, 3])  # across the gradient of v: (-dv/dy, dv/dx)
        own = float(np.median(quarter_turn_difference(at, along_u)[clear]))
    return (float(np.median(difference[high])) if high.any() else float("nan")), overall, own, int(high.sum())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="*", type=Path)
    parser.add_argument("--size", type=parse_size, default=(640, 480), help="WIDTHxHEIGHT (default 640x480)")
    parser.add_argument("--save", type=Path, help="write each picture (greyscale PNG) to this folder")
    args = parser.parse_args(argv)
    size = args.size
    paths = args.meshes or (sorted(SHARED.glob("*.obj")) if SHARED.is_dir() else [])
    if not paths:
        print("no meshes: give some, or put the shared meshes at", SHARED, file=sys.stderr)
        return 1
    print("median angle (degrees) between drawn strokes and the nearer of the projected field's two directions;")
    print("anisotropic: the most anisotropic quarter of the faces (pixels), all: every clear pixel;")
    print("own UVs: against the parametrization's own stroke direction (the measure's floor; mesh UVs only)")
    print(f"{'mesh':<18} {'uv':<6} {'anisotropic':>11} {'all':>6} {'own UVs':>8} {'pixels':>7}")
    for path in paths:
        mesh = load_mesh(path)
        mesh = dataclasses.replace(mesh, name=path.stem)
        for mode in ("mesh", "box", "field") if mesh.has_uv else ("box", "field"):
            high, overall, own, count = measure(mesh, mode, size, args.save)
            print(f"{path.stem:<18} {mode:<6} {high:>11.1f} {overall:>6.1f} {own:>8.1f} {count:>7}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
