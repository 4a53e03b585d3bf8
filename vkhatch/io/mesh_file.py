"""Mesh files: every format trimesh reads, checked and loaded into a MeshData in one call (`load_mesh`)."""

from __future__ import annotations

import contextlib
import importlib.metadata
import inspect
import logging
import os
import re
import warnings
from pathlib import Path

import numpy as np

from vkhatch.checks import WORLD_LIMIT, path_exists
from vkhatch.data.teapot import teapot
from vkhatch.errors import InputError
from vkhatch.lazy import lazy_module
from vkhatch.model.mesh import (
    VERTEX_FLOATS,
    MeshData,
    _bodies,
    box_projection_uv,
    recentring_origin,
    uv_shift,
)
from vkhatch.textures.disk_cache import cached_arrays

trimesh = lazy_module("trimesh")

# Python modules that trimesh's optional loaders import -> the pip package providing each.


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
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise InputError(f"mesh {name!r} has vertices of shape {vertices.shape[1:]}, not 3D positions")
    bad = int(np.count_nonzero(~np.isfinite(vertices).all(axis=1)))
    if bad:
        raise InputError(f"mesh {name!r} has {bad} vertices with NaN or infinite coordinates")
    too_large = int(np.count_nonzero((np.abs(vertices) > WORLD_LIMIT).any(axis=1)))
    if too_large:
        raise InputError(
            f"mesh {name!r} has {too_large} vertices beyond ±{WORLD_LIMIT:g}, the world units the GPU draws in float32"
        )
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
    # A zero-area face covers nothing, but its corners, rounded to float32 and projected, can make a
    # sliver the rasterizer fills with a pixel of normal 0 (NaN once normalized): collapse it onto
    # its first corner, which no rasterizer covers. The face stays, so empty_picture_reason sees it.
    degenerate = lengths[:, 0] == 0
    corners = np.where(degenerate[:, None, None], corners[:, :1], corners)

    normals = _vertex_normals(mesh)[faces]
    normal_len = np.linalg.norm(normals, axis=2, keepdims=True)
    broken = ~np.isfinite(normals).all(axis=2, keepdims=True) | (normal_len < 1e-12)
    normals = np.where(broken, face_normals[:, None, :], normals)
    unset = np.linalg.norm(normals, axis=2, keepdims=True) < 1e-12  # a degenerate face's: finite all the same
    normals = np.where(unset, np.array([0.0, 0.0, 1.0]), normals)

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


def embedded_teapot() -> MeshData:
    """The embedded Utah teapot, prepared. Building it takes trimesh (to tell that it is
    closed) and half a second; the disk cache keeps the result, so a `vkhatch render` of the
    teapot imports no mesh library."""

    def build() -> list[np.ndarray]:
        mesh = prepare_mesh(teapot(), name="teapot")
        flags = np.array([mesh.has_uv, mesh.has_colors, mesh.closed])
        return [mesh.vertices, mesh.bounds, mesh.origin, flags]

    sources = (Path(__file__), Path(inspect.getfile(teapot)), Path(inspect.getfile(MeshData)))
    arguments = (importlib.metadata.version("trimesh"),)
    vertices, bounds, origin, flags = cached_arrays("teapot", arguments, sources, build)
    has_uv, has_colors, closed = (bool(f) for f in flags)
    return MeshData(
        vertices=vertices,
        bounds=bounds,
        has_uv=has_uv,
        name="teapot",
        has_colors=has_colors,
        closed=closed,
        origin=origin,
    )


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
    if not path_exists(path, "mesh file"):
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
        return embedded_teapot()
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
