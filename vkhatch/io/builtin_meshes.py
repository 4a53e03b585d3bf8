"""Built-in meshes as MeshData, ready for a renderer: the painted sphere and teapot, which
wear vkhatch/data/painted.py's texture (the teapot itself is `load_mesh(None)`)."""

from __future__ import annotations

import dataclasses

from vkhatch.data.painted import painted_texture, uv_sphere
from vkhatch.io.mesh_file import load_mesh


def painted_sphere(texture_size: int = 512):
    """The sphere wearing painted_texture() (a MeshData, ready for Renderer.set_mesh)."""
    return dataclasses.replace(load_mesh(uv_sphere()), texture=painted_texture(texture_size), name="painted sphere")


def painted_teapot(texture_size: int = 512):
    """The embedded teapot wearing painted_texture() (its UVs repeat the pattern 4 times
    around). Its UVs are turned by 180 degrees (u, v -> -u, -v): seen from the default
    camera the teapot's own u runs right to left and v downwards, which would stand a word
    brush on its head."""
    teapot = load_mesh(None)
    vertices = teapot.vertices.copy()
    vertices[:, 6:8] *= -1.0
    vertices.setflags(write=False)
    return dataclasses.replace(teapot, vertices=vertices, texture=painted_texture(texture_size), name="painted teapot")
