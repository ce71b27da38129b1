"""Point clouds from depth: back-projection, the object model from the references' positive
segments (thesis Sec. 5.4.1, "Object Model Reconstruction") and its diameter.

The model is the positive segments' points mapped into the object frame with each reference's pose,
on a voxel grid; a voxel seen in fewer than ``min_views`` references is dropped (the thesis' density
filter: noise, and a wrong positive such as the floor under an occluded centre, lands in different
object-frame places from view to view). The diameter is the largest distance between two model
points (over the convex hull's vertices).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.distance import pdist


def back_project(depth: np.ndarray, K: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """(N, 3) camera-frame points of the pixels with depth (inside ``mask`` where given)."""
    ok = depth > 0 if mask is None else (depth > 0) & mask
    v, u = np.nonzero(ok)
    z = depth[v, u].astype(np.float64)
    return np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], 1)


def xyz_map(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(3, H, W) float32 camera-frame point of every pixel (0 where no depth)."""
    h, w = depth.shape
    v, u = np.mgrid[:h, :w]
    z = depth.astype(np.float64)
    xyz = np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z])
    return np.where(z > 0, xyz, 0).astype(np.float32)


def diameter_of(points: np.ndarray) -> float:
    """The largest distance between two of ``points`` (N, 3); 0 for fewer than two."""
    if len(points) < 2:
        return 0.0
    try:
        points = points[ConvexHull(points).vertices]
    except (QhullError, ValueError):  # flat or degenerate: all pairs of a subsample
        points = points[:: max(1, len(points) // 2000)]
    return float(pdist(points).max())


def object_model(depths: np.ndarray, Ks: np.ndarray, Rs: np.ndarray, ts: np.ndarray, masks: np.ndarray,
                 voxel: float, min_views: int) -> np.ndarray:
    """(P, 3) object-frame model: the masked points of every reference, p_o = R^T (p_c - t), one per
    voxel seen in at least ``min_views`` references (the voxel's mean)."""
    keys, points, views = [], [], []
    for i, (depth, K, R, t, mask) in enumerate(zip(depths, Ks, Rs, ts, masks, strict=True)):
        p = (back_project(depth, K, mask) - t) @ R
        if len(p):
            points.append(p)
            keys.append(np.floor(p / voxel).astype(np.int64))
            views.append(np.full(len(p), i))
    if not points:
        return np.zeros((0, 3))
    p, k, view = np.concatenate(points), np.concatenate(keys), np.concatenate(views)
    cells, cell = np.unique(k, axis=0, return_inverse=True)
    cell = cell.reshape(-1)
    seen = np.unique(np.stack([cell, view], 1), axis=0)[:, 0]
    enough = np.bincount(seen, minlength=len(cells)) >= min_views
    counts = np.bincount(cell, minlength=len(cells))
    means = np.stack([np.bincount(cell, p[:, a], len(cells)) for a in range(3)], 1) / counts[:, None]
    return means[enough]
