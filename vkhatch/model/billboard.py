"""Billboards: hand-drawn illustrations placed in a 3D scene and lit like the meshes around
them (the seed's "Lighting Hand-drawn Illustrations", Figure 6).

A `Billboard` is a drawing (an RGBA image, or ink on paper of a given colour), where it
stands (`position`: the drawing's centre, in world space), how tall it is (`height`, world
units; the width follows the image's aspect), which way it faces, and its shape: the normals
the scene's lights see on it. The shape is

- a tuple of `Primitive`s (the seed's way): spheres, ellipsoids, capsules, cylinders, boxes
  and cones in the drawing's frame, evaluated into a normal map by the compute pass
  glsl/billboard_normals.comp (twin: vkhatch/reference/billboard.py);
- "auto": normals inflated from the drawing's silhouette (vkhatch/textures/inflate.py);
- a normal map: an image (path or array) of the drawing's size, RGB = (n + 1) / 2.

**The drawing's frame.** Origin at the drawing's centre, x to the right, y up, z toward the
viewer; one unit is the drawing's height, so the drawing spans x in [-aspect/2, aspect/2],
y in [-1/2, 1/2], and the billboard's plane is z = 0. A normal map holds, per texel of the
drawing (row 0 at the top), the unit normal in that frame (xyz) and the depth (w): the height
of the surface above the plane, in the same units.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vkhatch.checks import choice, colour, finite, vector, world_length, world_vector
from vkhatch.errors import InputError
from vkhatch.model.mesh import VERTEX_FLOATS, MeshData
from vkhatch.model.style import MAX_REPEATS
from vkhatch.textures.image_file import read_image_file, unit_pixels

MAX_PRIMITIVES = 16  # the normal-map pass's uniform block holds this many

PRIMITIVE_KINDS = ("sphere", "ellipsoid", "capsule", "cylinder", "box", "cone")
# How many numbers `size` takes, and what they are (all positive, in units of the drawing's height).
SIZE_FIELDS = {
    "sphere": ("radius",),
    "ellipsoid": ("semi-axis x", "semi-axis y", "semi-axis z"),
    "capsule": ("radius", "half length"),  # a segment along the local y axis, rounded by the radius
    "cylinder": ("radius", "half height"),  # along the local y axis, capped
    "box": ("half width", "half height", "half depth"),
    "cone": ("radius", "height"),  # base disc of the radius at local y = -height/2, apex at +height/2
}
FACINGS = ("camera", "vertical", "fixed")
MAX_DRAWING_SIDE = 4096
COVERAGE_MIN = 0.5  # texels with coverage below this are not part of the billboard
INK_THRESHOLD = 0.25  # ink on paper: a texel is ink where it differs from the paper by more than this


@dataclass(frozen=True)
class Primitive:
    """One primitive of a billboard's shape, in the drawing's frame (units of its height).

    `size` per kind (see SIZE_FIELDS): sphere (radius,), ellipsoid (a, b, c), capsule
    (radius, half length), cylinder (radius, half height), box (half extents), cone
    (radius, height). `rotation` is in degrees about x, then y, then z (fixed axes)."""

    kind: str
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, ...] = (0.5,)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        kind = choice("primitive kind", self.kind, PRIMITIVE_KINDS)
        set_ = object.__setattr__
        set_(self, "position", vector(f"{kind} position", self.position))
        set_(self, "rotation", vector(f"{kind} rotation", self.rotation))
        names = SIZE_FIELDS[kind]
        size = (self.size,) if np.isscalar(self.size) else self.size
        size = vector(f"{kind} size ({', '.join(names)})", size, len(names))
        for name, value in zip(names, size, strict=True):
            if value <= 0.0:
                raise InputError(f"{kind} {name} must be positive, got {value:g}")
        set_(self, "size", size)

    @property
    def extent(self) -> tuple[float, float, float]:
        """The size as three numbers the pass and the twin take (x, y, z semantics per kind)."""
        s = self.size
        if self.kind == "sphere":
            return (s[0], s[0], s[0])
        if self.kind in ("ellipsoid", "box"):
            return s  # type: ignore[return-value]
        return (s[0], s[1], s[0])  # capsule, cylinder, cone: radius, length along y

    @property
    def rotation_matrix(self) -> np.ndarray:
        """(3, 3) float64: local -> drawing frame."""
        from scipy.spatial.transform import Rotation

        return Rotation.from_euler("xyz", self.rotation, degrees=True).as_matrix()


def as_primitive(value: object, index: int) -> Primitive:
    """A Primitive, or a mapping of its fields (a scene file's table)."""
    if isinstance(value, Primitive):
        return value
    if isinstance(value, dict):
        unknown = set(value) - {"kind", "position", "size", "rotation"}
        if unknown:
            raise InputError(f"primitive {index}: unknown key(s) {', '.join(sorted(unknown))}")
        if "kind" not in value:
            raise InputError(f"primitive {index}: needs a kind ({', '.join(PRIMITIVE_KINDS)})")
        return Primitive(**value)
    raise InputError(f"primitive {index} must be a vkhatch.Primitive or a table of its fields, got {value!r}")


def read_image(path: str | Path, what: str) -> np.ndarray:
    """An image file as float64 (H, W, C) in [0, 1], C = 1 to 4; one-line InputError otherwise."""
    path = Path(path)
    image = read_image_file(path, what, MAX_DRAWING_SIDE)
    return as_unit_image(image, f"{what} {path}")


def as_unit_image(image: object, what: str) -> np.ndarray:
    """An array as float64 (H, W, C) in [0, 1] (integers scaled by their maximum)."""
    array = np.asarray(image)
    if array.ndim == 2:
        array = array[..., None]
    if array.ndim != 3 or array.size == 0 or not 1 <= array.shape[2] <= 4:
        raise InputError(f"{what}: not a grey, grey+alpha, RGB or RGBA image (shape {array.shape})")
    if max(array.shape[:2]) > MAX_DRAWING_SIDE:
        raise InputError(f"{what}: {array.shape[1]}x{array.shape[0]} pixels, at most {MAX_DRAWING_SIDE} per side")
    return unit_pixels(array, what)


def _image(value: object, what: str) -> np.ndarray:
    if isinstance(value, (str, Path)):
        return read_image(value, what)
    if value is None:
        raise InputError(f"{what} is missing (give a PNG path or an image array)")
    return as_unit_image(value, what)


def drawing_rgba(image: np.ndarray, paper: tuple[float, float, float] | None) -> np.ndarray:
    """(H, W, 4) float64: the drawing's colour and its coverage (alpha).

    With `paper` None the image's alpha is the coverage (an image without alpha covers its
    whole rectangle). With a paper colour, ink is every texel farther than INK_THRESHOLD
    from the paper (largest channel difference), and the coverage is the ink with every
    region it encloses filled (scipy.ndimage.binary_fill_holes): an outline drawing covers
    its inside too, so the inside can be hatched."""
    from scipy import ndimage

    channels = image.shape[2]
    rgb = image[..., :3] if channels >= 3 else np.repeat(image[..., :1], 3, axis=2)
    alpha = image[..., -1] if channels in (2, 4) else np.ones(image.shape[:2])
    if paper is not None:
        ink = (np.abs(rgb - np.asarray(paper)).max(axis=-1) > INK_THRESHOLD) & (alpha >= COVERAGE_MIN)
        alpha = ndimage.binary_fill_holes(ink).astype(np.float64)
    return np.concatenate([rgb, alpha[..., None]], axis=-1)


def decode_normal_map(image: np.ndarray) -> np.ndarray:
    """An RGB(A) normal map in [0, 1] (n = 2 rgb - 1, z toward the viewer) as (H, W, 4)
    float64: unit normals, depth 0."""
    if image.shape[2] < 3:
        raise InputError("a normal map needs RGB channels (n = 2 * rgb - 1)")
    n = 2.0 * image[..., :3] - 1.0
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.where(length > 1e-6, n / np.maximum(length, 1e-12), (0.0, 0.0, 1.0))
    return np.concatenate([n, np.zeros(n.shape[:2] + (1,))], axis=-1)


@dataclass(frozen=True, eq=False)
class Billboard:
    """A drawing standing in a scene. See the module docstring for the frame and the shape.

    `image`: a PNG path or an array (grey, grey+alpha, RGB or RGBA; integers or floats in
    [0, 1]). `paper`: None (coverage = the image's alpha) or the paper colour of an ink
    drawing (coverage = the ink and what it encloses). `position`: the drawing's centre in
    world space. `height`: world units (> 0). `facing`: "camera" (turned to face the
    camera fully), "vertical" (turned about the world's vertical axis only, staying upright)
    or "fixed" (`rotation`, degrees about x, y, z, from a drawing facing +z)."""

    image: object
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    height: float = 1.0
    facing: str = "camera"
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shape: object = "auto"
    paper: tuple[float, float, float] | None = None
    name: str = "billboard"
    uv_density: float | None = None  # UV units per world unit; None: one per billboard height
    drawing: np.ndarray = field(init=False, repr=False)
    _cache: dict = field(init=False, repr=False, default_factory=dict)  # the quad, the normal map

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"a billboard's name must be a non-empty string, got {self.name!r}")
        what = f"billboard {self.name!r}"
        set_(self, "position", world_vector(f"{what} position", self.position))
        set_(self, "rotation", vector(f"{what} rotation", self.rotation))
        height = finite(f"{what} height", self.height)
        if height <= 0.0:
            raise InputError(f"{what} height must be positive, got {height:g}")
        set_(self, "height", world_length(f"{what} height", height))  # before the quad's arithmetic overflows
        set_(self, "facing", choice(f"{what} facing", self.facing, FACINGS))
        if self.uv_density is not None:
            density = finite(f"{what} uv_density", self.uv_density)
            if density <= 0.0:
                raise InputError(f"{what} uv_density must be positive, got {density:g}")
            if not 1.0 / MAX_REPEATS <= density * height <= MAX_REPEATS:  # the quad's UVs, in float32
                raise InputError(
                    f"{what} uv_density {density:g} gives {density * height:g} UV units along its height, "
                    f"outside {1.0 / MAX_REPEATS:g} to {MAX_REPEATS:g}"
                )
            set_(self, "uv_density", density)
        if self.paper is not None:
            set_(self, "paper", colour(f"{what} paper colour", self.paper))
        set_(self, "drawing", drawing_rgba(_image(self.image, f"{what} image"), self.paper))
        if not (self.drawing[..., 3] >= COVERAGE_MIN).any():
            raise InputError(f"{what} image covers nothing (no texel with coverage >= {COVERAGE_MIN})")
        set_(self, "shape", self._checked_shape(self.shape, what))

    def _checked_shape(self, shape: object, what: str) -> object:
        if isinstance(shape, str) and shape == "auto":
            return shape
        if isinstance(shape, (str, Path)) or isinstance(shape, np.ndarray):
            normals = decode_normal_map(_image(shape, f"{what} normal map"))
            if normals.shape[:2] != self.drawing.shape[:2]:
                h, w = normals.shape[:2]
                raise InputError(f"{what} normal map is {w}x{h} pixels, the drawing {self.pixels[0]}x{self.pixels[1]}")
            return normals
        if isinstance(shape, (tuple, list)):
            if not shape:
                raise InputError(f"{what} shape needs at least one primitive")
            if len(shape) > MAX_PRIMITIVES:
                raise InputError(f"{what} shape has {len(shape)} primitives, at most {MAX_PRIMITIVES}")
            return tuple(as_primitive(p, i) for i, p in enumerate(shape))
        raise InputError(f"{what} shape must be 'auto', primitives, or a normal map (path or array), got {shape!r}")

    @property
    def pixels(self) -> tuple[int, int]:
        """(width, height) of the drawing in texels."""
        return self.drawing.shape[1], self.drawing.shape[0]

    @property
    def aspect(self) -> float:
        return self.pixels[0] / self.pixels[1]

    @property
    def width(self) -> float:
        """World units."""
        return self.height * self.aspect

    @property
    def coverage(self) -> np.ndarray:
        """(H, W) bool: the texels that are part of the billboard."""
        return self.drawing[..., 3] >= COVERAGE_MIN

    @property
    def primitives(self) -> tuple[Primitive, ...]:
        return self.shape if isinstance(self.shape, tuple) else ()

    @property
    def uv_per_unit(self) -> float:
        """UV units per unit of the drawing's frame (its height)."""
        return 1.0 if self.uv_density is None else self.uv_density * self.height

    def quad_mesh(self):
        """The billboard's quad as a MeshData (made once): two triangles spanning the drawing in
        its own frame (z = 0, normal +z), UVs = drawing coordinates x uv_per_unit, the drawing
        (RGB, coverage in alpha) as its texture. Its bounds are the cube around the drawing's
        half diagonal, so framing and culling hold whichever way it turns."""
        if "quad" not in self._cache:
            half_w, half_h = self.aspect / 2.0, 0.5
            corners = np.array([(-half_w, -half_h), (half_w, -half_h), (half_w, half_h), (-half_w, half_h)])
            vertices = np.zeros((6, VERTEX_FLOATS), np.float32)
            for row, corner in enumerate(corners[[0, 1, 2, 0, 2, 3]]):
                vertices[row, 0:2] = corner
                vertices[row, 3:6] = (0.0, 0.0, 1.0)
                vertices[row, 6:8] = corner * self.uv_per_unit
                vertices[row, 8:12] = 1.0
            r = float(np.hypot(half_w, half_h))
            texture = np.round(self.drawing * 255.0).astype(np.uint8)
            texture[..., 3] = np.where(self.coverage, 255, 0)
            self._cache["quad"] = MeshData(
                vertices=vertices, bounds=np.array([[-r, -r, -r], [r, r, r]]), has_uv=True,
                name=self.name, texture=texture[::-1].copy(),  # row 0 at v = 0: the drawing's bottom
            )  # fmt: skip
        return self._cache["quad"]

    def texture_transform(self) -> tuple[float, float, float, float]:
        """(scale u, scale v, offset u, offset v): the quad's UVs -> texture coordinates in [0, 1]
        (u across the drawing, v up it: the texture is stored bottom row first)."""
        k = self.uv_per_unit
        return (1.0 / (k * self.aspect), 1.0 / k, 0.5, 0.5)

    def rotation_for(self, view: np.ndarray | None) -> np.ndarray:
        """(3, 3) drawing frame -> world for a camera's view matrix (world -> view): "camera":
        the camera's right, up and back (parallel to the image plane); "vertical": turned about
        the world's +y toward the camera's eye, upright; "fixed": `rotation`."""
        from scipy.spatial.transform import Rotation

        if self.facing == "fixed" or view is None:
            return Rotation.from_euler("xyz", self.rotation, degrees=True).as_matrix()
        camera_axes = view[:3, :3].T  # columns: right, up, back in world space
        if self.facing == "camera":
            return camera_axes
        eye = -camera_axes @ view[:3, 3]
        back = eye - np.asarray(self.position)
        back[1] = 0.0
        for fallback in (camera_axes[:, 2], -camera_axes[:, 1]):  # the eye straight above or below
            if np.linalg.norm(back) >= 1e-9:
                break
            back = fallback * (1.0, 0.0, 1.0)  # toward the view's back, else the screen's bottom
        back /= np.linalg.norm(back)
        up = np.array([0.0, 1.0, 0.0])
        return np.stack([np.cross(up, back), up, back], axis=1)

    def transform_for(self, view: np.ndarray | None) -> np.ndarray:
        """(4, 4) drawing frame -> world: scaled by the height, turned for the camera, at `position`."""
        matrix = np.eye(4)
        matrix[:3, :3] = self.rotation_for(view) * self.height
        matrix[:3, 3] = self.position
        return matrix

    def moved_to(self, position) -> Billboard:
        """The same billboard at another `position`: its checked drawing, quad and normal map
        are shared, not made again (none of them depends on where it stands)."""
        moved = copy.copy(self)
        object.__setattr__(moved, "position", vector(f"billboard {self.name!r} position", position))
        return moved
