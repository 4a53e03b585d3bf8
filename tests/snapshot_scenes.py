"""The fixed scenes whose G-buffers are stored in tests/data and whose pictures are in tests/snapshots."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.camera import fit_camera
from vkhatch.model.light import Light, Material
from vkhatch.model.style import HatchingStyle
from vkhatch.rendering.renderer import Renderer


@dataclass(frozen=True)
class SnapshotScene:
    name: str
    size: tuple[int, int]
    azimuth_deg: float = 30.0
    elevation_deg: float = 22.0
    lights: tuple[Light, ...] = (Light(),)
    material: Material = Material()
    mesh: str = "teapot"

    def load(self):
        if self.mesh == "teapot":
            return load_mesh(None)
        if self.mesh == "icosphere":  # no UVs (box-projection fallback), vertex colours (base colour)
            sphere = trimesh.creation.icosphere(subdivisions=3)
            v = sphere.vertices
            rgb = np.stack([0.5 + 0.5 * v[:, 0], 0.4 + 0.3 * v[:, 1], 0.5 - 0.5 * v[:, 0]], axis=1)
            sphere.visual.vertex_colors = np.c_[np.round(rgb * 255), np.full(len(v), 255)].astype(np.uint8)
            return load_mesh(sphere)
        if self.mesh == "knot":  # someone else's UVs (u along the knot); every channel stored, box and triplanar too
            from vkhatch.data.knot import torus_knot

            return load_mesh(torus_knot())
        raise ValueError(self.mesh)

    def camera(self, mesh):
        return fit_camera(mesh, self.size[0] / self.size[1], self.azimuth_deg, self.elevation_deg)


SCENES = (
    SnapshotScene("teapot", (256, 256)),
    # Not a multiple of the 8x8 workgroup in either direction; a directional and a point
    # light; a shiny material for the highlight snapshots.
    SnapshotScene(
        "teapot_side",
        (250, 190),
        azimuth_deg=115.0,
        elevation_deg=12.0,
        lights=(Light((0.3, 0.8, 0.5), 0.6), Light(intensity=0.7, position=(3.0, 4.0, -2.0), range=8.0)),
        material=Material(specular=0.9, shininess=24.0),
    ),  # fmt: skip
    SnapshotScene(
        "icosphere",
        (192, 192),
        lights=(Light((0.6, 0.6, 0.5), 0.9),),
        material=Material(color=(1.0, 0.9, 0.8), specular=0.5),
        mesh="icosphere",
    ),  # fmt: skip
    SnapshotScene("knot", (192, 144), lights=(Light((-0.7, 0.4, 0.5), 0.85),), mesh="knot"),
)
BY_NAME = {scene.name: scene for scene in SCENES}

# Styles the compute snapshots draw, per stored scene.
TONED = (0.62, 0.6, 0.57)
SNAPSHOT_STYLES = {
    "teapot": {"hatch": HatchingStyle()},
    "teapot_side": {
        "hatch": HatchingStyle(),
        "highlights": HatchingStyle(paper=TONED, light_strokes=True),
        "highlights_only": HatchingStyle(paper=TONED, light_strokes=True, dark_strokes=False),
    },
    "icosphere": {
        "hatch": HatchingStyle(),
        "base_shades": HatchingStyle(surface="base", stroke_colors="shades", light_strokes=True),
    },
    # The parametrizations that read the object channels (the other stored G-buffers predate them).
    "knot": {"box": HatchingStyle(uv="box"), "triplanar": HatchingStyle(uv="triplanar")},
}


def stored_material(stored: dict) -> Material:
    color, specular, shininess = stored["material"][:3], stored["material"][3], stored["material"][4]
    return Material(color=tuple(float(c) for c in color), specular=float(specular), shininess=float(shininess))


def use_stored(renderer: Renderer, stored: dict) -> None:
    """Give a renderer a stored G-buffer with the lighting it was captured with."""
    renderer.set_material(stored_material(stored))
    renderer.load_gbuffer(stored)
    renderer.set_view_lighting(stored["lights"], stored["view_tan"])
