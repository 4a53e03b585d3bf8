"""The frame graph and what it is made of: the pass interface every compute pass
implements, the pass registry, the G-buffer's channels and images, the tile lists and the
pass that classifies tiles."""
