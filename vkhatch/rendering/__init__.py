"""The renderer: one render path (a mesh is a one-object scene) from a scene to a picture,
the raster pass that fills the G-buffer, billboards' normal maps, and the shader-interface
generator (it sees every pass and the raster pass)."""
