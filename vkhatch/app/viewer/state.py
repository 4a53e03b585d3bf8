"""What a viewer page asks for (a `ViewState`, checked strictly from its JSON) and how it
becomes a scene-file table (`ViewSource.table`): the same table the viewer renders and the
saved scene file holds, so `vkhatch render saved.toml` draws the viewer's picture.

A state names no file: the styles it can pick are the presets and the style files named on
the command line, by their number.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vkhatch.errors import InputError
from vkhatch.io.scene_file import SceneData, is_scene_file, scene_data, style_file_table
from vkhatch.io.style_file import FILE_FIELDS, style_named
from vkhatch.io.toml_writer import dumps
from vkhatch.model.light import Light
from vkhatch.model.presets import PRESETS
from vkhatch.model.quality import QUALITIES
from vkhatch.model.scene import Scene
from vkhatch.model.style import HatchingStyle
from vkhatch.plan.scene import fit_scene_camera

MAX_SIDE = 1920  # pixels per side a page may ask for
MIN_SIDE = 16
OWN = "own"  # the style base that keeps each object's own style
# The style keys a page changes (style-file names), with their kind and range.
STYLE_KEYS: dict[str, tuple[str, float, float]] = {
    "scale": ("number", 0.05, 64.0),  # density: stroke-texture repeats per UV unit
    "stroke_width": ("number", 1.0, 8.0),
    "outline": ("boolean", 0, 0),
    "outline_width": ("number", 0.25, 64.0),
    "light_strokes": ("boolean", 0, 0),  # highlights drawn as light strokes
    "ink": ("colour", 0.0, 1.0),
    "ambient": ("number", 0.0, 1.0),
}
STATE_KEYS = {"camera", "light", "style", "specular", "quality", "size"}


def _table(value: object, what: str, keys: set[str], required: set[str]) -> dict:
    if not isinstance(value, dict):
        raise InputError(f"{what} must be an object, got {type(value).__name__}")
    unknown = set(value) - keys
    if unknown:
        raise InputError(f"{what}: unknown keys: {', '.join(sorted(map(str, unknown)))}")
    missing = required - set(value)
    if missing:
        raise InputError(f"{what}: missing {', '.join(sorted(missing))}")
    return value


def _number(what: str, value: object, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{what} must be a finite number, got {value!r}")
    if not low <= value <= high:
        raise InputError(f"{what} must be in [{low:g}, {high:g}], got {value!r}")
    return float(value)


def _vector(what: str, value: object, low: float = -1e6, high: float = 1e6) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise InputError(f"{what} must be three numbers, got {value!r}")
    return tuple(_number(what, v, low, high) for v in value)  # type: ignore[return-value]


@dataclass(frozen=True)
class ViewState:
    """One page's setup: camera, the first light, the style (a base and changed keys), the
    specular strength (None: each object's own), the quality (None: each style's own), size."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov: float
    light: tuple[float, float, float]
    intensity: float
    base: str
    keys: tuple[tuple[str, object], ...]
    specular: float | None
    quality: str | None
    size: tuple[int, int]


def parse_state(value: object, style_count: int) -> ViewState:
    """A page's state from its JSON; anything unexpected is one InputError naming it."""
    state = _table(value, "state", STATE_KEYS, STATE_KEYS)
    camera = _table(state["camera"], "camera", {"eye", "target", "fov"}, {"eye", "target", "fov"})
    eye, target = _vector("camera eye", camera["eye"]), _vector("camera target", camera["target"])
    if np.linalg.norm(np.subtract(eye, target)) < 1e-9:
        raise InputError("camera eye and target must differ")
    light = _table(state["light"], "light", {"direction", "intensity"}, {"direction", "intensity"})
    direction = _vector("light direction", light["direction"], -1.0e3, 1.0e3)
    if np.linalg.norm(direction) < 1e-6:
        raise InputError("light direction must not be zero")
    style = _table(state["style"], "style", {"base", "keys"}, {"base", "keys"})
    bases = [OWN, *PRESETS, *(f"file:{i}" for i in range(style_count))]
    if style["base"] not in bases:
        raise InputError(f"style base must be one of {', '.join(bases)}, got {style['base']!r}")
    keys = _table(style["keys"], "style keys", set(STYLE_KEYS), set())
    checked: dict[str, object] = {}
    for key, given in keys.items():
        kind, low, high = STYLE_KEYS[key]
        if kind == "boolean":
            if not isinstance(given, bool):
                raise InputError(f"style key {key} must be true or false, got {given!r}")
            checked[key] = given
        elif kind == "colour":
            checked[key] = list(_vector(f"style key {key}", given, low, high))
        else:
            checked[key] = _number(f"style key {key}", given, low, high)
    specular = state["specular"]
    if specular is not None:
        specular = _number("specular", specular, 0.0, 8.0)
    quality = state["quality"]
    if quality is not None and quality not in QUALITIES:
        raise InputError(f"quality must be null or one of {', '.join(QUALITIES)}, got {quality!r}")
    size = state["size"]
    if not (isinstance(size, list) and len(size) == 2 and all(type(v) is int for v in size)):
        raise InputError(f"size must be two whole numbers [width, height], got {size!r}")
    if not all(MIN_SIDE <= v <= MAX_SIDE for v in size):
        raise InputError(f"size must be from {MIN_SIDE} to {MAX_SIDE} pixels per side, got {size[0]}x{size[1]}")
    return ViewState(
        eye=eye,
        target=target,
        fov=_number("camera fov", camera["fov"], 5.0, 120.0),
        light=direction,
        intensity=_number("light intensity", light["intensity"], 0.0, 4.0),
        base=style["base"],
        keys=tuple(sorted(checked.items())),
        specular=specular,
        quality=quality,
        size=(size[0], size[1]),
    )


def _style_table(value: object) -> dict:
    """An object's style value (a preset name, a style-file path or a table) as a table."""
    if isinstance(value, dict):
        return dict(value)
    if isinstance(value, str) and value in PRESETS:
        return {"preset": value}
    return style_file_table(value)  # the scene data's paths are absolute


class ViewSource:
    """What `vkhatch view` was given: a mesh or a scene file (as a scene-file table with
    absolute paths) and the style files named on the command line."""

    def __init__(self, path: str | None, styles: list[str]) -> None:
        self.name = path or "teapot"
        if path is not None and is_scene_file(Path(path)) and Path(path).suffix.lower() == ".toml":
            self.base = scene_data(path)
        else:  # a mesh (a glTF file too: merged into one mesh, as a scene file's mesh is)
            mesh = "teapot" if path is None else str(Path(path).resolve())
            self.base = {"object": [{"name": Path(self.name).stem, "mesh": mesh}]}
        self.style_names: list[str] = []  # the page's names of the styles given with --style
        self.style_tables: list[dict] = []  # the style files' tables; presets named with --style are base names
        self.first_style = OWN
        for text in styles:
            style_named(text)  # a bad one is refused at start, one line naming it
            if text in PRESETS:
                self.first_style = text if self.first_style == OWN else self.first_style
                continue
            self.style_names.append(Path(text).name)
            self.style_tables.append(style_file_table(text))
            if self.first_style == OWN:
                self.first_style = f"file:{len(self.style_tables) - 1}"
        self.reader = SceneData(f"scene {self.name!r}")
        self.base_scene = self.reader.scene(self.base)  # a bad mesh or scene file is refused at start

    # -- the page's first state -------------------------------------------------------

    def initial_state(self, size: tuple[int, int]) -> dict:
        """The state a new page starts from: the scene's camera (or the framing one), its
        first light, the first --style (or each object's own)."""
        scene = self.base_scene
        camera = scene.camera or fit_scene_camera(scene, size[0] / size[1])
        light = scene.lights[0] if scene.lights and not scene.lights[0].is_point else Light()
        return {
            "camera": {"eye": list(camera.eye), "target": list(camera.target), "fov": camera.fov_y_deg},
            "light": {"direction": list(light.direction), "intensity": light.intensity},
            "style": {"base": self.first_style, "keys": {}},
            "specular": None,
            "quality": None,
            "size": list(size),
        }

    # -- a state as a scene-file table ------------------------------------------------

    def _style_for(self, own: object, state: ViewState) -> object:
        keys = dict(state.keys)
        if state.base == OWN and not keys and state.quality is None:
            return own
        if state.base == OWN:
            table = _style_table(own)
        elif state.base.startswith("file:"):
            table = copy.deepcopy(self.style_tables[int(state.base[5:])])
        else:
            table = {"preset": state.base}
        table.update(keys)
        if state.quality is not None:
            table["quality"] = state.quality
        return table

    def table(self, state: ViewState) -> dict:
        """The scene-file table of `state`: the source's, with the state's camera, first light,
        styles and specular strength."""
        data = copy.deepcopy(self.base)
        camera = dict(data.get("camera", {}))
        camera.update(eye=list(state.eye), target=list(state.target), fov=state.fov)
        camera.pop("near", None), camera.pop("far", None)  # planes around the scene, wherever the eye is
        data["camera"] = camera
        lights = list(data.get("light", [])) or [{}]
        lights[0] = {"direction": list(state.light), "intensity": state.intensity}
        data["light"] = lights
        for table in data.get("object", []):
            table["style"] = self._style_for(table.get("style", "hatch"), state)
            if state.specular is not None:
                table["material"] = {**table.get("material", {}), "specular": state.specular}
        for table in data.get("billboard", []):
            if "style" in table or state.base != OWN:  # a billboard's default style is no preset: kept
                table["style"] = self._style_for(table.get("style"), state)
            if state.specular is not None:
                table["material"] = {**table.get("material", {}), "specular": state.specular}
        # Key order as a scene file reads best: the paper, the camera, lights, objects.
        order = ["paper", "camera", "light", "object", "billboard"]
        return {key: data[key] for key in order if key in data}

    def scene(self, table: dict) -> Scene:
        return self.reader.scene(table)

    def scene_text(self, state: ViewState) -> str:
        """The saved scene file: `vkhatch render FILE --size WxH` draws what the page shows."""
        width, height = state.size
        header = (
            f"# Saved by vkhatch view from {self.name}.\n"
            f"# vkhatch render THIS_FILE --size {width}x{height} -o picture.png  draws the viewer's picture.\n\n"
        )
        return header + dumps(self.table(state))


def style_values(style: HatchingStyle) -> dict:
    """The page's style keys as `style` has them (what the controls show)."""
    values = {}
    for key in STYLE_KEYS:
        value = getattr(style, FILE_FIELDS[key][0])
        values[key] = list(value) if isinstance(value, tuple) else value
    return values


def with_size(state: ViewState, size: tuple[int, int]) -> ViewState:
    return dataclasses.replace(state, size=size)
