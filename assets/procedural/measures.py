"""Geometric measures of an asset: surface samples, farthest-point keypoints, exact diameter."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.distance import pdist


def sample_surface(
    vertices: np.ndarray, faces: np.ndarray, count: int, rng: np.random.Generator
) -> np.ndarray:
    """(count, 3) points drawn uniformly by area from the triangle surface."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    cdf = np.cumsum(area)
    chosen = np.minimum(np.searchsorted(cdf, rng.uniform(0.0, cdf[-1], count)), len(faces) - 1)
    u, v = rng.uniform(size=(2, count))
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    a, b, c = a[chosen], b[chosen], c[chosen]
    return a + u[:, None] * (b - a) + v[:, None] * (c - a)


def farthest_points(points: np.ndarray, count: int, start: np.ndarray) -> np.ndarray:
    """Greedy farthest-point sampling of ``count`` points, seeded by the point farthest from
    ``start`` (deterministic: ties go to the lowest index)."""
    distance = np.linalg.norm(points - start, axis=1)
    chosen = []
    for _ in range(count):
        i = int(np.argmax(distance))
        chosen.append(i)
        distance = np.minimum(distance, np.linalg.norm(points - points[i], axis=1))
    return points[chosen]


def diameter(vertices: np.ndarray) -> float:
    """Largest distance between two vertices, exact: the pair lies on the convex hull."""
    try:
        candidates = vertices[ConvexHull(vertices).vertices]
    except (QhullError, ValueError):  # flat or tiny input: no 3D hull, use every vertex
        candidates = vertices
    return float(pdist(candidates).max()) if len(candidates) > 1 else 0.0
