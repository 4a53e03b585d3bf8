"""Scenes read from files: TOML scene files and glTF scenes (`load_scene`).

A TOML scene file (docs/scenes.md, "Scene files", is the reference):

    paper = [1.0, 0.98, 0.94]            # one sheet for the whole picture (default: each style's)

    [camera]                             # absent: frame every object
    eye = [6.0, 4.0, 8.0]
    target = [0.0, 0.5, 0.0]             # default: the centre of the scene
    fov = 35.0                           # vertical, degrees
    up = [0.0, 1.0, 0.0]
    near = 0.1                           # near and far default to planes around the scene
    far = 50.0

    [[light]]                            # absent: the default light
    direction = [-0.5, 0.7, 0.4]         # toward the light; or position = [x, y, z] (a point light)
    intensity = 0.9
    range = 10.0                         # point lights only: fades as 1 / (1 + (d / range)^2)
    shadows = true                       # the light casts shadows (default false)

    [[object]]
    name = "pot"
    mesh = "teapot"                      # teapot, knot, a file relative to this one, or a primitive:
                                         # { primitive = "box", extents = [4, 0.2, 3] }
    translate = [0.0, 0.1, 0.0]
    rotate = [0.0, 30.0, 0.0]            # degrees about x, then y, then z (world axes)
    scale = 1.0                          # or [sx, sy, sz]; or a full matrix = [[...] x 4] instead
    style = "ink"                        # a preset, a style file relative to this one, or a table
                                         # of style-file keys ({ preset = "ink", ink = [...] })
    material = { color = [0.9, 0.8, 0.7], specular = 0.5, shininess = 40.0 }

    [[billboard]]                        # a drawing standing in the scene (vkhatch/model/billboard.py)
    name = "vase"
    image = "vase"                       # the project's own vase drawing, or a PNG relative to this file
    paper = [0.97, 0.95, 0.90]           # ink on this paper (default for "vase"); absent: the alpha
    position = [0.0, 0.6, 0.0]           # the drawing's centre
    height = 1.2                         # world units; the width follows the image
    facing = "vertical"                  # "camera" (default), "vertical", or "fixed" with rotate = [...]
    shape = "vase"                       # "auto" (default), "vase" (its primitives), a normal-map PNG,
                                         # or [{ kind = "sphere", position = [...], size = 0.3 }, ...]
    uv_density = 2.0                     # UV units per world unit (default: one per height)
    style = "hatch"                      # as for objects (default: hatching on the drawing)

Values are checked, not coerced; a problem is one line naming the file, the object and
the key. Objects naming the same mesh share one MeshData (each mesh is loaded once).
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from vkhatch.checks import WORLD_LIMIT, colour, finite, flag, path_exists, vector, world_vector
from vkhatch.data import vase
from vkhatch.data.knot import torus_knot
from vkhatch.errors import InputError
from vkhatch.io.mesh_file import _quiet_trimesh, _reason, check_mesh_path, load_mesh, prepare_mesh
from vkhatch.io.style_file import FILE_KEYS, _typed, load_style_file, read_toml, style_from_table
from vkhatch.lazy import lazy_module
from vkhatch.model.billboard import Billboard
from vkhatch.model.camera import Camera, camera_toward
from vkhatch.model.effects import MAX_LIGHTS
from vkhatch.model.light import Light, Material
from vkhatch.model.mesh import MeshData
from vkhatch.model.presets import PRESETS
from vkhatch.model.scene import Scene, SceneObject, as_transform
from vkhatch.model.style import HatchingStyle

trimesh = lazy_module("trimesh")

GLTF_SUFFIXES = (".glb", ".gltf")
SCENE_KEYS = {"object", "billboard", "light", "camera", "paper"}
BILLBOARD_KEYS = {"name", "image", "paper", "position", "height", "facing", "rotate", "shape", "uv_density", "style",
                  "material"}  # fmt: skip
PRIMITIVE_TABLE_KEYS = {"kind", "position", "size", "rotation"}
BUILT_IN_DRAWINGS = ("vase",)
OBJECT_KEYS = {"name", "mesh", "translate", "rotate", "scale", "matrix", "style", "material"}
MATERIAL_KEYS = {"color", "specular", "shininess"}
CAMERA_KEYS = {"eye", "target", "fov", "up", "near", "far"}
LIGHT_KEYS = {"direction", "position", "intensity", "range", "shadows"}
BUILT_IN_MESHES = ("teapot", "knot")


def _plane(size: tuple[float, float]) -> trimesh.Trimesh:
    """A rectangle in the xz plane facing +y, with UVs in units of its longer side."""
    x, z = size[0] / 2, size[1] / 2
    vertices = np.array([[-x, 0, z], [x, 0, z], [x, 0, -z], [-x, 0, -z]])
    uv = (vertices[:, [0, 2]] * [1, -1] + [x, z]) / max(size)
    visual = trimesh.visual.TextureVisuals(uv=uv)
    return trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 3]], visual=visual, process=False)


# primitive -> (its keys -> (kind, default), the mesh built from them). Kinds as style files'.
PRIMITIVES: dict[str, tuple[dict[str, tuple[str, object]], Callable[..., trimesh.Trimesh]]] = {
    "box": ({"extents": ("triple", (1.0, 1.0, 1.0))}, lambda extents: trimesh.creation.box(extents)),
    "sphere": (
        {"radius": ("number", 1.0), "subdivisions": ("integer", 3)},
        lambda radius, subdivisions: trimesh.creation.icosphere(subdivisions, radius),
    ),
    "cylinder": (
        {"radius": ("number", 0.5), "height": ("number", 1.0), "sections": ("integer", 48)},
        lambda radius, height, sections: trimesh.creation.cylinder(radius, height, sections=sections),
    ),
    "torus": (
        {"major_radius": ("number", 1.0), "minor_radius": ("number", 0.3), "sections": ("integer", 48)},
        lambda major_radius, minor_radius, sections: trimesh.creation.torus(
            major_radius, minor_radius, major_sections=sections, minor_sections=max(sections // 2, 3)
        ),
    ),
    "plane": ({"size": ("pair", (1.0, 1.0))}, lambda size: _plane(size)),
}
PRIMITIVE_LIMITS = {"subdivisions": (0, 6), "sections": (3, 1024)}


def load_scene(path: str | Path) -> Scene:
    """A Scene from a TOML scene file (with [[object]] tables) or a glTF file (.glb, .gltf)."""
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"scene must be a file path, got {type(path).__name__}")
    path = Path(path)
    if path.suffix.lower() in GLTF_SUFFIXES:
        return load_gltf_scene(path)
    data = read_toml(path, "scene file")
    where = f"scene file {str(path)!r}"
    if "object" not in data and "billboard" not in data:
        hint = " (it looks like a style file: give it with --style)" if set(data) <= FILE_KEYS else ""
        raise InputError(f"{where} has no [[object]] or [[billboard]] tables{hint}")
    return _SceneReader(path, where).scene(data)


def _absolute(value: object, folder: Path, names: tuple[str, ...]) -> object:
    """A file name as the reader resolves it (relative to the scene file), made absolute;
    built-in names and anything not a string stay as they are."""
    if not isinstance(value, str) or not value or value in names:
        return value
    return str((folder / value).resolve())


def _absolute_style(value: object, folder: Path) -> object:
    if isinstance(value, str):
        return _absolute(value, folder, tuple(PRESETS))
    if not isinstance(value, dict):
        return value
    table = dict(value)
    if isinstance(table.get("strokes"), list):  # as style_from_table's _stroke_entry tells files from names
        table["strokes"] = [
            str((folder / e).resolve()) if isinstance(e, str) and (e.lower().endswith(".png") or "/" in e) else e
            for e in table["strokes"]
        ]
    brush = table.get("brush")
    if isinstance(brush, dict) and isinstance(brush.get("shapes"), list):
        table["brush"] = {**brush, "shapes": _absolute_style({"strokes": brush["shapes"]}, folder)["strokes"]}
    return table


def scene_data(path: str | Path) -> dict:
    """A TOML scene file's table with every file it names made absolute (meshes, style files,
    stroke and brush images, billboard drawings and normal maps), so the table reads the
    same from anywhere (`SceneData`; `vkhatch view` saves such tables)."""
    path = Path(path)
    data = read_toml(path, "scene file")
    if "object" not in data and "billboard" not in data:
        hint = " (it looks like a style file: give it with --style)" if set(data) <= FILE_KEYS else ""
        raise InputError(f"scene file {str(path)!r} has no [[object]] or [[billboard]] tables{hint}")
    folder = path.parent
    for key, files in (("object", {"mesh": BUILT_IN_MESHES}), ("billboard", {"image": BUILT_IN_DRAWINGS,
                                                                              "shape": ("auto", "vase")})):  # fmt: skip
        tables = data.get(key)
        if not isinstance(tables, list):
            continue
        for table in tables:
            if not isinstance(table, dict):
                continue
            for name, built_in in files.items():
                if name in table:
                    table[name] = _absolute(table[name], folder, built_in)
            if "style" in table:
                table["style"] = _absolute_style(table["style"], folder)
    return data


def style_file_table(path: str | Path) -> dict:
    """A style file's keys with its stroke and brush images made absolute: an inline `style`
    table of a scene file anywhere draws what the file draws."""
    path = Path(path)
    table = _absolute_style(read_toml(path, "style file"), path.parent)
    load_style_file(path)  # a bad style file is refused here, naming the file
    return table


class SceneData:
    """Scenes from scene-file tables, read again and again (`vkhatch view`): each mesh and
    style file is loaded once, so an unchanged mesh stays the same MeshData (no new raster
    work). The tables' relative file names are read against `folder`."""

    def __init__(self, where: str, folder: Path = Path(".")) -> None:
        self.where = where
        self._reader = _SceneReader(folder / "scene.toml", where)

    def scene(self, data: dict) -> Scene:
        if "object" not in data and "billboard" not in data:
            raise InputError(f"{self.where} has no [[object]] or [[billboard]] tables")
        return self._reader.scene(data)


def is_scene_file(path: Path) -> bool:
    """Whether `path` names a scene file by its extension (.toml, .glb, .gltf)."""
    return path.suffix.lower() in (".toml", *GLTF_SUFFIXES)


def _unknown(table: dict, allowed: set[str], what: str) -> None:
    unknown = set(table) - allowed
    if unknown:
        raise InputError(f"unknown {what} keys: {', '.join(sorted(unknown))} (allowed: {', '.join(sorted(allowed))})")


def _table(value: object, what: str) -> dict:
    if not isinstance(value, dict):
        raise InputError(f"{what} must be a table, got {value!r}")
    return value


def _triple(key: str, value: object) -> tuple[float, float, float]:
    """Three numbers (any sign), checked like a style file's colours."""
    if isinstance(value, list) and len(value) == 3:
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return vector(key, value)  # type: ignore[return-value]
    raise InputError(f"{key} must be three numbers [x, y, z], got {value!r}")


def _number(key: str, value: object) -> float:
    return finite(key, _typed(key, value, "number"))


class _SceneReader:
    """Reads one TOML scene file; meshes and style files are loaded once each."""

    def __init__(self, path: Path, where: str) -> None:
        self.folder = path.parent
        self.where = where
        self.meshes: dict[object, MeshData] = {}
        self.style_files: dict[Path, HatchingStyle] = {}

    def scene(self, data: dict) -> Scene:
        try:
            _unknown(data, SCENE_KEYS, "scene")
            objects, boards = data.get("object", []), data.get("billboard", [])
            for key, given in (("object", objects), ("billboard", boards)):
                if key in data and (
                    not isinstance(given, list) or not given or not all(isinstance(t, dict) for t in given)
                ):
                    raise InputError(f"{key} must be one or more [[{key}]] tables")
            lights = data.get("light")
            if lights is not None and (not isinstance(lights, list) or not all(isinstance(t, dict) for t in lights)):
                raise InputError("light must be [[light]] tables")
            if lights is not None and len(lights) > MAX_LIGHTS:
                raise InputError(f"at most {MAX_LIGHTS} [[light]] tables, got {len(lights)}")
            paper = None if "paper" not in data else colour("paper", _typed("paper", data["paper"], "colour"))
        except InputError as exc:
            raise InputError(f"{self.where}: {exc}") from None
        scene_objects = tuple(self.object(table, index) for index, table in enumerate(objects, 1))
        first: dict[str, str] = {}
        scene_objects += tuple(self.billboard(table, index) for index, table in enumerate(boards, 1))
        labels = [f"[[object]] {i}" for i in range(1, len(objects) + 1)]
        labels += [f"[[billboard]] {i}" for i in range(1, len(boards) + 1)]
        for label, obj in zip(labels, scene_objects, strict=True):
            if obj.name in first:
                raise InputError(f"{self.where}, {label}: name {obj.name!r} is taken by {first[obj.name]}")
            first[obj.name] = label
        scene_lights = (Light(),) if lights is None else tuple(self.light(t, i) for i, t in enumerate(lights, 1))
        try:
            bounds = Scene(objects=scene_objects).bounds  # e.g. too many objects: refused here, naming the file
        except InputError as exc:
            raise InputError(f"{self.where}: {exc}") from None
        camera = self.camera(data["camera"], bounds) if "camera" in data else None
        return Scene(objects=scene_objects, lights=scene_lights, camera=camera, paper=paper)

    def object(self, table: dict, index: int) -> SceneObject:
        name = table.get("name")
        label = f"[[object]] {index}" + (f" ({name!r})" if isinstance(name, str) else "")
        try:
            _unknown(table, OBJECT_KEYS, "object")
            if name is not None and (not isinstance(name, str) or not name):
                raise InputError(f"name must be a non-empty string, got {name!r}")
            if "mesh" not in table:
                raise InputError("mesh is missing (a file, teapot, knot or { primitive = ... })")
            mesh = self.mesh(table["mesh"])
            transform = self.transform(table)
            style = self.style(table["style"]) if "style" in table else PRESETS["hatch"]
            material = self.material(table["material"]) if "material" in table else Material()
            return SceneObject(
                mesh=mesh, transform=transform, style=style, material=material, name=name or f"{mesh.name} {index}"
            )
        except InputError as exc:
            raise InputError(f"{self.where}, {label}: {exc}") from None

    def billboard(self, table: dict, index: int) -> SceneObject:
        name = table.get("name")
        label = f"[[billboard]] {index}" + (f" ({name!r})" if isinstance(name, str) else "")
        try:
            _unknown(table, BILLBOARD_KEYS, "billboard")
            if name is not None and (not isinstance(name, str) or not name):
                raise InputError(f"name must be a non-empty string, got {name!r}")
            if "image" not in table:
                raise InputError(f"image is missing ({', '.join(BUILT_IN_DRAWINGS)} or a PNG file)")
            image, paper, shape = self.drawing(table["image"])
            values: dict = {"image": image, "name": name or f"billboard {index}"}
            if "paper" in table:
                paper = colour("paper", _typed("paper", table["paper"], "colour"))
            values["paper"] = paper
            if "position" in table:
                values["position"] = _triple("position", table["position"])
            if "rotate" in table:
                values["rotation"] = _triple("rotate", table["rotate"])
            for key in ("height", "uv_density"):
                if key in table:
                    values[key] = _number(key, table[key])
            if "facing" in table:
                values["facing"] = _typed("facing", table["facing"], "text")
            values["shape"] = self.shape(table["shape"]) if "shape" in table else shape
            board = Billboard(**values)
            style = self.style(table["style"]) if "style" in table else None
            material = self.material(table["material"]) if "material" in table else None
            return SceneObject.from_billboard(board, style=style, material=material)
        except InputError as exc:
            raise InputError(f"{self.where}, {label}: {exc}") from None

    def drawing(self, value: object) -> tuple[object, object, object]:
        """(image, default paper, default shape) for a billboard's image key."""
        if not isinstance(value, str) or not value:
            raise InputError(f"image must be {', '.join(BUILT_IN_DRAWINGS)} or a PNG file name, got {value!r}")
        if value == "vase":
            return vase.vase_drawing(), vase.PAPER, "auto"
        return self.folder / value, None, "auto"

    def shape(self, value: object) -> object:
        if isinstance(value, str):
            if value == "auto":
                return value
            if value == "vase":
                return vase.PRIMITIVES
            return self.folder / value  # a normal map
        if isinstance(value, list) and all(isinstance(p, dict) for p in value):
            primitives = []
            for i, table in enumerate(value, 1):
                _unknown(table, PRIMITIVE_TABLE_KEYS, f"shape primitive {i}")
                entry = dict(table)
                for key in ("position", "rotation"):
                    if key in entry:
                        entry[key] = _triple(f"primitive {i} {key}", entry[key])
                if "size" in entry and not isinstance(entry["size"], list):
                    entry["size"] = _number(f"primitive {i} size", entry["size"])
                primitives.append(entry)
            return primitives
        raise InputError(f"shape must be auto, vase, a normal-map PNG or a list of primitive tables, got {value!r}")

    def mesh(self, value: object) -> MeshData:
        if isinstance(value, dict):
            return self.primitive(value)
        if not isinstance(value, str) or not value:
            raise InputError(
                f"mesh must be a file path, {', '.join(BUILT_IN_MESHES)} or a primitive table, got {value!r}"
            )
        if value in BUILT_IN_MESHES:
            key: object = value
        else:
            path = self.folder / value
            path_exists(path, "mesh file")  # a name the system refuses (NUL, too long): one line here
            key = path.resolve()
        if key not in self.meshes:
            try:
                if value == "teapot":
                    self.meshes[key] = load_mesh(None)
                elif value == "knot":
                    self.meshes[key] = prepare_mesh(torus_knot(), name="knot")
                else:
                    self.meshes[key] = load_mesh(path)
            except InputError as exc:
                raise InputError(f"mesh: {exc}") from None
        return self.meshes[key]

    def primitive(self, table: dict) -> MeshData:
        kind = table.get("primitive")
        if not isinstance(kind, str) or kind not in PRIMITIVES:
            raise InputError(f"mesh primitive must be one of {', '.join(PRIMITIVES)}, got {kind!r}")
        keys, build = PRIMITIVES[kind]
        _unknown(table, {"primitive", *keys}, f"mesh primitive {kind}")
        arguments = {}
        for key, (kind_of_value, default) in keys.items():
            what = f"mesh {key}"
            value = table.get(key, default)
            if key not in table:
                arguments[key] = value
                continue
            if kind_of_value == "triple":
                value = _triple(what, value)
            else:
                value = _typed(what, value, kind_of_value)
            numbers = value if isinstance(value, tuple) else (value,)
            low, high = PRIMITIVE_LIMITS.get(key, (0.0, math.inf))
            if kind_of_value == "integer":
                if not low <= value <= high:
                    raise InputError(f"{what} must be from {low} to {high}, got {value!r}")
            elif not all(math.isfinite(v) and v > 0 for v in numbers):
                raise InputError(f"{what} must be positive, got {table[key]!r}")
            elif not all(1.0 / WORLD_LIMIT <= v <= WORLD_LIMIT for v in numbers):  # before trimesh's arithmetic
                raise InputError(
                    f"{what} {table[key]!r} is outside the {1.0 / WORLD_LIMIT:g} to {WORLD_LIMIT:g} world units "
                    "the GPU draws in float32"
                )
            arguments[key] = value
        cache_key = (kind, tuple(sorted(arguments.items())))
        if cache_key not in self.meshes:
            self.meshes[cache_key] = prepare_mesh(build(**arguments), name=kind)
        return self.meshes[cache_key]

    def transform(self, table: dict) -> np.ndarray:
        if "matrix" in table:
            placed = sorted({"translate", "rotate", "scale"} & set(table))
            if placed:
                raise InputError(f"matrix replaces translate, rotate and scale: give one or the other (also {placed})")
            rows = table["matrix"]
            if not (
                isinstance(rows, list) and len(rows) == 4 and all(isinstance(r, list) and len(r) == 4 for r in rows)
            ):
                raise InputError(f"matrix must be 4 rows of 4 numbers, got {rows!r}")
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for r in rows for v in r):
                raise InputError(f"matrix must be 4 rows of 4 numbers, got {rows!r}")
            return as_transform(rows, "matrix")
        matrix = np.eye(4)
        if "scale" in table:
            value = table["scale"]
            scale = (_number("scale", value),) * 3 if not isinstance(value, list) else _triple("scale", value)
            if not all(s > 0 for s in scale):
                raise InputError(f"scale must be positive, got {value!r}")
            matrix = np.diag([*scale, 1.0])
        if "rotate" in table:
            x, y, z = np.radians(_triple("rotate", table["rotate"]))
            matrix = trimesh.transformations.euler_matrix(x, y, z, "sxyz") @ matrix
        if "translate" in table:
            matrix = trimesh.transformations.translation_matrix(_triple("translate", table["translate"])) @ matrix
        return as_transform(matrix, "transform")

    def style(self, value: object) -> HatchingStyle:
        if isinstance(value, dict):
            data = dict(value)
            if "preset" in data and "base" in data:
                raise InputError("style: give preset or base, not both")
            try:
                return style_from_table(data, self.folder, "preset" if "base" not in data else "base")
            except InputError as exc:
                raise InputError(f"style: {exc}") from None
        if not isinstance(value, str):
            raise InputError(f"style must be a preset name, a style file or a table of style keys, got {value!r}")
        if value in PRESETS:
            return PRESETS[value]
        path = self.folder / value
        if not path_exists(path, "style file") and path.suffix.lower() != ".toml":
            raise InputError(f"unknown style {value!r}: presets are {', '.join(PRESETS)}, or give a .toml style file")
        if path.resolve() not in self.style_files:
            try:
                self.style_files[path.resolve()] = load_style_file(path)
            except InputError as exc:
                raise InputError(f"style: {exc}") from None
        return self.style_files[path.resolve()]

    def material(self, value: object) -> Material:
        table = _table(value, "material")
        _unknown(table, MATERIAL_KEYS, "material")
        kinds = {"color": "colour", "specular": "number", "shininess": "number"}
        values = {key: _typed(f"material {key}", table[key], kinds[key]) for key in MATERIAL_KEYS & set(table)}
        return Material(**values)

    def light(self, table: dict, index: int) -> Light:
        try:
            _unknown(table, LIGHT_KEYS, "light")
            if ("direction" in table) == ("position" in table):
                raise InputError("give direction (a directional light) or position (a point light), one of them")
            if "range" in table and "position" not in table:
                raise InputError("range needs a position (point lights fade; directional ones do not)")
            values: dict = {}
            for key in ("direction", "position"):
                if key in table:
                    values[key] = _triple(key, table[key])
            for key in ("intensity", "range"):
                if key in table:
                    values[key] = _typed(key, table[key], "number")
            if "shadows" in table:
                values["shadows"] = flag("shadows", table["shadows"])
            return Light(**values)
        except InputError as exc:
            raise InputError(f"{self.where}, [[light]] {index}: {exc}") from None

    def camera(self, value: object, bounds: np.ndarray) -> Camera:
        try:
            table = _table(value, "camera")
            _unknown(table, CAMERA_KEYS, "camera")
            if "eye" not in table:
                raise InputError("eye is missing")
            center = bounds.mean(axis=0)
            radius = float(np.linalg.norm(bounds[1] - bounds[0]) / 2)
            eye = _triple("eye", table["eye"])
            target = _triple("target", table["target"]) if "target" in table else tuple(center)
            fov = _typed("fov", table["fov"], "number") if "fov" in table else Camera.fov_y_deg
            up = _triple("up", table["up"]) if "up" in table else Camera.up
            near = _typed("near", table["near"], "number") if "near" in table else None
            far = _typed("far", table["far"], "number") if "far" in table else None
            return camera_toward(eye, target, center, radius, fov=fov, up=up, near=near, far=far)
        except InputError as exc:
            raise InputError(f"{self.where}, [camera]: {exc}") from None


def load_gltf_scene(path: Path) -> Scene:
    """One object per node holding a triangle mesh, at the node's world transform, with the
    file's material colours and base-colour textures, in the default style; the file's camera
    when it has one (else None: frame everything). Nodes sharing a mesh share its MeshData."""
    where = f"glTF scene {str(path)!r}"
    fmt = check_mesh_path(path)
    try:
        with _quiet_trimesh(), warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            loaded = trimesh.load(path, force="scene", process=False)  # keeps the file's normals
    except MemoryError:
        raise InputError(f"cannot read {where}: not enough memory to load it") from None
    except Exception as exc:  # trimesh raises many kinds; all mean the same to the user
        raise InputError(f"cannot read {where}: not a valid {fmt.upper()} file ({_reason(exc)})") from None
    meshes: dict[str, MeshData] = {}
    objects = []
    for node in loaded.graph.nodes_geometry:
        try:  # the node graph is resolved lazily: a node naming a mesh or child that is not there fails here
            with np.errstate(all="ignore"):  # a transform that overflows is refused below, by its entries
                transform, geometry_name = loaded.graph.get(node)
        except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds; all mean a broken file
            raise InputError(f"cannot read {where}: node {str(node)!r}: {_reason(exc)}") from None
        geometry = loaded.geometry.get(geometry_name)
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue  # points and lines: nothing to hatch
        try:
            if geometry_name not in meshes:
                meshes[geometry_name] = prepare_mesh(geometry, name=geometry_name)
            objects.append(
                SceneObject(mesh=meshes[geometry_name], transform=transform, style=PRESETS["hatch"], name=str(node))
            )
        except InputError as exc:
            raise InputError(f"{where}, node {str(node)!r}: {exc}") from None
    if not objects:
        raise InputError(f"{where} has no triangle meshes")
    scene = Scene(objects=tuple(objects))
    camera = _gltf_camera(loaded, scene.bounds, where) if loaded.has_camera else None
    return Scene(objects=scene.objects, camera=camera)


def _gltf_camera(loaded: trimesh.Scene, bounds: np.ndarray, where: str) -> Camera:
    """The file's camera: at its node's origin, looking down the node's -z with +y up
    (glTF's convention), with the file's vertical field of view; near and far around the scene."""
    try:
        with np.errstate(all="ignore"):  # refused below when not finite
            pose = np.asarray(loaded.camera_transform, dtype=np.float64)
    except Exception as exc:  # noqa: BLE001 - a camera node trimesh cannot place
        raise InputError(f"cannot read {where}: camera: {_reason(exc)}") from None
    eye, forward, up = pose[:3, 3], -pose[:3, 2], pose[:3, 1]
    center = bounds.mean(axis=0)
    radius = float(np.linalg.norm(bounds[1] - bounds[0]) / 2)
    if not np.isfinite(pose).all():
        raise InputError(f"{where}: the camera's node transform is not usable")
    try:
        eye = np.asarray(world_vector("camera position", eye))  # before any arithmetic with it
    except InputError as exc:
        raise InputError(f"{where}, camera: {exc}") from None
    forward = forward / np.abs(forward).max() if np.abs(forward).max() > 0 else forward  # no overflow below
    length = float(np.linalg.norm(forward))
    if length == 0:
        raise InputError(f"{where}: the camera's node transform is not usable")
    forward = forward / length
    distance = max(float(np.dot(center - eye, forward)), radius)  # radius > 0: objects have a size
    fov = float(loaded.camera.fov[1])
    try:
        return camera_toward(tuple(eye), tuple(eye + distance * forward), center, radius, fov=fov, up=tuple(up))
    except InputError as exc:
        raise InputError(f"{where}, camera: {exc}") from None
