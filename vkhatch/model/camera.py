"""The camera: where the picture is seen from, and the default camera that frames a mesh."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vkhatch.checks import positive, real, vector, world_vector
from vkhatch.errors import InputError
from vkhatch.model.light import _unit
from vkhatch.model.mesh import MeshData

MIN_FOV = 1e-3  # degrees: 1 / tan(fov / 2) stays a float32 for any smaller picture detail
# near and far: well beyond what scenes within WORLD_LIMIT need (the near plane of one 1e-15
# across is about 1e-19), inside float32's normal range (the projection holds near and far).
NEAR_FAR_RANGE = (1e-30, 1e30)


@dataclass(frozen=True)
class Camera:
    """A perspective camera in a right-handed world (+y up); looks from `eye` at `target`."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov_y_deg: float = 35.0
    near: float = 0.1
    far: float = 100.0

    def __post_init__(self) -> None:
        for name in ("eye", "target"):
            object.__setattr__(self, name, world_vector(f"camera {name}", getattr(self, name)))
        object.__setattr__(self, "up", vector("camera up", self.up))
        fov = real("camera fov_y_deg", self.fov_y_deg)
        if not MIN_FOV <= fov < 180.0:  # NaN fails too
            raise InputError(
                f"camera fov_y_deg must be from {MIN_FOV:g} to 180 degrees (exclusive), got {self.fov_y_deg!r}"
            )
        near = positive("camera near", self.near)
        far = real("camera far", self.far)
        if not (math.isfinite(far) and far > near):
            raise InputError(f"camera far must be a finite number greater than near ({near:g}), got {self.far!r}")
        if near < NEAR_FAR_RANGE[0] or far > NEAR_FAR_RANGE[1]:  # the projection's entries stay normal float32s
            raise InputError(
                f"camera near and far must lie from {NEAR_FAR_RANGE[0]:g} to {NEAR_FAR_RANGE[1]:g}, "
                f"got near {near:g}, far {far:g}"
            )
        object.__setattr__(self, "fov_y_deg", fov)
        object.__setattr__(self, "near", near)
        object.__setattr__(self, "far", far)
        self.view_matrix()  # eye at the target, or up along the view: refused now, not at render time

    def view_matrix(self) -> np.ndarray:
        eye = np.asarray(self.eye, dtype=np.float64)
        if np.array_equal(eye, np.asarray(self.target, dtype=np.float64)):
            raise InputError(f"camera eye and target must be different points, both are {self.eye!r}")
        with np.errstate(over="ignore"):  # an overflow is refused by _unit as not finite
            forward = _unit(np.asarray(self.target, dtype=np.float64) - eye, "camera direction")
        right = np.cross(forward, _unit(self.up, "camera up"))
        if np.linalg.norm(right) < 1e-9:
            raise InputError("camera up vector is parallel to the viewing direction")
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        view = np.eye(4)
        view[0, :3], view[1, :3], view[2, :3] = right, up, -forward
        view[:3, 3] = -view[:3, :3] @ eye
        return view

    def projection_matrix(self, aspect: float, reversed_z: bool = False) -> np.ndarray:
        """Vulkan clip space: y down (row 0 of the image is the top), depth in [0, 1]: 0 at the
        near plane and 1 at the far one, or with `reversed_z` (the G-buffer raster's) 1 at the
        near plane and 0 at the far one (vkhatch/reference/packing.py: pack_depth)."""
        f = 1.0 / math.tan(math.radians(self.fov_y_deg) / 2)
        n, fa = self.near, self.far
        depth_row = [0, 0, n / (fa - n), n * fa / (fa - n)] if reversed_z else [0, 0, fa / (n - fa), n * fa / (n - fa)]
        return np.array(
            [
                [f / aspect, 0, 0, 0],
                [0, -f, 0, 0],
                depth_row,
                [0, 0, -1, 0],
            ]
        )


def fit_camera(
    mesh: MeshData,
    aspect: float,
    azimuth_deg: float = 30.0,
    elevation_deg: float = 22.0,
    fov_y_deg: float = 35.0,
    margin: float = 0.92,
) -> Camera:
    """A camera looking at the bounding-box centre from the given direction, as close as it
    can be with every vertex inside `margin` of the frame in both image directions."""
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    toward_camera = np.array([math.sin(az) * math.cos(el), math.sin(el), math.cos(az) * math.cos(el)])
    center = mesh.center
    right = np.cross(-toward_camera, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, -toward_camera)
    points = mesh.world_positions - center
    x, y, z = points @ right, points @ up, points @ toward_camera
    tan_y = math.tan(math.radians(fov_y_deg) / 2) * margin
    tan_x = tan_y * aspect
    # A point at depth z (toward the camera) projects inside the frame if distance >= z + |x| / tan_x.
    # The floors keep the eye off the target (relative to the mesh's size, so a tiny mesh, a
    # scale of 1e-8, is framed as any other): every vertex may lie behind the centre, as for a
    # mesh whose zero-area faces were collapsed onto points.
    radius = max(mesh.radius, 1e-30)
    distance = float(max(np.max(z + np.abs(x) / tan_x), np.max(z + np.abs(y) / tan_y), 1e-6 * radius))
    return Camera(
        eye=tuple(center + distance * toward_camera),
        target=tuple(center),
        fov_y_deg=fov_y_deg,
        near=max(distance - 1.5 * radius, distance * 1e-3),
        far=distance + 1.5 * radius,
    )


def camera_toward(
    eye: tuple[float, float, float],
    target: tuple[float, float, float],
    center: np.ndarray,
    radius: float,
    fov: float = Camera.fov_y_deg,
    up: tuple[float, float, float] = Camera.up,
    near: float | None = None,
    far: float | None = None,
) -> Camera:
    """A camera at `eye` looking at `target`; near and far (unless given) are planes around
    what is drawn (the sphere of `radius` about `center`) wherever the eye stands, in
    proportion to the scene: a scene 1e-8 across gets planes 1e-8 as far as one 1 across."""
    eye, target = world_vector("camera eye", eye), world_vector("camera target", target)  # before any arithmetic
    distance = float(np.linalg.norm(np.subtract(target, eye)))
    reach = distance + 2.0 * radius + float(np.linalg.norm(np.asarray(target) - center))  # the farthest drawn point
    return Camera(
        eye=eye,
        target=target,
        up=up,
        fov_y_deg=fov,
        near=reach * 1e-4 if near is None else near,
        far=reach * 1.01 if far is None else far,
    )


def empty_picture_reason(mesh: MeshData, camera: Camera, size: tuple[int, int]) -> str | None:
    """Why `camera` would see no pixel of `mesh` at `size`, if the mesh alone explains it:
    every face degenerate, every face outside the view, or all of them together smaller than
    a pixel. None when some face may cover a pixel. Conservative (on the CPU, from the
    vertices): a None does not promise a covered pixel."""
    corners = mesh.world_positions.reshape(-1, 3, 3)
    doubled_area = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    faces = len(corners)
    if not np.any(doubled_area > 0):
        return f"all {faces} faces of mesh {mesh.name!r} are degenerate (zero area)"
    width, height = size
    mvp = camera.projection_matrix(width / height) @ camera.view_matrix()
    clip = np.concatenate([corners, np.ones((faces, 3, 1))], axis=2) @ mvp.T  # (F, 3, 4)
    x, y, z, w = clip[..., 0], clip[..., 1], clip[..., 2], clip[..., 3]
    # A face is out of view when its three corners are beyond the same clip plane (Vulkan depth: 0 <= z <= w).
    beyond = (x > w, x < -w, y > w, y < -w, z < 0, z > w)
    visible = (doubled_area > 0) & ~np.any([plane.all(axis=1) for plane in beyond], axis=0)
    if not visible.any():
        return f"mesh {mesh.name!r} is entirely outside the camera's view"
    if not (w[visible] > 0).all():
        return None  # a face reaching behind the camera: no cheap bound on its size
    pixels = (clip[visible, :, :2] / w[visible, :, None] + 1.0) * 0.5 * np.array([width, height])
    edge1, edge2 = pixels[:, 1] - pixels[:, 0], pixels[:, 2] - pixels[:, 0]
    area = float(np.abs(edge1[:, 0] * edge2[:, 1] - edge1[:, 1] * edge2[:, 0]).sum() / 2)
    if area < 1.0:
        return f"mesh {mesh.name!r} is too small to cover a pixel ({area:.2g} square pixels at {width}x{height})"
    return None
