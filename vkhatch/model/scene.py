"""Scenes: several objects, each a mesh with a transform, a material and a style of its
own, under shared lights and one camera. One mesh is the one-object scene (`Scene.single`).

Objects may share a MeshData (instances): the raster pass uploads each distinct mesh once
and draws it once per object with that object's transform.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from vkhatch.checks import WORLD_LIMIT, colour
from vkhatch.errors import InputError
from vkhatch.model.billboard import Billboard
from vkhatch.model.camera import Camera
from vkhatch.model.light import Light, Material, as_material
from vkhatch.model.mesh import MeshData
from vkhatch.model.presets import preset_style
from vkhatch.model.style import HatchingStyle

MAX_OBJECTS = 4096  # object ids are stored in the G-buffer's object-id channel
FLOAT32_MAX = float(np.finfo(np.float32).max)
SINGULAR_RATIO = 1e-9  # smallest / largest singular value below it: flattened far below float32's precision


def as_transform(value: object, argument: str = "transform") -> np.ndarray:
    """A 4x4 affine matrix (float64, last row 0 0 0 1, invertible, finite); None is identity."""
    if value is None:
        return np.eye(4)
    try:
        matrix = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{argument} must be a 4x4 matrix of numbers, got {value!r}") from None
    if matrix.shape != (4, 4):
        raise InputError(f"{argument} must be a 4x4 matrix, got shape {matrix.shape}")
    if not np.isfinite(matrix).all():
        raise InputError(f"{argument} has a non-finite entry")
    if not np.allclose(matrix[3], (0, 0, 0, 1)):
        raise InputError(f"{argument} must be affine (last row 0 0 0 1), got {matrix[3].tolist()}")
    largest = float(np.abs(matrix).max())
    if largest > FLOAT32_MAX:  # the GPU draws in float32 (and the framing would overflow first)
        raise InputError(f"{argument} has entries too large: {largest:g}, beyond the float32 range the GPU uses")
    # Singular relative to its own scale, so a tiny uniform scale (micrometres to metres) is not:
    # its singular values, of the matrix scaled to entries at most 1 (no overflow or underflow).
    linear = matrix[:3, :3]
    size = float(np.abs(linear).max())
    singular = np.linalg.svd(linear / size, compute_uv=False) if size > 0.0 else np.zeros(3)  # largest first
    if size == 0.0 or singular[-1] < SINGULAR_RATIO * singular[0]:
        raise InputError(f"{argument} is singular (it flattens the object)")
    return matrix


def check_world_size(box: np.ndarray, what: str) -> None:
    """Refuse a world box the GPU cannot draw faithfully in float32: reaching beyond
    WORLD_LIMIT from the origin, or less than 1 / WORLD_LIMIT across (vkhatch.checks)."""
    reach = float(np.abs(box).max())
    if not reach <= WORLD_LIMIT:
        raise InputError(
            f"{what} reaches {reach:g} world units from the origin, beyond the ±{WORLD_LIMIT:g} the GPU draws in float32"
        )
    size = float(np.max(box[1] - box[0]))
    if size < 1.0 / WORLD_LIMIT:
        raise InputError(
            f"{what} is {size:g} world units across, less than the {1.0 / WORLD_LIMIT:g} the GPU draws in float32"
        )


@dataclass(frozen=True, eq=False)
class SceneObject:
    """One object of a scene: `mesh` drawn at `transform` (object -> world) in `style`."""

    mesh: MeshData
    transform: np.ndarray = field(default_factory=lambda: np.eye(4))
    style: HatchingStyle = field(default_factory=HatchingStyle)
    material: Material = field(default_factory=Material)
    name: str = "object"
    # A vkhatch.model.billboard.Billboard when the object is one: its mesh is the quad,
    # its transform is set per frame from the camera, its normals come from its normal map.
    billboard: object = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if self.billboard is not None:
            if not isinstance(self.billboard, Billboard):
                raise InputError(f"billboard of object {self.name!r} must be a vkhatch.Billboard or None")
        if not isinstance(self.mesh, MeshData):
            raise InputError(
                f"mesh of object {self.name!r} must be a MeshData (vkhatch.load_mesh reads files and trimesh meshes), "
                f"got {type(self.mesh).__name__}"
            )
        set_(self, "transform", as_transform(self.transform, f"transform of object {self.name!r}"))
        check_world_size(self.world_bounds, f"object {self.name!r}")
        set_(self, "style", preset_style(self.style, f"style of object {self.name!r}"))
        set_(self, "material", as_material(self.material, f"material of object {self.name!r}"))
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"an object's name must be a non-empty string, got {self.name!r}")

    @classmethod
    def from_billboard(cls, board: Billboard, style: object = None, material: object = None) -> SceneObject:
        """A billboard as an object of a Scene. The default style is the default hatching drawn
        on the drawing (surface = "base"), so the drawing's lines stay."""
        style = dataclasses.replace(HatchingStyle(), surface="base") if style is None else style
        kwargs = {} if material is None else {"material": material}
        return cls(
            mesh=board.quad_mesh(), transform=board.transform_for(None), style=style, name=board.name,
            billboard=board, **kwargs,
        )  # fmt: skip

    @property
    def world_bounds(self) -> np.ndarray:
        """(2, 3) float64: the axis-aligned box around the transformed mesh bounds."""
        lo, hi = self.mesh.bounds
        corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        world = corners @ self.transform.T
        return np.array([world[:, :3].min(axis=0), world[:, :3].max(axis=0)])


@dataclass(frozen=True, eq=False)
class Scene:
    """Objects, lights, a camera (None: frame every object) and the paper colour (None:
    each style's own paper; a colour: one sheet for the whole picture)."""

    objects: tuple[SceneObject, ...]
    lights: tuple[Light, ...] = (Light(),)
    camera: Camera | None = None
    paper: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        objects = tuple(self.objects) if isinstance(self.objects, Iterable) else None
        if not objects or not all(isinstance(o, SceneObject) for o in objects):
            raise InputError(f"a scene needs 1 to {MAX_OBJECTS} SceneObjects, got {self.objects!r}")
        if len(objects) > MAX_OBJECTS:
            raise InputError(f"a scene holds at most {MAX_OBJECTS} objects, got {len(objects)}")
        object.__setattr__(self, "objects", objects)
        lights = tuple(self.lights)
        if not all(isinstance(light, Light) for light in lights):
            raise InputError(f"scene lights must be vkhatch.Light objects, got {self.lights!r}")
        object.__setattr__(self, "lights", lights)
        if self.camera is not None and not isinstance(self.camera, Camera):
            raise InputError(f"scene camera must be a vkhatch.Camera or None, got {self.camera!r}")
        if self.paper is not None:
            object.__setattr__(self, "paper", colour("scene paper colour", self.paper))

    def with_every_object(self, **changes) -> Scene:
        """The scene with `changes` (SceneObject fields: style=, material=, ...) given to every
        object, each checked again."""
        return dataclasses.replace(self, objects=tuple(dataclasses.replace(o, **changes) for o in self.objects))

    @classmethod
    def single(
        cls,
        mesh: MeshData,
        style: HatchingStyle | str | None = None,
        material: Material | None = None,
        lights: Iterable[Light] = (Light(),),
        camera: Camera | None = None,
    ) -> Scene:
        """The one-object scene of `mesh` (`vkhatch.load_mesh` makes one of a file, a trimesh mesh,
        or None for the teapot) in `style` (a HatchingStyle or a preset name)."""
        obj = SceneObject(mesh=mesh, style=preset_style(style), material=as_material(material))
        return cls(objects=(obj,), lights=tuple(lights), camera=camera)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3): the world box around every object."""
        boxes = np.array([o.world_bounds for o in self.objects])
        return np.array([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])

    @property
    def styles(self) -> tuple[HatchingStyle, ...]:
        """The distinct styles, in the order objects first use them."""
        seen: dict[HatchingStyle, None] = {}
        for o in self.objects:
            seen.setdefault(o.style, None)
        return tuple(seen)
