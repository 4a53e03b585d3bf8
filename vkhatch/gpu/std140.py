"""Uniform blocks declared once, as typed dataclasses: std140 packing for Python and the
matching GLSL block text for the shaders (written into glsl/generated/ by
tools/build_shaders.py). A field says its GLSL type with `uniform(...)`:

    @dataclass(frozen=True)
    class LightingParams:
        ambient: float = uniform("float", 0.1)
        lights: np.ndarray = uniform("vec4", count=16)

Supported types: float, int, uint, vec2, vec3, vec4, ivec4, mat4; `count` makes an array
(std140: every element on a 16-byte stride, so arrays are of vec4 / ivec4 / mat4 only).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache

import numpy as np

# type: (base alignment, size in bytes, numpy dtype of its words, words)
TYPES = {
    "float": (4, 4, np.float32, 1),
    "int": (4, 4, np.int32, 1),
    "uint": (4, 4, np.uint32, 1),
    "vec2": (8, 8, np.float32, 2),
    "vec3": (16, 12, np.float32, 3),
    "vec4": (16, 16, np.float32, 4),
    "ivec4": (16, 16, np.int32, 4),
    "mat4": (16, 64, np.float32, 16),
}
ARRAY_TYPES = ("vec4", "ivec4", "mat4")


def uniform(glsl_type: str, default=None, count: int | None = None, doc: str = ""):
    """A dataclass field that is a member of a std140 uniform block."""
    if glsl_type not in TYPES:
        raise ValueError(f"unsupported uniform type {glsl_type!r}")
    if count is not None and glsl_type not in ARRAY_TYPES:
        raise ValueError(f"std140 arrays here are of {', '.join(ARRAY_TYPES)} only, not {glsl_type}")
    metadata = {"glsl": glsl_type, "count": count, "doc": doc}
    if count is not None:
        words = TYPES[glsl_type][3]
        dtype = TYPES[glsl_type][2]
        return dataclasses.field(default_factory=lambda: np.zeros((count, words), dtype), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


@dataclass(frozen=True)
class Member:
    name: str
    glsl: str
    count: int | None
    offset: int
    doc: str

    @property
    def size(self) -> int:
        return TYPES[self.glsl][1] * (self.count or 1)


@dataclass(frozen=True)
class Layout:
    members: tuple[Member, ...]
    size: int  # bytes, a multiple of 16

    def glsl(self, block: str, binding: int, instance: str) -> str:
        lines = [f"layout(std140, binding = {binding}) uniform {block} {{"]
        for m in self.members:
            decl = f"    {m.glsl} {m.name}" + (f"[{m.count}]" if m.count else "") + ";"
            lines.append(f"{decl:<44}// offset {m.offset}" + (f": {m.doc}" if m.doc else ""))
        lines.append(f"}} {instance};")
        return "\n".join(lines)


def _align(offset: int, alignment: int) -> int:
    return -(-offset // alignment) * alignment


@cache
def layout_of(params_type: type) -> Layout:
    """std140 offsets of a params dataclass's uniform fields, in declaration order."""
    members, offset = [], 0
    for f in dataclasses.fields(params_type):
        glsl, count = f.metadata.get("glsl"), f.metadata.get("count")
        if glsl is None:
            raise TypeError(f"{params_type.__name__}.{f.name} is not declared with uniform(...)")
        alignment = 16 if count else TYPES[glsl][0]
        offset = _align(offset, alignment)
        member = Member(f.name, glsl, count, offset, f.metadata.get("doc", ""))
        members.append(member)
        offset += member.size
    return Layout(tuple(members), max(16, _align(offset, 16)))


def pack(params) -> np.ndarray:
    """The block's bytes (uint8) for one params instance."""
    layout = layout_of(type(params))
    block = np.zeros(layout.size, np.uint8)
    for m in layout.members:
        dtype, words = TYPES[m.glsl][2], TYPES[m.glsl][3]
        value = np.asarray(getattr(params, m.name), dtype=np.float64 if dtype == np.float32 else np.int64)
        count = m.count or 1
        flat = np.zeros((count, words))
        given = value.reshape(-1, words) if value.size else np.zeros((0, words))
        if len(given) > count:
            raise ValueError(f"{m.name}: {len(given)} elements for an array of {count}")
        flat[: len(given)] = given
        if m.glsl == "mat4":  # std140 mat4 is column-major: numpy rows become columns
            flat = flat.reshape(count, 4, 4).transpose(0, 2, 1).reshape(count, 16)
        block[m.offset : m.offset + m.size] = np.ascontiguousarray(flat.astype(dtype)).view(np.uint8).reshape(-1)
    return block
