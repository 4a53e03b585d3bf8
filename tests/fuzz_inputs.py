"""Malformed scene files, glTF files, batch folders and turntable options for tests/test_fuzz.py,
generated systematically from one valid input of each kind: every key of a valid scene file
missing, of the wrong type, NaN, infinite, huge, tiny or beyond float32; the file empty,
truncated, not UTF-8; every field of a valid glTF file's JSON broken the same way, its binary
header's magic, version and lengths wrong; batch inputs that name nothing or only broken
files, outputs that cannot be made; turntable frame counts, rates, angles and sizes that
cannot be drawn.

Each generator returns `(id, files, args)` triples: `files` maps a name in the case's folder
to its bytes ("name/" makes a folder), `args` follow the subcommand.
"""

from __future__ import annotations

import base64
import json
import math
import struct

import numpy as np

NAN, INF = math.nan, math.inf
FLOAT32_MAX = float(np.finfo(np.float32).max)
BIG_INT = 2**63 - 1


def toml_value(value: object) -> str:
    """A value as TOML (inline tables and arrays; NaN and infinities as TOML writes them)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string (JSON's escapes are TOML's)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def toml_text(data: dict) -> str:
    """A scene as TOML: one `key = value` line per top-level key (arrays of inline tables are
    what [[object]] tables read as)."""
    return "".join(f"{json.dumps(key)} = {toml_value(value)}\n" for key, value in data.items())


# -- scene files -------------------------------------------------------------------------------------------------

# Wrong values by the kind of value a key takes. Each list mixes wrong types, non-finite and
# extreme numbers and wrong shapes; some are valid for some keys (0 for a translation).
VECTOR_VALUES = [
    "x", True, 2.0, [], [1.0, 2.0], [1.0, 2.0, 3.0, 4.0], ["1", 2.0, 3.0], [[1.0], 2.0, 3.0], [True, 0.0, 1.0],
    {"x": 1.0}, [NAN, 0.0, 1.0], [INF, 0.0, 1.0], [-INF, 0.0, 1.0], [1e300, 0.0, 1.0], [3.5e38, 0.0, 1.0],
    [1e38, 1e38, 1e38], [1e-300, 1e-300, 1e-300], [1e-40, 0.0, 1.0], [BIG_INT, 0, 1], [0.0, 0.0, 0.0],
]  # fmt: skip
NUMBER_VALUES = [
    "x", True, [], {}, [1.0], NAN, INF, -INF, 1e300, -1e300, 1e-300, 1e-45, 0.0, -0.0, -1.0, 3.5e38, 1e38,
    BIG_INT, -(2**63),
]  # fmt: skip
INTEGER_VALUES = ["3", True, 1.5, NAN, INF, -1, 0, BIG_INT, -(2**63), 100000]
TEXT_VALUES = [3, True, "", [], {}, "nope", "nope.toml", "/", "..", "a" * 300, "\u0000", "sub/", "scene.toml"]
TABLE_VALUES = [3, "x", [], [{}], {"unknown": 1}, True]
MATRIX_VALUES = [
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    [[1.0, 0.0, 0.0, 0.0]] * 4,
    [[NAN, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
    [[1e300, 0.0, 0.0, 0.0], [0.0, 1e300, 0.0, 0.0], [0.0, 0.0, 1e300, 0.0], [0.0, 0.0, 0.0, 1.0]],
    [[1e-300, 0.0, 0.0, 0.0], [0.0, 1e-300, 0.0, 0.0], [0.0, 0.0, 1e-300, 0.0], [0.0, 0.0, 0.0, 1.0]],
    [[1e37, 0.0, 0.0, 0.0], [0.0, 1e37, 0.0, 0.0], [0.0, 0.0, 1e37, 0.0], [0.0, 0.0, 0.0, 1.0]],
    [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 1.0]],
    [[1.0, 0.0, 0.0, 3.5e38], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
    [["1", 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    "identity",
]
SCALE_VALUES = [*NUMBER_VALUES, [1.0, 1.0], [1.0, -1.0, 1.0], [1e30, 1e30, 1e-30], [1e37, 1e37, 1e37], 1e37,
                1e-40, 1e-30, 1e30]  # fmt: skip

VALUES_BY_KIND = {
    "vector": VECTOR_VALUES,
    "number": NUMBER_VALUES,
    "integer": INTEGER_VALUES,
    "text": TEXT_VALUES,
    "table": TABLE_VALUES,
    "matrix": MATRIX_VALUES,
    "scale": SCALE_VALUES,
}

# One valid scene, small and quick to draw: its tables are mutated one key at a time. Each
# entry: (the key's path, its kind). The scene's lights, camera and objects are all given, so
# that every key is reached.
BASE_SCENE: dict = {
    "paper": [1.0, 0.98, 0.94],
    "camera": {"eye": [4.0, 3.0, 6.0], "target": [0.0, 0.3, 0.0], "fov": 40.0, "up": [0.0, 1.0, 0.0], "near": 0.5,
               "far": 40.0},
    "light": [
        {"direction": [-0.5, 0.7, 0.4], "intensity": 0.9},
        {"position": [3.0, 3.0, 3.0], "intensity": 0.5, "range": 10.0},
    ],
    "object": [
        {"name": "part", "mesh": "part.obj", "translate": [0.5, 0.0, 0.0], "rotate": [0.0, 30.0, 0.0], "scale": 1.0,
         "style": "ink", "material": {"color": [0.9, 0.8, 0.7], "specular": 0.5, "shininess": 40.0}},
        {"name": "slab", "mesh": {"primitive": "box", "extents": [3.0, 0.2, 2.0]}, "style": {"preset": "pencil",
         "ink": [0.3, 0.2, 0.1]}},
    ],
}  # fmt: skip
SCENE_KEYS = [
    (("paper",), "vector"),
    (("camera",), "table"),
    *((("camera", key), kind) for key, kind in [("eye", "vector"), ("target", "vector"), ("fov", "number"),
                                                ("up", "vector"), ("near", "number"), ("far", "number")]),
    (("light", 0, "direction"), "vector"),
    (("light", 0, "intensity"), "number"),
    (("light", 1, "position"), "vector"),
    (("light", 1, "range"), "number"),
    (("object", 0, "name"), "text"),
    (("object", 0, "mesh"), "text"),
    (("object", 0, "translate"), "vector"),
    (("object", 0, "rotate"), "vector"),
    (("object", 0, "scale"), "scale"),
    (("object", 0, "matrix"), "matrix"),
    (("object", 0, "style"), "text"),
    (("object", 0, "material"), "table"),
    (("object", 0, "material", "color"), "vector"),
    (("object", 0, "material", "specular"), "number"),
    (("object", 0, "material", "shininess"), "number"),
    (("object", 1, "mesh"), "table"),
    (("object", 1, "mesh", "primitive"), "text"),
    (("object", 1, "mesh", "extents"), "vector"),
    (("object", 1, "style"), "table"),
    (("object", 1, "style", "ink"), "vector"),
    (("object", 1, "style", "seed"), "integer"),
    (("object", 1, "style", "scale"), "number"),
]  # fmt: skip
# The primitives' own keys, each in a scene of that primitive alone.
PRIMITIVE_KEYS = [
    ("sphere", "radius", "number"), ("sphere", "subdivisions", "integer"), ("cylinder", "height", "number"),
    ("cylinder", "sections", "integer"), ("torus", "minor_radius", "number"), ("plane", "size", "vector"),
]  # fmt: skip
# A billboard of a small PNG drawing, alone in its scene (drawn quickly).
BASE_BILLBOARD: dict = {"name": "card", "image": "card.png", "paper": [1.0, 1.0, 1.0], "position": [0.0, 0.5, 0.0],
                        "height": 1.0, "facing": "vertical", "shape": "auto", "uv_density": 2.0, "style": "hatch"}  # fmt: skip
BILLBOARD_KEYS = [("image", "text"), ("paper", "vector"), ("position", "vector"), ("height", "number"),
                  ("facing", "text"), ("rotate", "vector"), ("shape", "text"), ("uv_density", "number"),
                  ("style", "text"), ("material", "table")]  # fmt: skip

DELETE = object()


def _set(data: dict, path: tuple, value: object) -> dict:
    """A deep copy of `data` with the value at `path` replaced (or removed: DELETE)."""
    data = json.loads(json.dumps(data))
    target = data
    for key in path[:-1]:
        target = target[key]
    if path[-1] == "matrix":  # a matrix replaces the object's translate, rotate and scale
        for key in ("translate", "rotate", "scale"):
            target.pop(key, None)
    if value is DELETE:
        target.pop(path[-1], None)
    else:
        target[path[-1]] = value
    return data


def _label(value: object) -> str:
    text = toml_value(value)
    return text if len(text) <= 24 else f"{text[:20]}..{len(text)}"


def _unique(label: str, cases: list) -> str:
    """`label`, numbered where a shortened value made it repeat an earlier case's."""
    taken = {case[0] for case in cases}
    number, unique = 2, label
    while unique in taken:
        unique, number = f"{label}~{number}", number + 1
    return unique


def png(array: np.ndarray) -> bytes:
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", array, extension=".png")


def card_png() -> bytes:
    """A 24x16 drawing: a dark ring on white."""
    y, x = np.mgrid[0:16, 0:24]
    ring = np.abs(np.hypot(x - 11.5, y - 7.5) - 5) < 1.5
    return png(np.where(ring, 20, 255).astype(np.uint8))


def scene_support_files() -> dict[str, bytes]:
    """The files the base scenes name."""
    return {
        "part.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        "card.png": card_png(),
        "sub/": b"",
    }


def scene_cases() -> list[tuple[str, dict[str, bytes], tuple[str, ...]]]:
    """Scene files with one key missing or wrong, whole files broken, and drawings that cannot
    be drawn; each rendered as `render scene.toml`."""
    support = scene_support_files()
    cases = []

    def add(label: str, text: str | bytes, extra: dict[str, bytes] | None = None) -> None:
        data = text.encode() if isinstance(text, str) else text
        cases.append((_unique(f"scene-{label}", cases), {**support, **(extra or {}), "scene.toml": data},
                      ("scene.toml",)))  # fmt: skip

    for path, kind in SCENE_KEYS:
        name = ".".join(str(p) for p in path)
        add(f"{name}-missing", toml_text(_set(BASE_SCENE, path, DELETE)))
        for value in VALUES_BY_KIND[kind]:
            add(f"{name}={_label(value)}", toml_text(_set(BASE_SCENE, path, value)))
    for primitive, key, kind in PRIMITIVE_KEYS:
        for value in VALUES_BY_KIND[kind]:
            scene = {"object": [{"mesh": {"primitive": primitive, key: value}}]}
            add(f"{primitive}.{key}={_label(value)}", toml_text(scene))
    for key, kind in BILLBOARD_KEYS:
        base = {"billboard": [BASE_BILLBOARD]}
        values = VALUES_BY_KIND[kind] if key != "shape" else [*TEXT_VALUES, [{"kind": "sphere", "size": NAN}],
                                                                 [{"kind": "cone"}], [{"size": 1e300}]]  # fmt: skip
        for value in values:
            add(f"billboard.{key}={_label(value)}", toml_text(_set(base, ("billboard", 0, key), value)))

    # Whole tables wrong, too many of them, none.
    base_text = toml_text(BASE_SCENE)
    for key, value in [("object", []), ("object", "part.obj"), ("object", [3]), ("light", []), ("light", [{}]),
                       ("light", {"direction": [0, 1, 0]}), ("billboard", []), ("camera", [])]:  # fmt: skip
        add(f"{key}-table={_label(value)}", toml_text(_set(BASE_SCENE, (key,), value)))
    nine = [{"direction": [0.0, 1.0, float(i)]} for i in range(9)]
    add("nine-lights", toml_text(_set(BASE_SCENE, ("light",), nine)))
    box = {"mesh": {"primitive": "box"}}
    add("4097-objects", toml_text({"object": [box] * 4097}))
    add("33-styles", toml_text({"object": [{**box, "translate": [float(i), 0.0, 0.0],
                                            "style": {"preset": "hatch", "seed": i}} for i in range(33)]}))  # fmt: skip
    add("two-named-alike", toml_text({"object": [{**box, "name": "a"}, {**box, "name": "a"}]}))
    add("only-unknown", "colour = 1\n")
    add("style-file-as-scene", 'base = "ink"\nink = [0.1, 0.1, 0.1]\n')
    add("empty-object-table", "[[object]]\n")
    add("mesh-is-the-scene", toml_text({"object": [{"mesh": "scene.toml"}]}))
    add("mesh-is-a-folder", toml_text({"object": [{"mesh": "sub"}]}))
    add("mesh-is-a-png", toml_text({"object": [{"mesh": "card.png"}]}))
    add("style-is-the-scene", toml_text({"object": [{**box, "style": "scene.toml"}]}))
    add("style-is-a-folder", toml_text({"object": [{**box, "style": "sub/"}]}))
    add("stroke-missing", toml_text({"object": [{**box, "style": {"preset": "ink", "strokes": ["gone.png"]}}]}))
    add("stroke-is-the-card", toml_text({"object": [{**box, "style": {"preset": "ink", "strokes": ["card.png"]}}]}))
    add(
        "brush-shape-missing",
        toml_text({"object": [{**box, "style": {"preset": "oil", "brush": {"shapes": ["x.png"]}}}]}),
    )

    # Drawings that cannot be drawn, or barely.
    drawings = {
        "1x1": png(np.zeros((1, 1), np.uint8)),
        "1x300": png(np.zeros((1, 300), np.uint8)),
        "blank": png(np.full((16, 16), 255, np.uint8)),
        "transparent": png(np.zeros((16, 16, 4), np.uint8)),
        "16-bit": png(np.full((8, 8), 1000, np.uint16)),
        "not-png": b"GIF89a not really",
        "empty": b"",
        "huge": png(np.zeros((1, 5000), np.uint8)),
    }
    for label, data in drawings.items():
        board = {**BASE_BILLBOARD, "image": "drawing.png"}
        add(f"drawing-{label}", toml_text({"billboard": [board]}), {"drawing.png": data})
        add(f"normal-map-{label}", toml_text({"billboard": [{**BASE_BILLBOARD, "shape": "drawing.png"}]}),
            {"drawing.png": data})  # fmt: skip

    # The file itself.
    rng = np.random.default_rng(24)
    add("empty", b"")
    add("random-bytes", rng.bytes(500))
    add("latin-1", base_text.replace('"ink"', '"\xefnk"').encode("latin-1"))
    add("utf-8-bom", b"\xef\xbb\xbf" + base_text.encode())
    add("nul-byte", base_text.encode() + b"\0")
    add("nested-deep", "paper = " + "[" * 3000 + "]" * 3000 + "\n")
    add("duplicate-key", base_text + "paper = [1.0, 1.0, 1.0]\n")
    for fraction in (0.1, 0.3, 0.5, 0.7, 0.9, 0.99):
        add(f"truncated-{fraction}", base_text[: int(len(base_text) * fraction)])
    cases.append(("scene-folder", {"scene.toml/": b""}, ("scene.toml",)))
    cases.append(("scene-missing", {}, ("scene.toml",)))
    cases.append(("scene-dangling-link", {"scene.toml@": b"nowhere.toml"}, ("scene.toml",)))
    return cases


# -- glTF files ----------------------------------------------------------------------------------------------------


def gltf_document() -> tuple[dict, bytes]:
    """A valid glTF: a box (indexed, with normals) on a parent node, a child node sharing
    its mesh, a camera; (JSON, binary buffer)."""
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], "<f4")
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]], "<u2")  # fmt: skip
    normals = (corners / np.linalg.norm(corners, axis=1, keepdims=True)).astype("<f4")
    blob = faces.tobytes() + corners.tobytes() + normals.tobytes()
    offsets = (0, faces.nbytes, faces.nbytes + corners.nbytes)
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 2]}],
        "nodes": [
            {"name": "parent", "mesh": 0, "translation": [-1.0, 0.0, 0.0], "children": [1]},
            {"name": "child", "mesh": 0, "translation": [0.0, 1.5, 0.0], "scale": [0.5, 0.5, 0.5]},
            {"name": "eye", "camera": 0, "translation": [0.0, 1.0, 9.0]},
        ],
        "meshes": [{"name": "box", "primitives": [{"attributes": {"POSITION": 1, "NORMAL": 2}, "indices": 0,
                                                    "mode": 4}]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "aspectRatio": 1.5}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5123, "count": 36, "type": "SCALAR", "max": [7], "min": [0]},
            {"bufferView": 1, "componentType": 5126, "count": 8, "type": "VEC3", "max": [0.5] * 3, "min": [-0.5] * 3},
            {"bufferView": 2, "componentType": 5126, "count": 8, "type": "VEC3"},
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n}
                        for o, n in zip(offsets, (faces.nbytes, corners.nbytes, normals.nbytes), strict=True)],
        "buffers": [{"byteLength": len(blob)}],
    }  # fmt: skip
    return doc, blob


def glb(doc: dict, blob: bytes, magic: bytes = b"glTF", version: int = 2, length_change: int = 0) -> bytes:
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(blob), b"BIN\0") + blob
    return struct.pack("<4sII", magic, version, 12 + len(body) + length_change) + body


def gltf_json(doc: dict, blob: bytes) -> bytes:
    """The same document as .gltf with its buffer embedded as a data URI."""
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return json.dumps(doc).encode()


# (JSON path, wrong values, whether to drop it too). Values trimesh reads past (an unknown
# camera type, a version string) are left out: they only draw the valid file again.
GLTF_FIELDS = [
    (("scene",), [5, "0"], False),
    (("scenes",), [[], {}, [{"nodes": [9]}]], True),
    (("nodes",), [[], {}, [3]], True),
    (("nodes", 0, "translation"), [[NAN, 0, 0], [INF, 0, 0], [1e300, 0, 0], [3.5e38, 0, 0], [1e38, 0, 0], [1, 2],
                                   "x"], False),
    (("nodes", 0, "scale"), [[0, 0, 0], [1e-300] * 3, [1e-40] * 3, [1e37] * 3, [NAN, 1, 1], [-1, 1, 1],
                             [1e30] * 3], False),
    (("nodes", 0, "rotation"), [[NAN, 0, 0, 1], [1e300, 0, 0, 1], [0, 0, 0]], False),
    (("nodes", 0, "matrix"), [[NAN] * 16, [0.0] * 16, [1e300] * 16, [1.0] * 15,
                              [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0]], False),
    (("nodes", 0, "children"), [[0], [9], [-1], "1"], False),
    (("nodes", 0, "mesh"), [9, -1, "0", None], False),
    (("nodes", 2, "translation"), [[NAN, 1, 9], [1e300, 1, 9], [0.0, 0.0, 0.0]], False),
    (("nodes", 2, "rotation"), [[NAN, 0, 0, 1], [0, 0, 0, 0]], False),
    (("nodes", 2, "camera"), [9], False),
    (("cameras", 0, "perspective", "yfov"), [0, -1, NAN, INF, 1e300, 3.1416, 7.0, 1e-300], True),
    (("cameras", 0, "perspective", "znear"), [NAN], False),
    (("cameras", 0, "perspective"), [{}, 3], True),
    (("cameras",), [[], {}], True),
    (("meshes", 0, "primitives", 0, "mode"), [0, 1, 3, 6, 99], False),
    (("meshes", 0, "primitives", 0, "indices"), [9, 1], False),
    (("meshes", 0, "primitives", 0, "attributes"), [{}, {"POSITION": 9}, {"POSITION": 0}, {"NORMAL": 2}], False),
    (("meshes", 0, "primitives"), [[], [{}]], True),
    (("meshes",), [[], {}], True),
    (("accessors", 0, "count"), [0, 37, 35, 10**9, -1], False),
    (("accessors", 0, "componentType"), [5126, 1, "x"], False),
    (("accessors", 1, "count"), [0, 9, 10**12], False),
    (("accessors", 1, "type"), ["VEC2", "MAT4", "SCALAR", "x"], False),
    (("accessors", 1, "byteOffset"), [4, 10**9, -4], False),
    (("accessors",), [[], {}], True),
    (("bufferViews", 1, "byteOffset"), [10**9, -1, 1], False),
    (("bufferViews", 1, "byteLength"), [0, 10**9], False),
    (("bufferViews",), [[]], True),
    (("buffers", 0, "byteLength"), [0], False),
    (("buffers",), [[]], True),
    (("asset",), [{}, 3], True),
]  # fmt: skip


def gltf_cases() -> list[tuple[str, dict[str, bytes], tuple[str, ...]]]:
    """glTF files with one JSON field wrong (as .glb, some also as .gltf), binary headers
    broken, vertex data NaN or huge, truncated; each rendered as `render scene.glb`."""
    doc, blob = gltf_document()
    cases = []

    def add(label: str, name: str, data: bytes) -> None:
        cases.append((_unique(f"gltf-{label}", cases), {name: data}, (name,)))

    for path, values, drop in GLTF_FIELDS:
        name = ".".join(str(p) for p in path)
        if drop:
            add(f"{name}-missing", "scene.glb", glb(_set(doc, path, DELETE), blob))
        for value in values:
            changed = _set(doc, path, value)
            add(f"{name}={json.dumps(value)[:24]}", "scene.glb", glb(changed, blob))
    for label, value in [("translation-nan", [NAN, 0, 0]), ("mode-lines", 1), ("indices-out", 9)]:
        path = {"translation-nan": ("nodes", 0, "translation"), "mode-lines": ("meshes", 0, "primitives", 0, "mode"),
                "indices-out": ("meshes", 0, "primitives", 0, "indices")}[label]  # fmt: skip
        add(f"json-{label}", "scene.gltf", gltf_json(_set(doc, path, value), blob))

    # The binary container.
    good = glb(doc, blob)
    add("valid", "scene.glb", good)
    add("valid-json", "scene.gltf", gltf_json(doc, blob))
    for label, data in [
        ("magic", glb(doc, blob, magic=b"glTf")),
        ("magic-zero", glb(doc, blob, magic=b"\0\0\0\0")),
        ("version-1", glb(doc, blob, version=1)),
        ("version-3", glb(doc, blob, version=3)),
        ("length-long", glb(doc, blob, length_change=64)),
        ("length-short", glb(doc, blob, length_change=-64)),
        ("json-chunk-long", good[:12] + struct.pack("<I", 10**6) + good[16:]),
        ("json-chunk-type", good[:16] + b"JSOX" + good[20:]),
        ("json-not-json", good[:20] + b"{" * 8 + good[28:]),
        ("header-only", good[:12]),
        ("no-bin-chunk", glb(doc, b"")[: 20 + len(json.dumps(doc)) + (-len(json.dumps(doc)) % 4)]),
    ]:
        add(label, "scene.glb", data)
    for fraction in (0.1, 0.5, 0.9, 0.99):
        add(f"truncated-{fraction}", "scene.glb", good[: int(len(good) * fraction)])
    # Vertex data: NaN, infinite, beyond float32 and denormal positions; an index past the end.
    positions = np.frombuffer(blob, "<f4", 24, offset=72).copy()
    for label, value in [("nan", np.nan), ("inf", np.inf), ("max", FLOAT32_MAX), ("denormal", 1e-40)]:
        changed = positions.copy()
        changed[0] = value
        add(f"position-{label}", "scene.glb", glb(doc, blob[:72] + changed.tobytes() + blob[168:]))
    indices = np.frombuffer(blob, "<u2", 36).copy()
    indices[5] = 60000
    add("index-past-end", "scene.glb", glb(doc, indices.tobytes() + blob[72:]))
    normals = np.full(24, np.nan, "<f4")
    add("normals-nan", "scene.glb", glb(doc, blob[:168] + normals.tobytes()))
    # Missing external buffers, a data URI that is not base64.
    external = _set(doc, ("buffers", 0, "uri"), "missing.bin")
    add("external-buffer-missing", "scene.gltf", json.dumps(external).encode())
    cases.append(
        (
            "gltf-external-buffer-is-folder",
            {"sub/": b"", "scene.gltf": json.dumps(_set(doc, ("buffers", 0, "uri"), "sub")).encode()},
            ("scene.gltf",),
        )
    )
    bad_uri = _set(doc, ("buffers", 0, "uri"), "data:application/octet-stream;base64,@@@@")
    add("data-uri-not-base64", "scene.gltf", json.dumps(bad_uri).encode())
    add("gltf-random", "scene.gltf", np.random.default_rng(3).bytes(400))
    add("gltf-empty-object", "scene.gltf", b"{}")
    add("gltf-array", "scene.gltf", b"[]")
    add("gltf-nan-literal", "scene.gltf", gltf_json(doc, blob).replace(b'"yfov": 0.7', b'"yfov": NaN'))
    return cases


# -- batch folders and turntable options -------------------------------------------------------------------------

PART = scene_support_files()["part.obj"]


def batch_cases() -> list[tuple[str, dict[str, bytes], tuple[str, ...], str]]:
    """`batch` inputs and options: (id, files, args after `batch`, expectation). "error": the
    batch is refused as a whole; "failed": some files are refused, each named on its own line
    (exit 1); "any": the files render. `-o out` is added unless the args give -o."""
    broken = {"broken.obj": b"v 1 2\nf 1 2 3\n", "empty.stl": b"", "noise.ply": b"ply\nformat nonsense\n"}
    bad_scene = toml_text(_set(BASE_SCENE, ("camera", "fov"), NAN)).encode()
    cases = [
        ("empty-folder", {"meshes/": b""}, ("meshes",), "error"),
        ("only-other-files", {"meshes/": b"", "meshes/notes.txt": b"hi", "meshes/card.png": card_png()},
         ("meshes",), "error"),
        ("nested-empty-folders", {"meshes/": b"", "meshes/a/": b"", "meshes/a/b/": b""}, ("meshes",), "error"),
        ("dangling-link-only", {"meshes/": b"", "meshes/gone.obj@": b"nowhere.obj"}, ("meshes",), "error"),
        ("missing-input", {}, ("nothing.obj",), "error"),
        ("glob-matches-nothing", {"meshes/": b""}, ("meshes/*.obj",), "error"),
        ("one-missing-of-two", {"part.obj": PART}, ("part.obj", "nothing.obj"), "error"),
        ("empty-name", {"part.obj": PART}, ("",), "error"),
        ("long-name", {}, ("a" * 300 + ".obj",), "error"),
        ("output-is-a-file", {"part.obj": PART, "taken": b"x"}, ("part.obj", "-o", "taken"), "error"),
        ("output-parent-missing", {"part.obj": PART}, ("part.obj", "-o", "missing/out"), "error"),
        ("output-unwritable", {"part.obj": PART}, ("part.obj", "-o", "/proc/vkhatch-fuzz-out"), "error"),
        ("output-under-a-file", {"part.obj": PART, "taken": b"x"}, ("part.obj", "-o", "taken/out"), "error"),
        ("workers-0", {"part.obj": PART}, ("part.obj", "--workers", "0"), "error"),
        ("workers-negative", {"part.obj": PART}, ("part.obj", "--workers", "-3"), "error"),
        ("workers-many", {"part.obj": PART}, ("part.obj", "--workers", "100000"), "error"),
        ("workers-float", {"part.obj": PART}, ("part.obj", "--workers", "1.5"), "error"),
        ("size-zero", {"part.obj": PART}, ("part.obj", "--size", "0x16"), "error"),
        ("size-beyond-device", {"part.obj": PART}, ("part.obj", "--size", "99999x16"), "error"),
        ("size-text", {"part.obj": PART}, ("part.obj", "--size", "big"), "error"),
        ("style-unknown", {"part.obj": PART}, ("part.obj", "--style", "crayon"), "error"),
        ("light-nan", {"part.obj": PART}, ("part.obj", "--light", "nan,1,1"), "error"),
        ("no-output", {"part.obj": PART}, ("part.obj", "-o"), "error"),
        ("every-file-broken", {"meshes/": b"", **{f"meshes/{k}": v for k, v in broken.items()}}, ("meshes",),
         "failed"),
        ("broken-beside-good", {"meshes/": b"", "meshes/part.obj": PART, "meshes/broken.obj": broken["broken.obj"]},
         ("meshes",), "failed"),
        ("bad-scene-beside-mesh", {**scene_support_files(), "bad.toml": bad_scene}, ("part.obj", "bad.toml"),
         "failed"),
        ("not-a-mesh-named", {"card.png": card_png()}, ("card.png",), "failed"),
        ("same-file-twice", {"part.obj": PART}, ("part.obj", "./part.obj", "*.obj"), "any"),
        ("scene-supersampled-beyond-device", {"part.obj": PART, "high.toml": toml_text({"object": [{"mesh": {
            "primitive": "box"}, "style": {"preset": "hatch", "quality": "high"}}]}).encode()},
         ("part.obj", "high.toml", "--size", "9000x9"), "failed"),
        ("names-that-collide", {"a/": b"", "a/part.obj": PART, "a/part.ply": b"ply\nformat nonsense\n"},
         ("a",), "failed"),
    ]  # fmt: skip
    return cases


def turntable_cases() -> list[tuple[str, dict[str, bytes], tuple[str, ...], str]]:
    """`turntable` options: (id, files, args after `turntable`, expectation: "error" or "any").
    `-o out.gif`, `--frames 2` and `--size 16x16` are added unless given."""
    part = {"part.obj": PART}
    options = [
        ("--frames", ["0", "-1", "100001", str(10**12), "1e3", "nan", "", "2.5"]),
        ("--fps", ["0", "-1", "nan", "inf", "-inf", "241", "1e300", "x", "1e-300"]),
        ("--degrees", ["nan", "inf", "-inf", "x"]),
        ("--elevation", ["90", "-90", "nan", "inf", "1e300", "89.0001"]),
        ("--orbit", ["zoom", "", "CAMERA"]),
        ("--size", ["0x16", "16x0", "99999x16", "16x99999", "16385x16", "-16x16", "16x16x16", "²x16"]),
        ("--light", ["nan,1,1", "point:1e300,0,0", "point:0,0,0,1,1e-300", "1,1,1,1e300"]),
        ("--quality", ["ultra"]),
    ]
    cases = []
    for option, values in options:
        for value in values:
            cases.append((f"{option.strip('-')}={value[:12]}", part, ("part.obj", f"{option}={value}"), "error"))
    for label, files, args in [
        ("output-avi", part, ("part.obj", "-o", "spin.avi")),
        ("output-missing-folder", part, ("part.obj", "-o", "missing/spin.gif")),
        ("output-is-a-folder", {**part, "spin.gif/": b""}, ("part.obj", "-o", "spin.gif")),
        ("frames-folder-holds-other-files", {**part, "frames/": b"", "frames/notes.txt": b"mine"},
         ("part.obj", "-o", "frames")),
        ("frames-folder-is-a-file", {**part, "frames": b"x"}, ("part.obj", "-o", "frames")),
        ("output-unwritable", part, ("part.obj", "-o", "/proc/vkhatch-fuzz.gif")),
        ("output-in-sys", part, ("part.obj", "-o", "/sys/vkhatch-fuzz.mp4")),
        ("supersampled-beyond-device", part, ("part.obj", "--size", "16384x16", "--quality", "high")),
        ("mesh-missing", {}, ("nothing.obj",)),
        ("mesh-broken", {"part.obj": b"v 1 2\nf 1 2 3\n"}, ("part.obj",)),
        ("scene-broken", {**scene_support_files(), "scene.toml": toml_text(_set(BASE_SCENE, ("light", 0), {}))
                          .encode()}, ("scene.toml",)),
        ("scene-huge-scale", {**scene_support_files(), "scene.toml": toml_text(_set(BASE_SCENE, ("object", 0,
                              "scale"), 1e37)).encode()}, ("scene.toml",)),
        ("gltf-broken", {"scene.glb": glb(*gltf_document(), magic=b"glTf")}, ("scene.glb",)),
    ]:  # fmt: skip
        cases.append((label, files, args, "error"))
    cases += [
        ("one-frame-1x1", part, ("part.obj", "--frames", "1", "--size", "1x1"), "any"),
        ("frames-of-a-scene", scene_support_files() | {"scene.toml": toml_text(BASE_SCENE).encode()},
         ("scene.toml", "-o", "frames", "--orbit", "light", "--degrees", "-1e300"), "any"),
    ]  # fmt: skip
    return cases
