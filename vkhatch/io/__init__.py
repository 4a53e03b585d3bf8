"""Reading and writing files: meshes, style files, scene files and glTF, stored G-buffers,
pictures."""
