"""The fixed scenes whose G-buffers are stored in tests/data and whose pictures are in tests/snapshots."""

from __future__ import annotations

from dataclasses import dataclass

import trimesh

from vkhatch.scene import Light, fit_camera, load_mesh


@dataclass(frozen=True)
class SnapshotScene:
    name: str
    size: tuple[int, int]
    azimuth_deg: float = 30.0
    elevation_deg: float = 22.0
    lights: tuple[Light, ...] = (Light(),)
    mesh: str = "teapot"

    def load(self):
        if self.mesh == "teapot":
            return load_mesh(None)
        if self.mesh == "icosphere":  # no UVs: exercises the box-projection fallback
            return load_mesh(trimesh.creation.icosphere(subdivisions=3))
        raise ValueError(self.mesh)

    def camera(self, mesh):
        return fit_camera(mesh, self.size[0] / self.size[1], self.azimuth_deg, self.elevation_deg)


SCENES = (
    SnapshotScene("teapot", (256, 256)),
    # Not a multiple of the 8x8 workgroup in either direction; two lights.
    SnapshotScene(
        "teapot_side",
        (250, 190),
        azimuth_deg=115.0,
        elevation_deg=12.0,
        lights=(Light((0.3, 0.8, 0.5), 0.6), Light((-1.0, 0.2, -0.3), 0.4)),
    ),  # fmt: skip
    SnapshotScene("icosphere", (192, 192), lights=(Light((0.6, 0.6, 0.5), 0.9),), mesh="icosphere"),
)
