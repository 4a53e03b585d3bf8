"""Compute passes: each declares the G-buffer channels it reads and the image it writes."""
