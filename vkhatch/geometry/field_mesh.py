"""A mesh as `uv = "field"` draws it: its soup with the field's UVs (vkhatch/geometry/field_uv.py)
in place of its own, computed once per mesh and kept in the disk cache under a hash of the
mesh's positions and normals.

Whatever the mesh, this never fails: faces with no area, or where no field can be had, keep
the box projection; a mesh above MAX_FIELD_FACES, or one on which the computation fails,
is drawn with the box projection everywhere. Either is said once, as a RuntimeWarning (the
CLI prints it as one line on stderr).
"""

from __future__ import annotations

import dataclasses
import hashlib
import warnings
import weakref
from pathlib import Path

import numpy as np

from vkhatch.geometry import direction_field as field_module
from vkhatch.geometry import field_uv as uv_module
from vkhatch.model import mesh as mesh_module
from vkhatch.model.mesh import MeshData, box_projection_uv
from vkhatch.textures.disk_cache import cached_arrays

MAX_FIELD_FACES = 500_000  # above it, the box projection (1M faces: about 50 s of solves on 2 cores)
UV_COLUMNS = slice(6, 8)  # the soup's uv columns (vkhatch.model.mesh.VERTEX_ATTRIBUTES)
SOURCES = tuple(Path(m.__file__) for m in (field_module, uv_module, mesh_module)) + (Path(__file__),)

_made: weakref.WeakKeyDictionary[MeshData, MeshData] = weakref.WeakKeyDictionary()


@dataclasses.dataclass(frozen=True)
class FieldData:
    uv: np.ndarray  # (F, 3, 2) float32 corner UVs
    direction: np.ndarray  # (F, 3) float32 unit field direction per face (0: none, box projection there)
    anisotropy: np.ndarray  # (F,) float32 about 0 to 1: the smoothed field's magnitude (DirectionField)
    patch: np.ndarray  # (F,) int32 patch per face, -1: box projection


def mesh_digest(mesh: MeshData) -> str:
    """A hash of what the field depends on: the soup's positions and normals, and the origin."""
    digest = hashlib.sha256(np.ascontiguousarray(mesh.vertices[:, :6]).tobytes())
    digest.update(np.asarray(mesh.origin, np.float64).tobytes())
    return digest.hexdigest()


def field_data(mesh: MeshData) -> FieldData:
    """The mesh's direction field and field UVs, from the disk cache when it holds them."""

    def build() -> list[np.ndarray]:
        return [np.ascontiguousarray(a) for a in dataclasses.astuple(compute_field(mesh))]

    arrays = cached_arrays("field", (mesh_digest(mesh),), SOURCES, build, stacklevel=3)
    return FieldData(*arrays)


def compute_field(mesh: MeshData) -> FieldData:
    count = mesh.face_count
    corners = mesh.vertices[:, :3].astype(np.float64).reshape(-1, 3, 3)
    local_bounds = mesh.bounds - mesh.origin
    extent = float(np.max(local_bounds[1] - local_bounds[0])) or 1.0
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    face_normals = np.divide(cross, length, out=np.zeros_like(cross), where=length > 0)
    box = box_projection_uv(corners, face_normals, local_bounds)
    empty = FieldData(box.astype(np.float32), np.zeros((count, 3), np.float32), np.zeros(count, np.float32),
                      np.full(count, -1, np.int32))  # fmt: skip
    if count > MAX_FIELD_FACES:
        warnings.warn(
            f"mesh {mesh.name!r} has {count} faces, more than the {MAX_FIELD_FACES} a direction field is "
            "computed for: uv = 'field' draws it with the box projection",
            RuntimeWarning,
            stacklevel=2,
        )
        return empty
    try:
        welded = field_module.weld(mesh.vertices)
        frames = field_module.face_frames(welded, extent)
        field = field_module.direction_field(welded, extent)
        uv, patch = uv_module.field_uv(welded, frames, field, extent)
    except (ValueError, ArithmeticError, MemoryError, np.linalg.LinAlgError) as exc:
        warnings.warn(
            f"mesh {mesh.name!r}: no direction field ({type(exc).__name__}: {exc}): uv = 'field' draws it with "
            "the box projection",
            RuntimeWarning,
            stacklevel=2,
        )
        return empty
    fitted = (patch >= 0) & np.isfinite(uv).all(axis=(1, 2))
    # Faces with no area draw nothing (prepare_mesh collapses them): their box UVs go unsaid.
    missing = int(np.count_nonzero(~fitted & frames.valid))
    if missing:
        warnings.warn(
            f"mesh {mesh.name!r}: no direction field on {missing} of its {count} faces (a face alone, facing "
            "straight up, has no direction to take): uv = 'field' draws them with the box projection",
            RuntimeWarning,
            stacklevel=2,
        )
    uv = np.where(fitted[:, None, None], uv, box)
    direction = np.where(fitted[:, None], field.direction, 0.0)
    return FieldData(uv.astype(np.float32), direction.astype(np.float32), field.anisotropy.astype(np.float32),
                     np.where(fitted, patch, -1).astype(np.int32))  # fmt: skip


def field_mesh(mesh: MeshData) -> MeshData:
    """The mesh with its field UVs in place of its own: the same object for the same mesh (the
    raster pass uploads meshes by identity)."""
    made = _made.get(mesh)
    if made is None:
        vertices = mesh.vertices.copy()
        vertices[:, UV_COLUMNS] = field_data(mesh).uv.reshape(-1, 2)
        made = dataclasses.replace(mesh, vertices=vertices, has_uv=True, name=mesh.name)
        _made[mesh] = made
    return made
