"""From a scene to a frame plan, without a device: which passes run for which objects,
which G-buffer channels they read, and the plan's explanation (vkhatch plan); the frame's
settings (size, lights, quality)."""
