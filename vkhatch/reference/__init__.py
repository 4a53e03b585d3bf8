"""NumPy float64 twins of the GPU passes: the oracle the tests hold the shaders to.

Each function follows its shader operation for operation (see the shader named in
its docstring), in float64, on the same G-buffer arrays and textures.
"""
