"""What a scene is: meshes, cameras, lights and materials, billboards, the drawing styles
and their presets, and the numbers that define each effect. No GPU and no file formats: the
float64 twins build on this layer alone."""
