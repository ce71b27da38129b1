"""The reference and query draws of the few-shot protocol (thesis Sec. 5.5, Gen6D's protocol).

A test object's images are every image of its split that shows it (as the queried object or as one
of the other four, at least ``MIN_VISIBLE`` pixels). Its queries are its own images in
``query_scenes`` of its scenes, drawn by its evaluation stream (`benchmarks.sampling.eval_rng`);
its references come from the other scenes only, so a query is never a reference and never shares a
scene with one. References: M at random, or M by farthest-point sampling of the viewpoints (the
camera's direction in the object frame, -R^T t / |t|), from a random first.
"""

from __future__ import annotations

import numpy as np

MIN_VISIBLE = 64  # pixels of the object an image must show to count as one of its images (as MCMS)
DEFAULT_REFERENCES = 20  # the thesis' random setting; 64 with farthest-point sampling


def viewpoints(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(N, 3) unit directions of the camera centre in the object frame, for poses (N, 3, 3), (N, 3)."""
    centre = -np.einsum("nji,nj->ni", R, t)
    return centre / np.linalg.norm(centre, axis=1, keepdims=True)


def farthest_views(directions: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` indices of ``directions`` by farthest-point sampling (angles), from a random first."""
    chosen = [int(rng.integers(len(directions)))]
    nearest = np.full(len(directions), np.inf)
    for _ in range(count - 1):
        angle = np.arccos(np.clip(directions @ directions[chosen[-1]], -1, 1))
        nearest = np.minimum(nearest, angle)
        nearest[chosen] = -1
        chosen.append(int(np.argmax(nearest)))
    return np.asarray(chosen)


def draw_references(candidates: np.ndarray, directions: np.ndarray, count: int, selection: str,
                    rng: np.random.Generator) -> np.ndarray:
    """``count`` of the ``candidates`` (positions into them, sorted): ``random`` or ``fps``."""
    if selection == "fps":
        return np.sort(farthest_views(directions, count, rng))
    return np.sort(rng.choice(len(candidates), count, replace=False))
