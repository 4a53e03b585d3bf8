"""vkhatch: pen-and-ink hatching of 3D scenes on Vulkan compute shaders."""
