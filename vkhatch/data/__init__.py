"""Embedded geometry data (the Utah teapot)."""
