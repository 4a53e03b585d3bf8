"""Normals without primitives: a billboard's silhouette inflated into a rounded shape, after
Johnston's "Lumo: illumination for cel animation" (NPAR 2002): normals perpendicular to the
silhouette at its edge, rising smoothly to face the viewer inside.

Method (CPU, NumPy and scipy.ndimage; texture generation, once per drawing):
1. d = the distance of every covered texel to the silhouette (the Euclidean distance
   transform of the coverage, less half a texel: the edge lies between texel centres);
2. r = the largest d of the texel's connected region (its half thickness);
3. a circular profile h(d) = sqrt(d (2 r - d)): a disc inflates to a hemisphere exactly
   (d = R - rho gives h = sqrt(R^2 - rho^2));
4. the normal from the gradient, analytically along the distance field:
   grad h = h'(d) grad d with h'(d) = (r - d) / h, so it is horizontal where d = 0 (the edge)
   and faces the viewer where d = r; grad d is taken of the distance field smoothed by a
   Gaussian (the transform's texel steps otherwise streak the normals), and the normals are
   smoothed once more (a Gaussian weighted by coverage) and normalized.
Depth (w) is h in units of the drawing's height.

Limits: one radius per region, so a thin part of a thick region rises as steeply as the
rim of the thick part and meets its other side in a crease along the medial axis (Lumo
interpolates edge normals instead, and lets artists mark regions); holes and the drawing's
inner lines play no part unless they are holes in the coverage; the shape is symmetric in
depth, with no idea of which parts are nearer.
"""

from __future__ import annotations

import numpy as np

SMOOTHING = 0.01  # sigma of the Gaussians over the distance field's gradient and the normals, per drawing height
MIN_SMOOTHING_TEXELS = 1.5


def inflate_normals(coverage: np.ndarray, smoothing: float | None = None) -> np.ndarray:
    """(H, W, 4) float64 from an (H, W) bool coverage: unit normals in the drawing's frame
    (x right, y up, z toward the viewer) and depth; (0, 0, 1) and 0 outside the coverage.
    `smoothing`: the Gaussians' sigma in texels (default SMOOTHING of the height, at least
    MIN_SMOOTHING_TEXELS)."""
    from scipy import ndimage

    covered = np.asarray(coverage, bool)
    if smoothing is None:
        smoothing = max(MIN_SMOOTHING_TEXELS, SMOOTHING * covered.shape[0])
    distance = np.maximum(ndimage.distance_transform_edt(covered) - 0.5, 0.0)
    labels, count = ndimage.label(covered)
    radius = np.zeros(count + 1)
    if count:
        radius[1:] = ndimage.maximum(distance, labels, index=np.arange(1, count + 1))
    r = radius[labels]
    height = np.sqrt(np.maximum(distance * (2.0 * r - distance), 0.0))
    smoothed = ndimage.gaussian_filter(distance, smoothing)
    # np.gradient needs two texels along an axis; a drawing one texel high or wide is flat along it.
    grad_row, grad_col = (np.gradient(smoothed, axis=k) if smoothed.shape[k] > 1 else np.zeros_like(smoothed)
                          for k in (0, 1))  # fmt: skip
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(height > 0.0, (r - distance) / height, 1e6)  # h'(d); the edge: vertical
    # Drawing frame: x = column, y = -row; n ~ (-dh/dx, -dh/dy, 1).
    normal = np.stack([-slope * grad_col, slope * grad_row, np.ones_like(slope)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    if smoothing > 0.0:
        weight = ndimage.gaussian_filter(covered.astype(np.float64), smoothing)
        for k in range(3):
            blurred = ndimage.gaussian_filter(np.where(covered, normal[..., k], 0.0), smoothing)
            normal[..., k] = np.where(weight > 0.0, blurred / np.maximum(weight, 1e-12), normal[..., k])
        normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-12)
    normal[~covered] = (0.0, 0.0, 1.0)
    depth = np.where(covered, height, 0.0) / covered.shape[0]
    return np.concatenate([normal, depth[..., None]], axis=-1)
