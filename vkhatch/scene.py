"""What is drawn: the mesh (as the raster pass consumes it), the camera and the lights."""

from __future__ import annotations

import contextlib
import logging
import math
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from vkhatch.checks import colour, real, vector
from vkhatch.errors import InputError

VERTEX_FLOATS = 12  # position xyz, normal xyz, uv, colour rgba
BOX_PROJECTION_REPEATS = 2.0


@dataclass(frozen=True, eq=False)
class MeshData:
    """A triangle soup ready for the vertex buffer: 3 rows per face of (position, normal, uv)."""

    vertices: np.ndarray  # (3 * faces, 12) float32
    bounds: np.ndarray  # (2, 3) float64: min and max corner
    has_uv: bool  # False: the UVs are the fallback box projection
    name: str = "mesh"
    texture: np.ndarray | None = None  # (H, W, 4) uint8 base-colour texture, sampled at the mesh UVs
    has_colors: bool = False  # vertex or face colours were given (else the colour column is white)
    # Watertight and consistently wound, every body turned outward: its back faces are
    # hidden from any camera outside it, so the raster pass culls them.
    closed: bool = False
    # Where the vertex positions are measured from (world = position + origin), in float64:
    # a mesh far from the world origin is re-centred before the float32 upload (the raster
    # pass puts the origin back into its model-view matrix, computed in float64).
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def face_count(self) -> int:
        return len(self.vertices) // 3

    @property
    def center(self) -> np.ndarray:
        return self.bounds.mean(axis=0)

    @property
    def world_positions(self) -> np.ndarray:
        """The vertex positions in world space, float64 (the soup stores them from `origin`)."""
        return self.vertices[:, :3].astype(np.float64) + self.origin

    @property
    def radius(self) -> float:
        """Radius of the sphere around the bounding box: what camera framing must fit."""
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]) / 2)


def box_frame(bounds: np.ndarray) -> tuple[np.ndarray, float]:
    """(corner, scale): box units are (position - corner) * scale, the largest bounding-box
    extent spanning BOX_PROJECTION_REPEATS of them (the box projection's and triplanar's)."""
    extent = float(np.max(bounds[1] - bounds[0])) or 1.0
    return np.asarray(bounds[0], dtype=np.float64), BOX_PROJECTION_REPEATS / extent


def box_projection_uv(corners: np.ndarray, face_normals: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Fallback UVs for meshes without them: each face is projected along the axis its
    normal is closest to, in units of the largest bounding-box extent.

    The largest extent spans BOX_PROJECTION_REPEATS units: on the teapot that is about
    the density its own UVs have (vkhatch.data.teapot.UV_UNIT_LENGTH). Every face gets a planar, distortion-free parametrisation (so hatching strokes keep
    their width); faces projected along different axes meet at visible seams.
    corners: (F, 3, 3) positions; face_normals: (F, 3). Returns (F, 3, 2).
    """
    corner, scale = box_frame(bounds)
    local = (corners - corner) * scale
    axis = np.argmax(np.abs(face_normals), axis=1)
    keep = np.array([[1, 2], [0, 2], [0, 1]])[axis]  # drop the dominant axis
    return np.take_along_axis(local, keep[:, None, :], axis=2)


@contextlib.contextmanager
def _quiet_trimesh():
    """trimesh logs warnings (and, without scipy, a traceback) while loading; its logger has
    no handler, so Python would print them on stderr. vkhatch reports problems itself."""
    log = logging.getLogger("trimesh")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        log.setLevel(level)


def _scene_mesh(scene: trimesh.Scene) -> trimesh.Trimesh | None:
    """A scene's triangle meshes in world space, as one mesh (empty if it has none)."""
    if not any(isinstance(g, trimesh.Trimesh) for g in scene.geometry.values()):
        return trimesh.Trimesh()  # refused below as "has no triangles"
    mesh = scene.to_mesh() if hasattr(scene, "to_mesh") else scene.dump(concatenate=True)
    return mesh if isinstance(mesh, trimesh.Trimesh) else None


def _vertex_normals(mesh: trimesh.Trimesh) -> np.ndarray:
    """The mesh's vertex normals (from the file, or computed by trimesh)."""
    with _quiet_trimesh(), np.errstate(all="ignore"):  # broken normals are replaced by face normals
        return np.asarray(mesh.vertex_normals, dtype=np.float64)


def prepare_mesh(mesh: trimesh.Trimesh, name: str = "mesh") -> MeshData:
    """Validate a trimesh mesh and flatten it into the raster pass's vertex layout."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if len(faces) == 0 or len(vertices) == 0:
        raise InputError(f"mesh {name!r} has no triangles")
    bad = int(np.count_nonzero(~np.isfinite(vertices).all(axis=1)))
    if bad:
        raise InputError(f"mesh {name!r} has {bad} vertices with NaN or infinite coordinates")
    with np.errstate(over="ignore"):
        too_large = int(np.count_nonzero(~np.isfinite(vertices.astype(np.float32)).all(axis=1)))
    if too_large:
        raise InputError(f"mesh {name!r} has {too_large} vertices beyond the float32 range the GPU uses")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise InputError(f"mesh {name!r} has face indices outside its {len(vertices)} vertices")
    bounds = np.stack([vertices.min(axis=0), vertices.max(axis=0)])
    if not np.any(bounds[1] - bounds[0] > 0):
        raise InputError(f"mesh {name!r} is a single point")
    origin = recentring_origin(bounds)
    faces, closed = orient_closed(vertices - origin, faces)  # merging vertices rounds them: near 0
    corners = vertices[faces]  # (F, 3, 3)

    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(face_normals, axis=1, keepdims=True)
    face_normals = np.divide(face_normals, lengths, out=np.zeros_like(face_normals), where=lengths > 0)

    normals = _vertex_normals(mesh)[faces]
    normal_len = np.linalg.norm(normals, axis=2, keepdims=True)
    broken = ~np.isfinite(normals).all(axis=2, keepdims=True) | (normal_len < 1e-12)
    normals = np.where(broken, face_normals[:, None, :], normals)

    uv = getattr(mesh.visual, "uv", None)
    has_uv = uv is not None and len(uv) == len(vertices) and bool(np.isfinite(uv).all())
    corner_uv = np.asarray(uv, dtype=np.float64)[faces] if has_uv else box_projection_uv(corners, face_normals, bounds)

    corner_colors, has_colors = _corner_colors(mesh, faces)
    material_color = _material_color(mesh)
    if material_color is not None:
        corner_colors = corner_colors * material_color
        has_colors = True
    texture = _base_color_texture(mesh) if has_uv else None
    corner_uv = corner_uv - uv_shift(corner_uv)
    soup = np.concatenate([corners - origin, normals, corner_uv, corner_colors], axis=2).reshape(-1, VERTEX_FLOATS)
    return MeshData(
        vertices=np.ascontiguousarray(soup, dtype=np.float32),
        bounds=bounds,
        has_uv=has_uv,
        name=name,
        texture=texture,
        has_colors=has_colors,
        closed=closed,
        origin=origin,
    )


# Re-centring (float64, before the float32 upload): float32 keeps about 7 digits, so a mesh
# far from the world origin, or UVs far from 0, lose their detail on the GPU. Meshes whose
# centre lies farther than RECENTRE_RADII radii from the origin are re-centred on it;
# UVs whose median is at least UV_RECENTRE_AT are shifted by a whole number (which keeps the
# stroke pattern wherever the stroke texture repeats a whole number of times per UV unit).
RECENTRE_RADII = 1.0
UV_RECENTRE_AT = 64.0


def recentring_origin(bounds: np.ndarray) -> np.ndarray:
    center = bounds.mean(axis=0)
    radius = float(np.linalg.norm(bounds[1] - bounds[0]) / 2)
    return center if np.linalg.norm(center) > RECENTRE_RADII * max(radius, 1e-30) else np.zeros(3)


def uv_shift(corner_uv: np.ndarray) -> np.ndarray:
    """A whole-number shift bringing the UVs' median near 0, or 0 where they are near already."""
    median = np.median(corner_uv.reshape(-1, 2), axis=0)
    return np.where(np.abs(median) >= UV_RECENTRE_AT, np.floor(median), 0.0)


def orient_closed(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, bool]:
    """(faces, closed): whether the mesh is watertight and consistently wound once coincident
    vertices are merged (files split them at UV and normal seams), and if so its faces with
    each connected body turned outward (positive signed volume). Open meshes come back as
    they are."""
    shape = trimesh.Trimesh(vertices, faces, process=True, validate=False)  # merges coincident vertices
    if len(shape.faces) != len(faces) or not (shape.is_watertight and shape.is_winding_consistent):
        return faces, False
    body = _bodies(np.asarray(shape.faces), len(shape.vertices))
    corners = np.asarray(shape.vertices)[shape.faces]
    volume = np.bincount(body, weights=np.einsum("ij,ij->i", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])))
    scale = float(np.max(vertices.max(axis=0) - vertices.min(axis=0))) ** 3
    if np.any(np.abs(volume[np.unique(body)]) <= 1e-9 * scale):
        return faces, False  # a flat body has no outside to turn to
    inward = volume[body] < 0
    oriented = faces.copy()
    oriented[inward] = faces[inward][:, ::-1]
    return oriented, True


def _bodies(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """The connected body of each face, labelled by one of its vertices: hook and compress
    in numpy (trimesh's own needs scipy or networkx). About 0.1 s for 300k faces."""
    labels = np.arange(vertex_count)
    a, b = faces.ravel(), np.roll(faces, -1, axis=1).ravel()  # the three edges of every face
    while True:
        roots_a, roots_b = labels[a], labels[b]
        joined = labels.copy()
        np.minimum.at(joined, roots_a, roots_b)  # hook each root onto the lower root across an edge
        np.minimum.at(joined, roots_b, roots_a)
        while not np.array_equal(joined[joined], joined):
            joined = joined[joined]  # compress: every vertex points at its root
        if np.array_equal(joined, labels):
            return labels[faces[:, 0]]
        labels = joined


def _corner_colors(mesh: trimesh.Trimesh, faces: np.ndarray) -> tuple[np.ndarray, bool]:
    """Per-corner RGBA in [0, 1] from vertex or face colours; white when the mesh has none."""
    visual = mesh.visual
    white = np.ones((len(faces), 3, 4))
    if getattr(visual, "kind", None) == "vertex":
        colors = np.asarray(visual.vertex_colors, dtype=np.float64) / 255.0
        if colors.shape == (len(mesh.vertices), 4):
            return colors[faces], True
    if getattr(visual, "kind", None) == "face":
        colors = np.asarray(visual.face_colors, dtype=np.float64) / 255.0
        if colors.shape == (len(faces), 4):
            return np.repeat(colors[:, None, :], 3, axis=1), True
    return white, False


def _is_placeholder(material) -> bool:
    """trimesh gives meshes without a material a grey placeholder (a tiny uniform image)."""
    image = getattr(material, "image", None)
    if image is None or image.size[0] * image.size[1] > 4:
        return False
    pixels = np.asarray(image.convert("RGBA"))
    return bool(np.all(pixels == pixels[0, 0]))


def _material_color(mesh: trimesh.Trimesh) -> np.ndarray | None:
    """The file's flat material colour (OBJ Kd, glTF baseColorFactor) of an untextured
    material, as RGBA in [0, 1]."""
    material = getattr(mesh.visual, "material", None)
    if material is None or _is_placeholder(material):
        return None
    if getattr(material, "image", None) is not None or getattr(material, "baseColorTexture", None) is not None:
        return None  # textured: the texture carries the colour (trimesh defaults the factor to grey)
    color = getattr(material, "main_color", None)
    if color is None:
        return None
    rgba = np.asarray(color, dtype=np.float64).reshape(-1)[:4] / 255.0
    return None if rgba.shape != (4,) or np.all(rgba == 1.0) else rgba


def _base_color_texture(mesh: trimesh.Trimesh) -> np.ndarray | None:
    """The material's base-colour image as (H, W, 4) uint8, if trimesh loaded one."""
    material = getattr(mesh.visual, "material", None)
    image = getattr(material, "baseColorTexture", None) or getattr(material, "image", None)
    if image is None:
        return None
    try:
        rgba = np.asarray(image.convert("RGBA"), dtype=np.uint8)
    except Exception:  # an image trimesh could not decode: render without it
        return None
    if rgba.ndim != 3 or not rgba.size or _is_placeholder(material):
        return None
    # Image rows run top to bottom; UV v runs bottom to top.
    return np.ascontiguousarray(rgba[::-1])


# Python modules that trimesh's optional loaders import -> the pip package providing each.
PACKAGE_OF_MODULE = {"collada": "pycollada", "charset_normalizer": "charset-normalizer", "cv2": "opencv-python"}
# Extensions trimesh reads that hold no triangles, with what to say.
NOT_MESH_FORMATS = {"xyz": "holds points, not triangles"}
COMPOUND_SUFFIXES = ("tar.gz", "tar.bz2")


def _package_of(exc: ImportError) -> str:
    """The pip package whose absence an ImportError reports."""
    named = re.search(r"No module named '([^'.]+)", str(exc))  # trimesh re-raises without .name
    module = exc.name or (named.group(1) if named else None)
    if module:
        module = module.split(".")[0]
        return PACKAGE_OF_MODULE.get(module, module)
    found = re.search(r"pip install (\S+?)`?$", str(exc))  # e.g. trimesh's "missing `pip install pycollada`"
    return found.group(1) if found else "an optional package"


def mesh_formats() -> dict[str, str | None]:
    """Every file extension trimesh has a mesh loader for -> None where it works here, else the
    package it needs (not installed)."""
    from trimesh.exchange import load as loaders

    formats: dict[str, str | None] = {}
    for name, loader in {**loaders.mesh_loaders, **loaders.compressed_loaders}.items():
        if name == "stl_ascii" or name in NOT_MESH_FORMATS:  # an internal name; point clouds
            continue
        formats[name] = None
        if isinstance(loader, trimesh.exceptions.ExceptionWrapper):
            try:
                loader()  # a loader whose import failed re-raises that ImportError when called
            except ImportError as exc:
                formats[name] = _package_of(exc)
            except Exception:
                formats[name] = "an optional package"
    return dict(sorted(formats.items()))


def mesh_format(path: Path) -> str:
    """The format trimesh picks for a file name: its extension, lowercase, without the dot."""
    name = path.name.lower()
    for compound in COMPOUND_SUFFIXES:
        if name.endswith("." + compound):
            return compound
    return path.suffix.lower().lstrip(".")


def _reason(exc: BaseException) -> str:
    """A parser's exception as a short clause."""
    text = str(exc).strip().splitlines()[0].strip() if str(exc).strip() else ""
    if not text or isinstance(exc, (KeyError, IndexError, AttributeError, TypeError, OSError)):
        text = f"{type(exc).__name__}: {text}".rstrip(": ")
    return text if len(text) <= 100 else text[:97] + "..."


def check_mesh_path(path: Path) -> str:
    """The format of a mesh file that exists, is not empty and has a loader here; else the
    one line saying which of those it is not."""
    if not path.exists():
        raise InputError(f"mesh file {str(path)!r} does not exist")
    if not path.is_file():
        raise InputError(f"mesh path {str(path)!r} is not a file")
    fmt = mesh_format(path)
    formats = mesh_formats()
    if fmt in NOT_MESH_FORMATS:
        raise InputError(f"cannot read mesh {str(path)!r}: format {fmt.upper()} {NOT_MESH_FORMATS[fmt]}")
    if fmt not in formats:
        what = f"unknown format .{fmt}" if fmt else "no file extension to tell its format"
        raise InputError(f"cannot read mesh {str(path)!r}: {what} (`vkhatch formats` lists those it reads)")
    if formats[fmt] is not None:
        raise InputError(f"cannot read mesh {str(path)!r}: format {fmt.upper()} needs package {formats[fmt]}")
    if path.stat().st_size == 0:
        raise InputError(f"cannot read mesh {str(path)!r}: the file is empty")
    return fmt


def load_mesh(source: str | Path | trimesh.Trimesh | MeshData | None = None) -> MeshData:
    """A path to any file trimesh reads, a trimesh mesh, or None for the embedded Utah teapot."""
    if isinstance(source, MeshData):
        return source
    if source is None:
        from vkhatch.data.teapot import teapot

        return prepare_mesh(teapot(), name="teapot")
    if isinstance(source, trimesh.Trimesh):
        return prepare_mesh(source)
    if isinstance(source, trimesh.Scene):
        return prepare_mesh(source.to_mesh() if hasattr(source, "to_mesh") else source.dump(concatenate=True))
    if not isinstance(source, (str, os.PathLike)):
        raise InputError(f"mesh must be a file path, a trimesh mesh or None (the teapot), got {type(source).__name__}")
    path = Path(source)
    fmt = check_mesh_path(path)
    try:
        with _quiet_trimesh(), warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")  # parsers warn about what they skip; the checks below decide
            # Not force="mesh": that path concatenates through a scene and drops the normals the
            # file gives (an OBJ's vn); a scene is concatenated here instead.
            loaded = trimesh.load(path, process=False)
            if isinstance(loaded, trimesh.Scene):
                loaded = _scene_mesh(loaded)
    except ImportError as exc:
        raise InputError(
            f"cannot read mesh {str(path)!r}: format {fmt.upper()} needs package {_package_of(exc)}"
        ) from None
    except MemoryError:
        raise InputError(f"cannot read mesh {str(path)!r}: not enough memory to load it") from None
    except Exception as exc:  # trimesh raises many kinds; all mean the same to the user
        raise InputError(f"cannot read mesh {str(path)!r}: not a valid {fmt.upper()} file ({_reason(exc)})") from None
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"cannot read mesh {str(path)!r}: no triangles found")
    return prepare_mesh(loaded, name=path.name)


def _unit(v, what: str) -> np.ndarray:
    """Three finite numbers, not all zero, scaled to length 1 (without overflow for huge ones)."""
    a = np.array(vector(what, v), dtype=np.float64)
    largest = float(np.max(np.abs(a)))
    if largest == 0:
        raise InputError(f"{what} must not be the zero vector")
    a /= largest
    return a / np.linalg.norm(a)


@dataclass(frozen=True)
class Light:
    """A directional light (`direction` points from the surface toward the light, world
    space) or, when `position` is given, a point light there. A point light with a
    `range` fades as intensity / (1 + (distance / range)^2); without one it does not fade.
    """

    direction: tuple[float, float, float] = (-0.55, 0.7, 0.45)
    intensity: float = 0.9
    position: tuple[float, float, float] | None = None
    range: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", tuple(float(c) for c in _unit(self.direction, "light direction")))
        intensity = real("light intensity", self.intensity)
        if not (math.isfinite(intensity) and intensity >= 0):
            raise InputError(f"light intensity must be a finite number >= 0, got {self.intensity!r}")
        object.__setattr__(self, "intensity", intensity)
        if self.position is not None:
            object.__setattr__(self, "position", vector("light position", self.position))
        if self.range is not None:
            light_range = real("light range", self.range)
            if not (math.isfinite(light_range) and light_range > 0):
                raise InputError(f"light range must be a positive number, got {self.range!r}")
            object.__setattr__(self, "range", light_range)

    @property
    def is_point(self) -> bool:
        return self.position is not None

    def view_space(self, view: np.ndarray) -> np.ndarray:
        """The 8 floats the shaders read: xyz (direction or position, view space), intensity,
        kind (0 directional, 1 point), 1 / range^2 (0: no fade), 0, 0."""
        if self.is_point:
            xyz = (view @ np.array([*self.position, 1.0]))[:3]
            inverse_range2 = 0.0 if self.range is None else 1.0 / self.range**2
            return np.array([*xyz, self.intensity, 1.0, inverse_range2, 0.0, 0.0])
        xyz = view[:3, :3] @ np.asarray(self.direction)
        return np.array([*xyz, self.intensity, 0.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Material:
    """The mesh's surface: base colour (times vertex colours and texture, if any) and a
    Blinn-Phong specular term of strength `specular` and exponent `shininess`."""

    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    specular: float = 0.0
    shininess: float = 32.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "color", colour("material colour", self.color))
        specular = real("specular strength", self.specular)
        if not (math.isfinite(specular) and specular >= 0):
            raise InputError(f"specular strength must be a finite number >= 0, got {self.specular!r}")
        shininess = real("shininess", self.shininess)
        if not (math.isfinite(shininess) and 1.0 <= shininess <= 4096.0):
            raise InputError(f"shininess must be in [1, 4096], got {self.shininess!r}")
        object.__setattr__(self, "specular", specular)
        object.__setattr__(self, "shininess", shininess)


def as_material(value: object, argument: str = "material") -> Material:
    """A Material, or None for the default one; anything else is refused naming `argument`."""
    if value is None:
        return Material()
    if isinstance(value, Material):
        return value
    raise InputError(f"{argument} must be a vkhatch.Material, got {type(value).__name__} {value!r}")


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
        for name in ("eye", "target", "up"):
            object.__setattr__(self, name, vector(f"camera {name}", getattr(self, name)))
        fov = real("camera fov_y_deg", self.fov_y_deg)
        if not 0.0 < fov < 180.0:  # NaN fails too
            raise InputError(f"camera fov_y_deg must be between 0 and 180 degrees (exclusive), got {self.fov_y_deg!r}")
        near = real("camera near", self.near)
        if not (math.isfinite(near) and near > 0):
            raise InputError(f"camera near must be a positive number, got {self.near!r}")
        far = real("camera far", self.far)
        if not (math.isfinite(far) and far > near):
            raise InputError(f"camera far must be a finite number greater than near ({near:g}), got {self.far!r}")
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

    def projection_matrix(self, aspect: float) -> np.ndarray:
        """Vulkan clip space: y down (row 0 of the image is the top), depth in [0, 1]."""
        f = 1.0 / math.tan(math.radians(self.fov_y_deg) / 2)
        n, fa = self.near, self.far
        return np.array(
            [
                [f / aspect, 0, 0, 0],
                [0, -f, 0, 0],
                [0, 0, fa / (n - fa), n * fa / (n - fa)],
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
    distance = float(max(np.max(z + np.abs(x) / tan_x), np.max(z + np.abs(y) / tan_y), 1e-6))
    radius = max(mesh.radius, 1e-6)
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
    what is drawn (the sphere of `radius` about `center`) wherever the eye stands."""
    distance = float(np.linalg.norm(np.asarray(target) - np.asarray(eye)))
    reach = distance + 2.0 * radius + float(np.linalg.norm(np.asarray(target) - center))
    return Camera(
        eye=eye,
        target=target,
        up=up,
        fov_y_deg=fov,
        near=max(reach * 1e-4, 1e-4) if near is None else near,
        far=reach * 1.01 + 1e-3 if far is None else far,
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
